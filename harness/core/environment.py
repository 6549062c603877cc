"""What a result was computed with: package versions, CPU features, BLAS.

Suites record this in ``summary.json`` and runs in their telemetry metadata, so two results
that differ can be traced to a difference of machine or software. numpy picks its SIMD code
paths at run time from the CPU's features (``NPY_DISABLE_CPU_FEATURES`` switches some off),
and the BLAS core (OpenBLAS picks one per CPU) can change rounding; results are compared with
tolerances for that reason, never bit for bit.
"""

from __future__ import annotations

import functools
import os
import platform
from importlib import metadata
from typing import Any

#: Packages whose versions are recorded.
PACKAGES: tuple[str, ...] = (
    "nf15b-harness", "jsbsim", "numpy", "scipy", "numba", "llvmlite", "qpsolvers", "daqp",
    "pyarrow", "pymavlink",
)  # fmt: skip


def package_versions() -> dict[str, str]:
    """Versions of Python and of the packages a result depends on.

    Read from the installed packages' metadata once per process, not by every run that
    records them (a reading of all of :data:`PACKAGES` costs about 10 ms of CPU).

    Returns
    -------
    dict of str to str
        ``python`` and every package of :data:`PACKAGES` (``"absent"`` when not installed).
    """
    return dict(_installed_versions())


@functools.cache
def _installed_versions() -> tuple[tuple[str, str], ...]:
    out = [("python", platform.python_version())]
    for name in PACKAGES:
        try:
            out.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            out.append((name, "absent"))
    return tuple(out)


def cpu_features() -> dict[str, Any]:
    """The CPU and the SIMD features numpy dispatches on.

    Returns
    -------
    dict
        ``machine`` (e.g. ``x86_64``), ``baseline`` (features numpy was built for),
        ``dispatched`` (features it found and uses at run time, after
        ``NPY_DISABLE_CPU_FEATURES``), and that variable's value.
    """
    # start-up time: numpy's private dispatch record, only when the environment is recorded
    from numpy._core._multiarray_umath import (  # noqa: PLC0415
        __cpu_baseline__,
        __cpu_dispatch__,
        __cpu_features__,
    )

    return {
        "machine": platform.machine(),
        "baseline": list(__cpu_baseline__),
        "dispatched": [f for f in __cpu_dispatch__ if __cpu_features__.get(f)],
        "NPY_DISABLE_CPU_FEATURES": os.environ.get("NPY_DISABLE_CPU_FEATURES", ""),
    }


def blas_info() -> list[dict[str, Any]]:
    """The BLAS libraries loaded in this process and the core each uses (threadpoolctl).

    Returns
    -------
    list of dict
        One per library: ``internal_api`` (e.g. ``openblas``), ``version``,
        ``architecture`` (the core OpenBLAS picked), ``num_threads``.
    """
    # start-up time: loads numpy's BLAS so threadpoolctl sees it, only when asked
    import numpy  # noqa: F401, PLC0415

    # start-up time: threadpoolctl only when the environment is recorded
    from threadpoolctl import threadpool_info  # noqa: PLC0415

    keys = ("internal_api", "version", "architecture", "num_threads", "threading_layer")
    return [{k: info.get(k) for k in keys} for info in threadpool_info()
            if info.get("user_api") == "blas"]  # fmt: skip


def environment() -> dict[str, Any]:
    """Everything above in one mapping: ``packages``, ``cpu``, ``blas``.

    Returns
    -------
    dict
    """
    return {"packages": package_versions(), "cpu": cpu_features(), "blas": blas_info()}


__all__ = ["PACKAGES", "blas_info", "cpu_features", "environment", "package_versions"]
