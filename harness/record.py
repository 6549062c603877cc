"""Telemetry recorder (fixed columns, preallocated rows, written as Parquet) and the
atomic writers of result files.

The recorder keeps one float64 row per recorded frame in a preallocated array and writes
the rows recorded so far to ``telemetry.parquet``, so a run that stops halfway (abort,
exception, Ctrl-C) still leaves a readable file.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

TELEMETRY_FILE = "telemetry.parquet"


class Recorder:
    """Rows of named float64 columns.

    Parameters
    ----------
    columns : sequence of str
        Column names, units in the names (``p_radps``, ``alt_ft``).
    capacity : int
        Rows to preallocate; the buffer grows if more are recorded.

    Raises
    ------
    ValueError
        When a column name repeats.
    """

    def __init__(self, columns: Sequence[str], capacity: int) -> None:
        if len(set(columns)) != len(columns):
            raise ValueError("duplicate telemetry column names")
        self.columns: tuple[str, ...] = tuple(columns)
        self._rows = np.zeros((max(int(capacity), 1), len(self.columns)))
        self.count = 0

    def append(self, row: Sequence[float]) -> None:
        """Record one row (the buffer doubles when full).

        Parameters
        ----------
        row : sequence of float
            One value per column, in the order of :attr:`columns`.
        """
        if self.count == self._rows.shape[0]:
            self._rows = np.concatenate([self._rows, np.zeros_like(self._rows)])
        self._rows[self.count] = row
        self.count += 1

    def last_row(self) -> np.ndarray:
        """The most recent row (a view; zeros before the first row is recorded)."""
        if self.count == 0:
            return np.zeros(len(self.columns))
        return self._rows[self.count - 1]

    def arrays(self) -> dict[str, np.ndarray]:
        """The recorded rows as a mapping of column name to array (copies)."""
        data = self._rows[: self.count]
        return {name: data[:, i].copy() for i, name in enumerate(self.columns)}


def write_telemetry(path: Path, arrays: Mapping[str, np.ndarray]) -> Path:
    """Write named columns to a Parquet file (atomically: temp file, then rename).

    Parameters
    ----------
    path : Path
        The file to write.
    arrays : mapping of str to numpy.ndarray
        Column name (units in the name) to values, all of one length; stored as float64.

    Returns
    -------
    Path
        The file written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    table = pa.table(
        {name: pa.array(np.asarray(v, dtype=np.float64)) for name, v in arrays.items()}
    )
    tmp = path.with_suffix(path.suffix + ".part")
    pq.write_table(table, tmp, compression="zstd")
    tmp.replace(path)
    return path


def read_telemetry(path: Path) -> dict[str, np.ndarray]:
    """Read a telemetry Parquet file into a mapping of column name to float64 array.

    Parameters
    ----------
    path : Path
        A file written by :func:`write_telemetry`.

    Returns
    -------
    dict of str to numpy.ndarray
    """
    table = pq.read_table(Path(path))
    return {name: table.column(name).to_numpy() for name in table.column_names}


def json_clean(value: Any) -> Any:
    """A copy with non-finite floats as None (strict JSON) and tuples as lists.

    Parameters
    ----------
    value : object
        Floats, mappings (keys become str), lists and tuples are walked; anything else is
        returned as it is.

    Returns
    -------
    object
    """
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Mapping):
        return {str(k): json_clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_clean(v) for v in value]
    return value


def write_json(path: Path, data: Any) -> Path:
    """Write strict JSON atomically (temp file, then rename); non-finite floats become null.

    Parameters
    ----------
    path : Path
        The file to write (its folder must exist).
    data : object
        JSON-serializable data (see :func:`json_clean`).

    Returns
    -------
    Path
        The file written.
    """
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(json_clean(data), indent=1, allow_nan=False) + "\n",
                   encoding="utf-8")
    tmp.replace(path)
    return path
