"""Telemetry recorder (fixed columns, preallocated rows, written as Parquet) and the
atomic writers of result files.

The recorder keeps one float64 row per recorded frame in a preallocated array and writes
the rows recorded so far to ``telemetry.parquet``, so a run that stops halfway (abort,
exception, Ctrl-C) still leaves a readable file. Whole-valued columns (counts, 0/1 flags)
come out as integers. Columns computed from others (a surface's rate from its positions)
can be derived in blocks of rows when the rows are read, instead of one row at a time.
The Parquet file carries metadata (card, law and parameters, seed, package versions:
:func:`run_metadata`) under the key ``harness``.
"""

from __future__ import annotations

import json
import math
import struct
from collections.abc import Callable, Collection, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from harness.core.outdir import atomic_path, atomic_write

TELEMETRY_FILE = "telemetry.parquet"
#: A run's metrics and verdict (written by :func:`harness.flight.run.keep_and_judge`).
METRICS_FILE = "metrics.json"
#: The plot files of one run, in the order written (by :mod:`harness.report.plots`).
RUN_PLOT_FILES: tuple[str, ...] = ("rates.png", "errors.png", "surfaces.png", "network.png")
#: The card a run flew, as written into its folder (by :func:`harness.flight.run.write_flight`).
CARD_FILE = "card.yaml"
#: A run's margin histories (written by :mod:`harness.analysis.margins_store`; named here so
#: that a run lists its files without importing python-control).
MARGINS_FILE = "margins.npz"


class Recorder:
    """Rows of named columns, float64 inside; whole-valued columns come out as integers.

    Parameters
    ----------
    columns : sequence of str or Column
        Column names, units in the names (``p_radps``, ``alt_ft``), or
        :class:`harness.columns.Column` objects (their ``integer`` flag is used).
    capacity : int
        Rows to preallocate; the buffer grows if more are recorded.
    finish : callable, optional
        ``finish(rows, first)`` turns a block of rows as appended (a float64 view, one row
        per recorded frame; ``first`` is the index of its first row among all rows recorded)
        into telemetry rows, in place; every row passes through it once, in order, before
        any reader (:meth:`last_row`, :meth:`arrays`) sees it. None: rows are recorded as
        they are.
    derived : collection of str
        Columns that :meth:`append`'s rows leave out: ``finish`` fills them (zeros until
        then). Empty without ``finish``.

    Raises
    ------
    ValueError
        When a column name repeats.
    """

    def __init__(self, columns: Sequence[Any], capacity: int,
                 finish: Callable[[np.ndarray, int], None] | None = None,
                 derived: Collection[str] = ()) -> None:
        names = tuple(c if isinstance(c, str) else c.name for c in columns)
        if len(set(names)) != len(names):
            raise ValueError("duplicate telemetry column names")
        if not set(derived) <= set(names) or (derived and finish is None):
            raise ValueError("derived columns must be columns, filled by a finish")
        self.columns: tuple[str, ...] = names
        self.integer_columns: frozenset[str] = frozenset(
            c.name for c in columns if not isinstance(c, str) and c.integer
        )
        self._rows = np.zeros((max(int(capacity), 1), len(self.columns)))
        #: Rows recorded in all (with :meth:`keep_last`, more than the rows kept).
        self.count = 0
        self._held = 0  # rows in the buffer
        self._window: int | None = None
        # a row goes into the buffer as packed doubles: cheaper per row than numpy's
        # conversion of a sequence, the same float64 values; a derived column is 8 pad
        # bytes (a zero double) that ``finish`` overwrites
        self._row_format = struct.Struct("".join("8x" if name in derived else "d"
                                                 for name in names))
        self._buffer = memoryview(self._rows).cast("B")
        self._finish = finish
        self._finished = 0  # rows that have passed through ``finish``

    def append(self, *values: float) -> None:
        """Record one row (the buffer doubles when full).

        Parameters
        ----------
        *values : float
            One value per column but the derived ones, in the order of :attr:`columns`
            (as arguments: a caller that has its values in several sequences passes them
            unpacked, with no row list of its own).

        Raises
        ------
        struct.error
            When the row does not have one number per column.
        """
        if self._held == self._rows.shape[0]:
            if self._window is None:
                self._rows = np.concatenate([self._rows, np.zeros_like(self._rows)])
                self._buffer = memoryview(self._rows).cast("B")
            else:  # every row through ``finish`` before the oldest are forgotten
                self._finished_rows()
                keep = self._window
                self._rows[:keep] = self._rows[self._held - keep : self._held]
                self._held = self._finished = keep
        format_ = self._row_format
        format_.pack_into(self._buffer, self._held * format_.size, *values)
        self._held += 1
        self.count += 1

    def keep_last(self, rows: int) -> None:
        """From now on keep only the most recent ``rows`` rows (at least), in bounded memory.

        For a recording that only its latest rows are read from (a live vehicle's loop,
        which flies for an hour between reloads): the buffer is cut to ``2 * rows`` rows and
        the older half is dropped whenever it fills. :attr:`count` still counts every row.

        Parameters
        ----------
        rows : int
            Rows kept, at least 1.
        """
        keep = max(1, int(rows))
        self._window = keep
        if self._rows.shape[0] > 2 * keep:
            self._finished_rows()
            start = max(0, self._held - keep)
            kept = self._rows[start : self._held]
            self._rows = np.zeros((2 * keep, len(self.columns)))
            self._rows[: len(kept)] = kept
            self._buffer = memoryview(self._rows).cast("B")
            self._held = self._finished = len(kept)

    def _finished_rows(self) -> np.ndarray:
        """The rows held (a view), every one of them through ``finish``."""
        if self._finish is not None and self._finished < self._held:
            self._finish(self._rows[self._finished : self._held],
                         self.count - self._held + self._finished)
            self._finished = self._held
        return self._rows[: self._held]

    def last_row(self) -> np.ndarray:
        """The most recent row (a view; zeros before the first row is recorded)."""
        if self.count == 0:
            return np.zeros(len(self.columns))
        return self._finished_rows()[-1]

    def arrays(self) -> dict[str, np.ndarray]:
        """The recorded rows (those kept, after :meth:`keep_last`) as a mapping of column
        name to array (copies; int32 for the whole-valued columns, float64 for the others)."""
        data = self._finished_rows()
        integer = self.integer_columns
        return {
            name: data[:, i].astype(np.int32) if name in integer else data[:, i].copy()
            for i, name in enumerate(self.columns)
        }


