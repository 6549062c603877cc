"""Proportional-integral error feedback per channel (paper eqs. 50-53) with anti-windup.

Error convention per axis: ``e = [integral(w - w_ref), w - w_ref]`` (rad, rad/s). The PI adds
``-Kp (w - w_ref) - Ki integral(w - w_ref)`` to the pseudo-control, so with an exact
inversion the error obeys ``e' = A e`` with ``A = [[0, 1], [-Ki, -Kp]]`` (eq. 53).

Anti-windup (paper ref. 30): conditional integration plus a clamp. While the allocation is
saturated in an axis (residual ``r = M_alloc - B delta`` non-zero, rad/s^2) the integrator
does not integrate in the direction that would raise the unmet demand (``r * e2 < 0``); it
may still integrate the other way, which backs the demand off. The integral is also clamped
to a fixed magnitude.

Back-calculation (``integral' = e2 + k r / Ki``) was tried and rejected: with pseudo-control
hedging the reference already absorbs the residual, and feeding the residual into the
integral as well drives ``e1`` and through it the tracking error (26 deg/s of roll error
under a 400 deg/s command on the test plant, against 1.2 deg/s with conditional
integration).
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import platform
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import scipy

from adaptive import kernels


def error_dynamics_matrix(kp_1ps: float, ki_1ps2: float) -> np.ndarray:
    """The closed-loop error matrix ``A = [[0, 1], [-Ki, -Kp]]`` of eq. 53.

    Parameters
    ----------
    kp_1ps : float
        Proportional gain (1/s).
    ki_1ps2 : float
        Integral gain (1/s^2).

    Returns
    -------
    numpy.ndarray
        2x2 matrix.
    """
    return np.array([[0.0, 1.0], [-ki_1ps2, -kp_1ps]])


def lyapunov_matrix(kp_1ps: float, ki_1ps2: float) -> np.ndarray:
    """P solving ``A^T P + P A = -I`` for the error matrix of :func:`error_dynamics_matrix`.

    Solved by ``scipy.linalg.solve_continuous_lyapunov`` once per pair of gains, and kept
    in the per-user cache (:func:`solved_lyapunov`).

    Parameters
    ----------
    kp_1ps : float
        Proportional gain (1/s), positive.
    ki_1ps2 : float
        Integral gain (1/s^2), positive.

    Returns
    -------
    numpy.ndarray
        Symmetric positive definite 2x2 matrix. For Kp = 2, Ki = 1 it is
        ``[[1.5, 0.5], [0.5, 0.5]]``.

    Raises
    ------
    ValueError
        When a gain is not positive.
    """
    if not (kp_1ps > 0.0 and ki_1ps2 > 0.0):
        raise ValueError(f"PI gains must be positive (A Hurwitz), got Kp={kp_1ps}, Ki={ki_1ps2}")
    return np.array(solved_lyapunov(float(kp_1ps), float(ki_1ps2))).reshape(2, 2)


def _solve_lyapunov(kp_1ps: float, ki_1ps2: float) -> np.ndarray:
    """scipy's solution of ``A^T P + P A = -I``, symmetrized."""
    # start-up time: scipy.linalg (a quarter of a second of imports) only for gains whose
    # solution the cache does not hold
    import scipy.linalg  # noqa: PLC0415

    a = error_dynamics_matrix(kp_1ps, ki_1ps2)
    p = scipy.linalg.solve_continuous_lyapunov(a.T, -np.eye(2))
    return 0.5 * (p + p.T)


#: The lines of Linux's ``/proc/cpuinfo`` that name a processor's model and features (x86
#: and Arm).
_CPUINFO_KEYS = ("model name", "flags", "CPU implementer", "CPU part", "Features")


def _processor() -> list[str]:
    """The processor: its architecture, ``platform.processor()`` and the model and feature
    lines of the first processor of Linux's ``/proc/cpuinfo`` (none elsewhere)."""
    found = dict.fromkeys(_CPUINFO_KEYS, "")
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            for line in info:
                if not line.strip():  # the end of the first processor's block
                    break
                name, _, value = line.partition(":")
                if name.strip() in found:
                    found[name.strip()] = value.strip()
    except OSError:
        pass
    return [platform.machine(), platform.processor(), *found.values()]


#: Hash of this file's content (the equation and how it is solved): the name of the file
#: its solutions are kept in.
_SOURCE_HASH = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:16]
#: What else a kept solution depends on: scipy's and numpy's versions (their LAPACK and
#: BLAS) and the processor (OpenBLAS picks its code per processor, which can change the
#: last bits).
_SOLVED_WITH = json.dumps([scipy.__version__, np.__version__, *_processor()])


@functools.cache
def solved_lyapunov(kp_1ps: float, ki_1ps2: float) -> tuple[float, float, float, float]:
    """The entries of :func:`lyapunov_matrix` for positive gains, row by row: scipy's
    solution, bit for bit, solved once for each pair of gains, per user and
    :data:`_SOLVED_WITH`.

    A process that finds the solution in the per-user cache (a file beside the compiled
    law's, :func:`adaptive.kernels.cache_folder`) does not import ``scipy.linalg`` (about
    0.25 s of CPU); one that does not solves it and adds it there. Without a writable cache
    folder it solves in every process.

    Parameters
    ----------
    kp_1ps : float
        Proportional gain (1/s), positive.
    ki_1ps2 : float
        Integral gain (1/s^2), positive.

    Returns
    -------
    tuple of 4 float
    """
    path = kernels.cache_folder().parent / f"lyapunov-{_SOURCE_HASH}.json"
    key = f"{kp_1ps.hex()} {ki_1ps2.hex()}"
    kept = _read_solutions(path) if kernels.cache_writable() else {}
    entries = kept.get(key)
    if isinstance(entries, list) and len(entries) == 4:
        try:
            return tuple(float.fromhex(x) for x in entries)  # type: ignore[return-value]
        except (TypeError, ValueError):
            pass  # not what this module writes: solved again, and replaced
    solved = tuple(float(x) for x in _solve_lyapunov(kp_1ps, ki_1ps2).ravel())
    if kernels.cache_writable():
        _write_solutions(path, {**kept, key: [x.hex() for x in solved]})
    return solved  # type: ignore[return-value]


def _read_solutions(path: Path) -> dict[str, Any]:
    """The solutions kept in ``path`` for :data:`_SOLVED_WITH` (none when the file is absent,
    unreadable, or was written with anything else)."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict) or data.get("solved_with") != _SOLVED_WITH:
        return {}
    solved = data.get("solved")
    return solved if isinstance(solved, dict) else {}


def _write_solutions(path: Path, solved: dict[str, Any]) -> None:
    """Replace ``path`` with ``solved`` in one step (a reader sees the old or the new file);
    a file that cannot be written is left (the next process solves again)."""
    text = json.dumps({"solved_with": _SOLVED_WITH, "solved": solved}, sort_keys=True)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".lyapunov-", suffix=".tmp")
    except OSError:
        return
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as out:
            out.write(text)
        os.replace(tmp, path)
    except OSError:
        Path(tmp).unlink(missing_ok=True)


class PIChannels:
    """Integrators and gains of the three channels.

    The controller reads :attr:`gains` (``Kp``, ``Ki``) to form ``-Kp e2 - Ki e1`` in its
    pseudo-control (eq. 57) and advances the integrators with
    :func:`adaptive.kernels.pi_advance` (here and in its compiled frame).

    Parameters
    ----------
    kp_1ps, ki_1ps2 : tuple of 3 float
        Proportional (1/s) and integral (1/s^2) gains, roll, pitch, yaw.
    integral_limit_rad : tuple of 3 float
        Clamp on the magnitude of each integral of the rate error.

    Raises
    ------
    ValueError
        When a gain or an integral limit is not positive.
    """

    def __init__(
        self,
        kp_1ps: tuple[float, float, float],
        ki_1ps2: tuple[float, float, float],
        integral_limit_rad: tuple[float, float, float],
    ) -> None:
        for kp, ki in zip(kp_1ps, ki_1ps2, strict=True):
            lyapunov_matrix(kp, ki)  # validates the gains
        if any(limit <= 0.0 for limit in integral_limit_rad):
            raise ValueError("integral limits must be positive")
        self.kp_1ps = tuple(kp_1ps)
        self.ki_1ps2 = tuple(ki_1ps2)
        self.integral_limit_rad = tuple(integral_limit_rad)
        #: (3, 3): Kp, Ki and the integral limits, one column per axis.
        self.gains = np.array([kp_1ps, ki_1ps2, integral_limit_rad], dtype=float)
        #: (3,) the integrals of the rate errors, rad.
        self.integral_rad = np.zeros(3)

    def reset(self) -> None:
        """Zero the integrators."""
        self.integral_rad[:] = 0.0

    def advance(
        self,
        error_radps: Sequence[float],
        alloc_residual_radps2: Sequence[float],
        dt_s: float,
    ) -> None:
        """Integrate the errors one frame, conditionally while saturated, and clamp.

        Parameters
        ----------
        error_radps : sequence of 3 float
            Rate errors ``w - w_ref``.
        alloc_residual_radps2 : sequence of 3 float
            Unmet demand ``M_alloc - B delta`` per axis (zero when nothing saturates).
        dt_s : float
            Frame length.
        """
        kernels.pi_advance(self.integral_rad, self.gains[2],
                           np.asarray(error_radps, dtype=float),
                           np.asarray(alloc_residual_radps2, dtype=float), float(dt_s))