#: Key of the run metadata in a telemetry file's Parquet schema metadata.
METADATA_KEY = b"harness"


def write_telemetry(path: Path, arrays: Mapping[str, np.ndarray],
                    metadata: Mapping[str, Any] | None = None, *,
                    sync_folder: bool = True) -> Path:
    """Write named columns to a Parquet file (atomically: temp file, then rename).

    Parameters
    ----------
    path : Path
        The file to write.
    arrays : mapping of str to numpy.ndarray
        Column name (units in the name) to values, all of one length; integer arrays stay
        integers, anything else is stored as float64.
    metadata : mapping, optional
        JSON-serializable run metadata (:func:`run_metadata`), stored under
        :data:`METADATA_KEY`.
    sync_folder : bool
        Sync the folder after the rename (:func:`harness.core.outdir.atomic_path`).

    Returns
    -------
    Path
        The file written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    table = pa.table({
        name: pa.array(v if np.issubdtype(np.asarray(v).dtype, np.integer)
                       else np.asarray(v, dtype=np.float64))
        for name, v in arrays.items()
    })  # fmt: skip
    if metadata is not None:
        text = json.dumps(json_clean(metadata), allow_nan=False)
        table = table.replace_schema_metadata({METADATA_KEY: text.encode("utf-8")})
    # Floats byte-stream split before zstd (the bytes of each significance side by side;
    # Apache Parquet's BYTE_STREAM_SPLIT encoding): lossless, about 30 % smaller than
    # dictionary encoding for sensor-noisy doubles, and faster to write.
    floats = [f.name for f in table.schema if pa.types.is_floating(f.type)]
    with atomic_path(path, sync_folder=sync_folder) as tmp:
        pq.write_table(table, tmp, compression="zstd", use_dictionary=False,
                       use_byte_stream_split=floats or False)
    return path


#: Rows a decimated trace keeps at most: 10 samples per second of a 60 s card, a point per
#: two pixels of the report's 12-inch figures at 100 dpi (see :func:`decimated`).
TRACE_ROWS = 600


def trace_step(rows: int, max_rows: int = TRACE_ROWS) -> int:
    """Every how many rows a decimated trace of ``rows`` rows keeps one (1: all of them).

    Parameters
    ----------
    rows : int
        Rows of the full telemetry.
    max_rows : int
        Rows the trace keeps at most (its last row besides).

    Returns
    -------
    int
        The step, at least 1.
    """
    return max(1, math.ceil(rows / max(1, max_rows)))


def decimated(arrays: Mapping[str, np.ndarray], step: int) -> dict[str, np.ndarray]:
    """Every ``step``-th row of telemetry, from the first, and the last row.

    Parameters
    ----------
    arrays : mapping of str to numpy.ndarray
        Telemetry columns of one length.
    step : int
        Keep one row in ``step`` (see :func:`trace_step`).

    Returns
    -------
    dict of str to numpy.ndarray
        The kept rows of every column, in order (copies).
    """
    n = len(next(iter(arrays.values()), ()))
    if n == 0 or step <= 1:
        return {name: np.array(v) for name, v in arrays.items()}
    keep = np.arange(0, n, step)
    if keep[-1] != n - 1:
        keep = np.append(keep, n - 1)
    return {name: np.asarray(v)[keep] for name, v in arrays.items()}


def read_telemetry(path: Path) -> dict[str, np.ndarray]:
    """Read a telemetry Parquet file into a mapping of column name to array.

    Parameters
    ----------
    path : Path
        A file written by :func:`write_telemetry`.

    Returns
    -------
    dict of str to numpy.ndarray
        float64 arrays, int32 for the whole-valued columns.
    """
    table = pq.read_table(Path(path))
    return {name: table.column(name).to_numpy() for name in table.column_names}


def read_telemetry_metadata(path: Path) -> dict[str, Any]:
    """The run metadata of a telemetry file (empty when it has none).

    Parameters
    ----------
    path : Path
        A file written by :func:`write_telemetry`.

    Returns
    -------
    dict
    """
    meta = pq.read_schema(Path(path)).metadata or {}
    raw = meta.get(METADATA_KEY)
    return json.loads(raw.decode("utf-8")) if raw else {}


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


def write_json(path: Path, data: Any, *, sync_folder: bool = True) -> Path:
    """Write strict JSON atomically (:func:`harness.core.outdir.atomic_write`); non-finite floats
    become null.

    Parameters
    ----------
    path : Path
        The file to write (its folder must exist).
    data : object
        JSON-serializable data (see :func:`json_clean`).
    sync_folder : bool
        Sync the folder after the rename (:func:`harness.core.outdir.atomic_path`).

    Returns
    -------
    Path
        The file written.
    """
    return atomic_write(path, json.dumps(json_clean(data), indent=1, allow_nan=False) + "\n",
                        sync_folder=sync_folder)
