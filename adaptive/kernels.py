"""The per-frame arithmetic of the control laws, compiled: one source for every caller.

Every computation the paper's law makes in a frame is a function here: the reference models
(:mod:`adaptive.reference`), the PI integrators (:mod:`adaptive.pi`), the onboard model's
moments (:mod:`adaptive.inversion`), the networks (:mod:`adaptive.rbf`), the allocation with
its box-constrained QP (:mod:`adaptive.allocation`), the actuator model and the hedge
(:mod:`adaptive.hedging`), and :func:`paper_frame_begin` and :func:`paper_frame_end`, the
two halves of a frame of :meth:`adaptive.controller.Controller.step` built from them
(:func:`paper_frame_packed`, what the controller calls, runs both in one call on the frame's
arrays packed into three buffers). The frame's arrays are declared once,
:data:`FRAME_ARRAYS`: the controller packs them from it, :func:`unpack_frame` is generated
from it, and the two halves take them as one :class:`FrameArrays`. The topic modules
document the law and hold its state in numpy arrays; their classes call these functions, and
so does the controller's frame, inside compiled code. There is no second copy of any of it.

What the first compile costs: numba compiles every function a compiled function calls as a
unit of its own (typed, optimized, turned into machine code, with a wrapper for Python
calls), then links it into each caller and optimizes and emits the whole once more, at each
level of the calls. So the two halves of the frame are inlined into :func:`paper_frame_packed`
(:func:`jit_inlined`: typed as part of it, no unit of their own), the views are cut by
:func:`c_view` (a few instructions inlined, no unit at all, and C-contiguous, typed as the
arrays Python passes, so each function is compiled once for both callers), and the rest are
units of their own (inlining every function made the compile slower: one very large function
to type).

The functions are compiled by numba (``njit``) on their first call and cached on disk, once
per user and version of this file: in :func:`cache_folder` (``NF15B_HARNESS_CACHE_DIR``, else
``$XDG_CACHE_HOME/nf15b-harness/numba`` or ``~/.cache/nf15b-harness/numba``), in a folder
named by a hash of this file's content, so every process, worker and checkout of the same
version loads what the first one compiled (numba's own cache, ``__pycache__`` next to the
source, is keyed by the file's path and modification time instead). Where that folder cannot
be written the functions are compiled in memory in every process, after one warning line on
standard error (a process pool's parent, and ``harness serve`` before its link opens,
compile the shipped laws first: :func:`harness.flight.compiled.compile_law`). They are plain
Python with numba's switch ``NUMBA_DISABLE_JIT=1`` (the same source, much slower: for
debugging).

Rules that keep the compiled code the law it was in numpy:

- IEEE arithmetic in the order written (numba's default: no fast-math, no reassociation or
  contraction), so a function gives the numbers its Python reading gives; sums that numpy
  handed to BLAS (matrix products) are now plain loops, which differ from BLAS in the last
  bits only;
- every compiled function that calls another is in this one file: numba invalidates a cached
  function when its own source file changes, not when a function it calls in another file
  does ("Notes on caching", numba documentation), so a change here recompiles everything
  that depends on it;
- module-level names used inside are constants (numba freezes globals at compile time).
"""

from __future__ import annotations

import hashlib
import math
import os
import sys
import tempfile
from collections import namedtuple
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numba import config, njit, typeof, types
from numba.core import cgutils
from numba.core.caching import CacheImpl, FunctionCache, _CacheLocator
from numba.core.imputils import impl_ret_borrowed
from numba.core.runtime import nrt
from numba.extending import intrinsic

#: Environment variable naming the folder of the compiled law's cache.
CACHE_DIR_VARIABLE = "NF15B_HARNESS_CACHE_DIR"
_SOURCE = Path(__file__).resolve()
#: Hash of this file's content: the version of the compiled code its cache holds.
SOURCE_HASH = hashlib.sha256(_SOURCE.read_bytes()).hexdigest()[:16]


def cache_folder() -> Path:
    """The folder the compiled functions of this file are cached in, for this version.

    Returns
    -------
    Path
        ``BASE/kernels-HASH``: ``BASE`` is ``NF15B_HARNESS_CACHE_DIR`` when set, else
        ``$XDG_CACHE_HOME/nf15b-harness/numba`` (``~/.cache`` without ``XDG_CACHE_HOME``, the
        XDG Base Directory Specification's default); ``HASH`` is :data:`SOURCE_HASH`.
    """
    base = os.environ.get(CACHE_DIR_VARIABLE)
    if not base:
        xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = os.path.join(xdg, "nf15b-harness", "numba")
    return Path(base) / f"kernels-{SOURCE_HASH}"


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


class _VersionCacheLocator(_CacheLocator):
    """numba's cache locator for this file's functions: :func:`cache_folder`, fresh while
    the file's content hash is the same (numba's own locators compare the file's path and
    modification time, so each checkout and each edit-and-revert compiled again)."""

    def __init__(self, py_func: Callable[..., Any], folder: Path) -> None:
        self._lineno = py_func.__code__.co_firstlineno
        self._folder = folder
        self._py_file = str(_SOURCE)  # numba's warning of a function it cannot cache names it

    def get_cache_path(self) -> str:
        return str(self._folder)

    def get_source_stamp(self) -> str:
        return SOURCE_HASH

    def get_disambiguator(self) -> str:
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func: Callable[..., Any], py_file: str
                      ) -> _VersionCacheLocator | None:
        if Path(py_file).resolve() != _SOURCE:
            return None  # another file's function: numba's own locators
        return cls(py_func, cache_folder())


def _use_cache() -> bool:
    """Whether this file's functions are cached (:func:`cache_folder` is writable); if not,
    one warning line on standard error."""
    folder = cache_folder()
    if not _writable(folder):
        print(f"nf15b-harness: warning: {folder}: cannot write the compiled law's cache "
              "there; compiling it in memory in this process (set "
              f"{CACHE_DIR_VARIABLE} to a writable folder)", file=sys.stderr)
        return False
    if _VersionCacheLocator not in CacheImpl._locator_classes:
        CacheImpl._locator_classes.insert(0, _VersionCacheLocator)
    return True


_CACHED = _use_cache()


class _LoadingCache(FunctionCache):
    """numba's cache of one of this file's functions (what ``njit(cache=True)`` makes),
    whose load does not first set numba's compiler up.

    numba's own load (``FunctionCache.load_overload``) refreshes the target context first:
    it imports and installs every typing and lowering registry of the compiler, about 0.3 s
    of CPU in a process's first call of a cached function, most of it (the first
    ``build_law`` of ``paper_stab_lock``: 0.30 to 0.40 s, against 0.06 to 0.09 s so, by
    ``time.process_time``). The functions here are machine code compiled in nopython mode
    without ``parallel``, with no object-mode block and no ufunc: running one needs numba's
    runtime (NRT, initialized here) and the symbols numba registers when it makes the
    target context, not the compiler's registries. numba refreshes the context before it
    compiles anything (``numba.core.compiler.CompilerBase``), so a cache miss compiles as
    before.
    """

    def load_overload(self, sig: Any, target_context: Any) -> Any:
        """The cached compile result of ``sig``, or None (numba's ``Cache`` protocol).

        Parameters
        ----------
        sig : numba signature
            The argument types.
        target_context : numba.core.base.BaseContext
            The dispatcher's target context.

        Returns
        -------
        numba.core.compiler.CompileResult or None
        """
        nrt.rtsys.initialize(target_context)
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)
        return None  # the guard swallowed a spurious I/O error: compiled instead


def _cached(dispatcher: Any) -> Any:
    """``dispatcher`` cached on disk by :class:`_LoadingCache` (``njit``'s ``cache=True``,
    whose ``enable_caching`` makes a ``FunctionCache``); with ``NUMBA_DISABLE_JIT=1`` the
    plain function, as ``njit`` gives it."""
    if not config.DISABLE_JIT:
        dispatcher._cache = _LoadingCache(dispatcher.py_func)
    return dispatcher


def jit(func: Callable[..., Any]) -> Callable[..., Any]:
    """How every function here is compiled: cached in :func:`cache_folder` when it can be
    written (loaded by :class:`_LoadingCache`), else compiled in every process; division by
    zero gives inf or NaN as in numpy (no Python exception checks in the compiled code).

    Parameters
    ----------
    func : callable
        The Python function.

    Returns
    -------
    callable
        The compiled dispatcher.
    """
    if not _CACHED:
        return njit(error_model="numpy")(func)
    try:
        return _cached(njit(error_model="numpy")(func))
    except RuntimeError:  # numba: "cannot cache function ...: no locator available"
        return njit(error_model="numpy")(func)


def jit_inlined(func: Callable[..., Any]) -> Callable[..., Any]:
    """:func:`jit`, and inlined into the compiled functions that call it (numba's
    ``inline="always"``: its code is typed and compiled as part of theirs, not compiled
    once more as a function of its own).

    Parameters
    ----------
    func : callable
        The Python function.

    Returns
    -------
    callable
        The compiled dispatcher.
    """
    if not _CACHED:
        return njit(error_model="numpy", inline="always")(func)
    return _cached(njit(error_model="numpy", inline="always")(func))

# --- reference models (adaptive.reference) ---------------------------------------------------
# state: (2, 3) float, rates (row 0) and model accelerations (row 1; roll's is unused);
# shape: (5,) float, roll tau, pitch wn, pitch zeta, yaw wn, yaw zeta


@jit
def first_order_accel(rate: float, tau_s: float, cmd: float) -> float:
    """Unhedged acceleration of a first-order reference, rad/s^2.

    Parameters
    ----------
    rate : float
        Reference rate, rad/s.
    tau_s : float
        Time constant, s.
    cmd : float
        Rate command, rad/s.

    Returns
    -------
    float
        ``(cmd - rate) / tau_s``.
    """
    return (cmd - rate) / tau_s


@jit
def first_order_rate(rate: float, tau_s: float, cmd: float, hedge: float, dt_s: float) -> float:
    """The rate of a first-order reference one frame on (explicit Euler, hedge subtracted).

    Parameters
    ----------
    rate : float
        Reference rate, rad/s.
    tau_s : float
        Time constant, s.
    cmd : float
        Rate command, rad/s.
    hedge : float
        Pseudo-control hedge, rad/s^2.
    dt_s : float
        Frame length, s.

    Returns
    -------
    float
        The next rate, rad/s.
    """
    return rate + dt_s * (first_order_accel(rate, tau_s, cmd) - hedge)


@jit
def second_order_state(rate: float, accel: float, wn: float, zeta: float, cmd: float,
                       hedge: float, dt_s: float) -> tuple[float, float]:
    """A second-order reference one frame on (explicit Euler; the hedge is subtracted
    from the rate's derivative only).

    Parameters
    ----------
    rate, accel : float
        Reference rate (rad/s) and model acceleration (rad/s^2).
    wn, zeta : float
        Natural frequency (rad/s) and damping ratio.
    cmd : float
        Rate command, rad/s.
    hedge : float
        Pseudo-control hedge, rad/s^2.
    dt_s : float
        Frame length, s.

    Returns
    -------
    tuple of float
        The next rate and model acceleration.
    """
    jerk = wn * wn * (cmd - rate) - 2.0 * zeta * wn * accel
    return rate + dt_s * (accel - hedge), accel + dt_s * jerk


@jit
def reference_reset(state: np.ndarray, rates: np.ndarray) -> None:
    """Start the three reference models at ``rates`` with zero acceleration.

    Parameters
    ----------
    state : numpy.ndarray
        (2, 3) rates and model accelerations, written.
    rates : numpy.ndarray
        (3,) initial rates, rad/s.
    """
    for axis in range(3):
        state[0, axis] = rates[axis]
        state[1, axis] = 0.0


@jit
def reference_accels(state: np.ndarray, shape: np.ndarray,
                     cmd: np.ndarray) -> tuple[float, float, float]:
    """Unhedged accelerations of the three reference models at their current states.

    Parameters
    ----------
    state : numpy.ndarray
        (2, 3) rates and model accelerations.
    shape : numpy.ndarray
        (5,) roll tau, pitch wn and zeta, yaw wn and zeta.
    cmd : numpy.ndarray
        (3,) rate commands, rad/s.

    Returns
    -------
    tuple of 3 float
        rad/s^2.
    """
    return (first_order_accel(state[0, 0], shape[0], cmd[0]), state[1, 1], state[1, 2])


@jit
def reference_advance(state: np.ndarray, shape: np.ndarray, cmd: np.ndarray,
                      hedge: np.ndarray, dt_s: float) -> None:
    """Advance the three reference models one frame, each with its hedge.

    Parameters
    ----------
    state : numpy.ndarray
        (2, 3) rates and model accelerations, advanced in place.
    shape : numpy.ndarray
        (5,) roll tau, pitch wn and zeta, yaw wn and zeta.
    cmd : numpy.ndarray
        (3,) rate commands, rad/s.
    hedge : numpy.ndarray
        (3,) hedges, rad/s^2.
    dt_s : float
        Frame length, s.
    """
    state[0, 0] = first_order_rate(state[0, 0], shape[0], cmd[0], hedge[0], dt_s)
    for axis in (1, 2):
        state[0, axis], state[1, axis] = second_order_state(
            state[0, axis], state[1, axis], shape[2 * axis - 1], shape[2 * axis], cmd[axis],
            hedge[axis], dt_s)


@jit
def reference_trajectory(state: np.ndarray, shape: np.ndarray, commands: np.ndarray,
                         dt_s: float, rates: np.ndarray) -> None:
    """The three reference models through a sequence of frames, without hedge.

    Parameters
    ----------
    state : numpy.ndarray
        (2, 3) rates and model accelerations (as for :func:`reference_advance`), advanced in
        place past the last frame.
    shape : numpy.ndarray
        (5,) roll tau, pitch wn and zeta, yaw wn and zeta.
    commands : numpy.ndarray
        (frames, 3) rate commands of every frame, rad/s.
    dt_s : float
        Frame length, s.
    rates : numpy.ndarray
        (frames, 3) set to the reference rates of every frame, before its advance, rad/s.
    """
    hedge = np.zeros(3)
    for frame in range(commands.shape[0]):
        for axis in range(3):
            rates[frame, axis] = state[0, axis]
        reference_advance(state, shape, commands[frame], hedge, dt_s)


# --- PI integrators (adaptive.pi) ------------------------------------------------------------


@jit
def pi_advance(integral: np.ndarray, limit: np.ndarray, error: np.ndarray,
               residual: np.ndarray, dt_s: float) -> None:
    """Integrate the rate errors one frame, conditionally while saturated, and clamp.

    Parameters
    ----------
    integral : numpy.ndarray
        (3,) integrals of the rate errors, rad, advanced in place.
    limit : numpy.ndarray
        (3,) clamp on each integral, rad.
    error : numpy.ndarray
        (3,) rate errors ``w - w_ref``, rad/s.
    residual : numpy.ndarray
        (3,) unmet demand ``M_alloc - B delta``, rad/s^2 (zero when nothing saturates): an
        axis whose error would raise it is not integrated.
    dt_s : float
        Frame length, s.
    """
    for axis in range(integral.shape[0]):
        if error[axis] * residual[axis] < 0.0:
            continue  # would raise a demand the actuators cannot meet
        value = integral[axis] + dt_s * error[axis]
        bound = limit[axis]
        if not value > -bound:
            value = -bound
        if not value < bound:
            value = bound
        integral[axis] = value


@jit
def _lyapunov_terms(p_entries: np.ndarray, e1: np.ndarray, e2: np.ndarray, v0: np.ndarray,
                    bpe: np.ndarray, norm: np.ndarray) -> None:
    """``e^T P e``, ``B^T P e`` and ``|e|`` per axis for ``e = [e1, e2]`` (into the last three
    arrays); ``p_entries[axis]`` holds P00, P01, P11 of that axis."""
    for axis in range(e1.shape[0]):
        p00, p01, p11 = p_entries[axis, 0], p_entries[axis, 1], p_entries[axis, 2]
        a, b = e1[axis], e2[axis]
        v0[axis] = p00 * a * a + 2.0 * p01 * a * b + p11 * b * b
        bpe[axis] = p01 * a + p11 * b
        norm[axis] = math.sqrt(a * a + b * b)


# --- onboard model (adaptive.inversion) ------------------------------------------------------
# aero: (3, 4) float, rows L, M, N: [Cl0, Clb, Clp, Clr], [Cm0, Cma, Cmq + Cmadot, 0],
# [Cn0, Cnb, Cnp, Cnr]; geometry: (3,) S, b, c; scheduled_index: (k,) int, the positions of
# the scheduled surfaces in the measured positions; scheduled_coeffs: (k, 3) their (Cl, Cm, Cn)

#: Lowest airspeed of the rate terms' b / 2V, ft/s.
MIN_SPEED_FPS = 1.0


@jit
def aero_moment(aero: np.ndarray, geometry: np.ndarray, scheduled_index: np.ndarray,
                scheduled_coeffs: np.ndarray, p: float, q: float, r: float, alpha: float,
                beta: float, vtrue: float, qbar: float,
                positions: np.ndarray) -> tuple[float, float, float]:
    """Base aerodynamic moments (L, M, N) with the measured scheduled-surface terms.

    Parameters
    ----------
    aero : numpy.ndarray
        (3, 4) base coefficients of L, M, N (see the section notes above).
    geometry : numpy.ndarray
        (3,) S, b, c-bar.
    scheduled_index : numpy.ndarray
        (k,) int, where each scheduled surface is in ``positions``.
    scheduled_coeffs : numpy.ndarray
        (k, 3) their (Cl, Cm, Cn) per rad.
    p, q, r : float
        Body rates, rad/s.
    alpha, beta : float
        Angle of attack and sideslip, rad.
    vtrue : float
        True airspeed, ft/s (at least :data:`MIN_SPEED_FPS` in the rate terms).
    qbar : float
        Dynamic pressure, lbf/ft^2.
    positions : numpy.ndarray
        (8,) surface positions, rad.

    Returns
    -------
    tuple of 3 float
        (L, M, N), lbf ft.
    """
    s, b, c = geometry[0], geometry[1], geometry[2]
    v = max(vtrue, MIN_SPEED_FPS)
    kb = b / (2.0 * v)
    kc = c / (2.0 * v)
    cl = aero[0, 0] + aero[0, 1] * beta + kb * (aero[0, 2] * p + aero[0, 3] * r)
    cm = aero[1, 0] + aero[1, 1] * alpha + kc * aero[1, 2] * q
    cn = aero[2, 0] + aero[2, 1] * beta + kb * (aero[2, 2] * p + aero[2, 3] * r)
    for j in range(scheduled_index.shape[0]):
        d = positions[scheduled_index[j]]
        cl += scheduled_coeffs[j, 0] * d
        cm += scheduled_coeffs[j, 1] * d
        cn += scheduled_coeffs[j, 2] * d
    return (qbar * s * b * cl, qbar * s * c * cm, qbar * s * b * cn)


@jit
def free_accel(inertia: np.ndarray, p: float, q: float, r: float, moment_l: float,
               moment_m: float, moment_n: float) -> tuple[float, float, float]:
    """``I^-1 (M_aero - w x I w)``: the angular acceleration with the surfaces at zero.

    Parameters
    ----------
    inertia : numpy.ndarray
        (2, 3, 3) the inertia tensor and its inverse, slug ft^2.
    p, q, r : float
        Body rates, rad/s.
    moment_l, moment_m, moment_n : float
        Aerodynamic moments, lbf ft.

    Returns
    -------
    tuple of 3 float
        rad/s^2.
    """
    i = inertia[0]
    hx = i[0, 0] * p + i[0, 1] * q + i[0, 2] * r
    hy = i[1, 0] * p + i[1, 1] * q + i[1, 2] * r
    hz = i[2, 0] * p + i[2, 1] * q + i[2, 2] * r
    mx = moment_l - (q * hz - r * hy)
    my = moment_m - (r * hx - p * hz)
    mz = moment_n - (p * hy - q * hx)
    a = inertia[1]
    return (a[0, 0] * mx + a[0, 1] * my + a[0, 2] * mz,
            a[1, 0] * mx + a[1, 1] * my + a[1, 2] * mz,
            a[2, 0] * mx + a[2, 1] * my + a[2, 2] * mz)


@jit
def scale_into(scale: float, matrix: np.ndarray, out: np.ndarray) -> None:
    """``out = scale * matrix`` (the effectiveness ``qbar * I^-1 G`` from its value per psf).

    Parameters
    ----------
    scale : float
        The factor.
    matrix : numpy.ndarray
        2-D array.
    out : numpy.ndarray
        Array of its shape, written.
    """
    rows, cols = matrix.shape
    for i in range(rows):
        for j in range(cols):
            out[i, j] = scale * matrix[i, j]


# --- RBF networks (adaptive.rbf) -------------------------------------------------------------
# Per-slot arrays of shape (axes, slots): float rows of ``slot_f`` and int rows of ``slot_i``;
# per-axis arrays of shape (axes,): float rows of ``axis_f`` and int rows of ``axis_i``.
WEIGHT, FLOOR, THRESHOLD, PHI, SEEN = 0, 1, 2, 3, 4
SLOT_F_ROWS = 5
STREAK, BONUS, ACTIVE = 0, 1, 2
SLOT_I_ROWS = 3
PREVIOUS_V0, OUTPUT, COEFFICIENT = 0, 1, 2
AXIS_F_ROWS = 3
COUNT, ADDED, PRUNED, CAP_HIT = 0, 1, 2, 3
AXIS_I_ROWS = 4
# ``params`` entries (float) and ``clock`` entries (int)
K, RATE, BOUND, ADD_STEPS, PRUNE_STEPS, PRUNE_FLOOR, INIT_GAIN, ALPHA, SELF_ORGANIZING = range(9)
NET_PARAMS = 9
PRUNE_COUNTDOWN, FILTER_STARTED = 0, 1
CLOCK_SIZE = 2
#: Streak bonus of a free slot: it never blocks growth and is never pruned.
FREE_STREAK = 2**40
#: Exponent of a free slot's Gaussian (its activation is 0).
FREE_EXPONENT = -1e30


@jit
def _activations(lin: np.ndarray, active: np.ndarray, x: np.ndarray, k: float,
                 out: np.ndarray) -> None:
    """phi of every slot at ``x`` into ``out`` (0 for free slots).

    ``lin[axis, slot]`` holds ``[2 k c, -k |c|^2]`` of the node's center c, so the exponent
    ``-k |x - c|^2`` is ``lin . [x, 1] - k |x|^2``.
    """
    axes, slots, width = lin.shape
    dim = width - 1
    xx = 0.0
    for j in range(dim):
        xx += x[j] * x[j]
    for axis in range(axes):
        for slot in range(slots):
            if active[axis, slot] == 0:
                out[axis, slot] = 0.0
                continue
            exponent = lin[axis, slot, dim]
            for j in range(dim):
                exponent += lin[axis, slot, j] * x[j]
            out[axis, slot] = math.exp(exponent - k * xx)


@jit
def place_node(lin: np.ndarray, centers: np.ndarray, slot_f: np.ndarray, slot_i: np.ndarray,
               axis_i: np.ndarray, params: np.ndarray, axis: int, center: np.ndarray,
               weight: float) -> int:
    """Put a node into the first free slot of an axis (the caller checks the cap).

    Parameters
    ----------
    lin : numpy.ndarray
        (axes, slots, dim + 1) ``[2 k c, -k |c|^2]`` of each slot's center c.
    centers : numpy.ndarray
        (axes, slots, dim) the centers.
    slot_f, slot_i : numpy.ndarray
        Per-slot float and int rows (section notes above).
    axis_i : numpy.ndarray
        Per-axis int rows.
    params : numpy.ndarray
        The networks' settings (K, PRUNE_FLOOR, ...).
    axis : int
        The axis.
    center : numpy.ndarray
        (dim,) the new node's center.
    weight : float
        Its initial weight.

    Returns
    -------
    int
        The slot.
    """
    slots = lin.shape[1]
    slot = 0
    while slot < slots - 1 and slot_i[ACTIVE, axis, slot] != 0:
        slot += 1
    k = params[K]
    dim = centers.shape[2]
    cc = 0.0
    for j in range(dim):
        centers[axis, slot, j] = center[j]
        lin[axis, slot, j] = 2.0 * k * center[j]
        cc += center[j] * center[j]
    lin[axis, slot, dim] = -k * cc
    slot_f[WEIGHT, axis, slot] = weight
    slot_f[FLOOR, axis, slot] = params[PRUNE_FLOOR]
    slot_f[THRESHOLD, axis, slot] = 1.0
    slot_i[ACTIVE, axis, slot] = 1
    slot_i[STREAK, axis, slot] = 0
    slot_i[BONUS, axis, slot] = 0
    axis_i[COUNT, axis] += 1
    return slot


@jit
def network_step(lin: np.ndarray, centers: np.ndarray, slot_f: np.ndarray,
                 slot_i: np.ndarray, axis_f: np.ndarray, axis_i: np.ndarray,
                 x_filtered: np.ndarray, clock: np.ndarray, params: np.ndarray,
                 x: np.ndarray, v0: np.ndarray, bpe: np.ndarray, error: np.ndarray,
                 error_norm: np.ndarray) -> None:
    """Grow, prune and adapt the networks on one sample; outputs into the OUTPUT row.

    The rules are those of :mod:`adaptive.rbf` (its module notes); the arrays are
    :class:`adaptive.rbf.RBFNetworks`' (:attr:`~adaptive.rbf.RBFNetworks.arrays`).

    Parameters
    ----------
    lin : numpy.ndarray
        (axes, slots, dim + 1) ``[2 k c, -k |c|^2]`` of each node's center c.
    centers : numpy.ndarray
        (axes, slots, dim) the centers.
    slot_f : numpy.ndarray
        (SLOT_F_ROWS, axes, slots) weights, floors, thresholds, activations.
    slot_i : numpy.ndarray
        (SLOT_I_ROWS, axes, slots) int: streaks, growth bonus, active flags.
    axis_f : numpy.ndarray
        (AXIS_F_ROWS, axes) previous V0, outputs, this step's weight-law coefficients.
    axis_i : numpy.ndarray
        (AXIS_I_ROWS, axes) int: node counts, nodes added and pruned, cap hits.
    x_filtered : numpy.ndarray
        (dim,) the low-passed input of the growth and pruning tests.
    clock : numpy.ndarray
        (CLOCK_SIZE,) int: steps to the next pruning check, filter started.
    params : numpy.ndarray
        (NET_PARAMS,) the settings.
    x : numpy.ndarray
        (dim,) the input.
    v0, bpe, error, error_norm : numpy.ndarray
        (axes,) ``e^T P e``, ``B^T P e``, the rate error ``e2`` and ``|e|``.
    """
    phi, seen = slot_f[PHI], slot_f[SEEN]
    axes, slots = phi.shape
    active = slot_i[ACTIVE]
    _activations(lin, active, x, params[K], phi)
    coefficient = axis_f[COEFFICIENT]  # dt gamma^-1 B^T P e per axis, 0 where no update
    for axis in range(axes):
        axis_i[CAP_HIT, axis] = 0
        adapt = error_norm[axis] > params[BOUND]
        coefficient[axis] = params[RATE] * bpe[axis] if adapt else 0.0
    if params[SELF_ORGANIZING] != 0.0:
        # the growth and pruning tests look at phi of the low-passed input
        alpha = params[ALPHA]
        if alpha >= 1.0:
            for axis in range(axes):
                for slot in range(slots):
                    seen[axis, slot] = phi[axis, slot]
        else:
            for j in range(x.shape[0]):
                if clock[FILTER_STARTED] == 0:
                    x_filtered[j] = x[j]
                else:
                    x_filtered[j] += alpha * (x[j] - x_filtered[j])
            clock[FILTER_STARTED] = 1
            _activations(lin, active, x_filtered, params[K], seen)
        # "decreasing or about zero" streaks
        streak, bonus, threshold = slot_i[STREAK], slot_i[BONUS], slot_f[THRESHOLD]
        longest = 0
        for axis in range(axes):
            for slot in range(slots):
                below = seen[axis, slot] < threshold[axis, slot]
                streak[axis, slot] = (streak[axis, slot] + 1) if below else 0
                longest = max(longest, streak[axis, slot])
        # pruning: streaks grow by at most 1 a step, so the check is only made when due
        prune_steps = int(params[PRUNE_STEPS])
        clock[PRUNE_COUNTDOWN] -= 1
        if clock[PRUNE_COUNTDOWN] <= 0:
            if longest >= prune_steps:
                longest = 0
                for axis in range(axes):
                    for slot in range(slots):
                        if streak[axis, slot] >= prune_steps:  # free the slot
                            for j in range(lin.shape[2] - 1):
                                lin[axis, slot, j] = 0.0
                            lin[axis, slot, lin.shape[2] - 1] = FREE_EXPONENT
                            slot_f[WEIGHT, axis, slot] = 0.0
                            slot_f[FLOOR, axis, slot] = 0.0
                            threshold[axis, slot] = 0.0
                            active[axis, slot] = 0
                            streak[axis, slot] = 0
                            bonus[axis, slot] = FREE_STREAK
                            phi[axis, slot] = 0.0
                            seen[axis, slot] = 0.0
                            axis_i[COUNT, axis] -= 1
                            axis_i[PRUNED, axis] += 1
                        longest = max(longest, streak[axis, slot])
            clock[PRUNE_COUNTDOWN] = prune_steps - longest
        # growth: V0 increased and every node's phi decreasing for Na steps
        previous_v0 = axis_f[PREVIOUS_V0]
        for axis in range(axes):
            if error_norm[axis] > params[BOUND] and v0[axis] > previous_v0[axis]:
                ready = FREE_STREAK
                for slot in range(slots):
                    ready = min(ready, streak[axis, slot] + bonus[axis, slot])
                if ready >= int(params[ADD_STEPS]):
                    if axis_i[COUNT, axis] >= slots:
                        axis_i[CAP_HIT, axis] = 1
                    else:
                        slot = place_node(lin, centers, slot_f, slot_i, axis_i, params, axis,
                                          x, params[INIT_GAIN] * error[axis])
                        phi[axis, slot] = 1.0
                        seen[axis, slot] = 1.0
                        axis_i[ADDED, axis] += 1
                        coefficient[axis] = 0.0  # no weight update in an axis that grew
            previous_v0[axis] = v0[axis]
        floor = slot_f[FLOOR]
        for axis in range(axes):
            for slot in range(slots):
                threshold[axis, slot] = max(seen[axis, slot], floor[axis, slot])
    # the weight law and the outputs
    weights = slot_f[WEIGHT]
    output = axis_f[OUTPUT]
    for axis in range(axes):
        c = coefficient[axis]
        total = 0.0
        for slot in range(slots):
            if c != 0.0:
                weights[axis, slot] += phi[axis, slot] * c
            total += weights[axis, slot] * phi[axis, slot]
        output[axis] = total


# --- allocation (adaptive.allocation) --------------------------------------------------------
# limits: (3, n) float, position minimum, position maximum, largest step in one frame

#: What :func:`box_qp` returns when it finds no minimiser.
QP_FAILED = -1
#: A bound of the box QP is released when its multiplier is below -this times the size of
#: the terms of its gradient (a multiplier that is zero but for rounding stays).
_MULTIPLIER_TOL = 1e-10
#: Bound states of the box QP's variables.
_FREE, _AT_LOWER, _AT_UPPER, _FIXED = 0, -1, 1, 2


@jit
def frame_bounds_into(previous: np.ndarray, minimum: np.ndarray, maximum: np.ndarray,
                      step: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
    """The tighter of position and per-frame rate limits around ``previous``.

    Parameters
    ----------
    previous : numpy.ndarray
        (n,) previous commands, rad.
    minimum, maximum : numpy.ndarray
        (n,) position limits, rad.
    step : numpy.ndarray
        (n,) largest change in one frame, rad.
    lower, upper : numpy.ndarray
        (n,) the bounds, written.
    """
    for i in range(previous.shape[0]):
        lower[i] = max(minimum[i], previous[i] - step[i])
        upper[i] = min(maximum[i], previous[i] + step[i])


@jit
def unconstrained_into(project: np.ndarray, lift: np.ndarray, modes: np.ndarray,
                       moment: np.ndarray, scale: float, out: np.ndarray) -> None:
    """The exact unconstrained minimiser of the allocation for ``B = scale * B0`` (see
    :meth:`adaptive.allocation.Allocator.prepare_unconstrained`).

    Parameters
    ----------
    project : numpy.ndarray
        (k, 3) ``V^T R^-1/2 B0^T``.
    lift : numpy.ndarray
        (n, k) ``R^-1/2 V``.
    modes : numpy.ndarray
        (k,) the eigenvalues l > 0.
    moment : numpy.ndarray
        (3,) moment to allocate, rad/s^2.
    scale : float
        The scale (dynamic pressure, psf).
    out : numpy.ndarray
        (n,) the deflections, written.
    """
    n = lift.shape[0]
    for i in range(n):
        out[i] = 0.0
    for j in range(modes.shape[0]):
        c = project[j, 0] * moment[0] + project[j, 1] * moment[1] + project[j, 2] * moment[2]
        c *= scale / (scale * scale * modes[j] + 1.0)
        for i in range(n):
            out[i] += lift[i, j] * c


@jit
def within(x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> bool:
    """Whether every ``x`` is within its bounds (False for NaN).

    Parameters
    ----------
    x, lower, upper : numpy.ndarray
        (n,) values and their bounds.

    Returns
    -------
    bool
    """
    for i in range(x.shape[0]):
        if not (x[i] >= lower[i] and x[i] <= upper[i]):
            return False
    return True


@jit
def qp_terms(b: np.ndarray, moment: np.ndarray, regularization: np.ndarray,
             hessian: np.ndarray, linear: np.ndarray) -> None:
    """``H = B^T B + diag(R)`` and ``f = -B^T m``: the allocation QP
    ``min ||B x - m||^2 + x^T diag(R) x`` as ``min x^T H x / 2 + f^T x``.

    Parameters
    ----------
    b : numpy.ndarray
        (3, n) effectiveness, rad/s^2 per rad.
    moment : numpy.ndarray
        (3,) moment to allocate, rad/s^2.
    regularization : numpy.ndarray
        (n,) ``lambda W^2``.
    hessian : numpy.ndarray
        (n, n) H, written.
    linear : numpy.ndarray
        (n,) f, written.
    """
    rows, n = b.shape
    for i in range(n):
        total = 0.0
        for k in range(rows):
            total += moment[k] * b[k, i]
        linear[i] = -total
        for j in range(n):
            total = 0.0
            for k in range(rows):
                total += b[k, i] * b[k, j]
            hessian[i, j] = total
        hessian[i, i] += regularization[i]


@jit
def _solve_free(hessian: np.ndarray, rhs: np.ndarray, state: np.ndarray, chol: np.ndarray,
                out: np.ndarray) -> bool:
    """Solve ``H[F, F] y = rhs[F]`` over the free variables F (``state == 0``) by Cholesky
    (factor in ``chol``); ``out[F] = y``, the others untouched. False when ``H[F, F]`` is
    not positive definite."""
    n = state.shape[0]
    for a in range(n):  # L L^T = H[F, F], rows and columns of fixed variables skipped
        if state[a] != _FREE:
            continue
        for b in range(a + 1):
            if state[b] != _FREE:
                continue
            total = hessian[a, b]
            for k in range(b):
                if state[k] == _FREE:
                    total -= chol[a, k] * chol[b, k]
            if a == b:
                if not total > 0.0:
                    return False
                chol[a, a] = math.sqrt(total)
            else:
                chol[a, b] = total / chol[b, b]
    for a in range(n):  # L z = rhs
        if state[a] == _FREE:
            total = rhs[a]
            for k in range(a):
                if state[k] == _FREE:
                    total -= chol[a, k] * out[k]
            out[a] = total / chol[a, a]
    for a in range(n - 1, -1, -1):  # L^T y = z
        if state[a] == _FREE:
            total = out[a]
            for k in range(a + 1, n):
                if state[k] == _FREE:
                    total -= chol[k, a] * out[k]
            out[a] = total / chol[a, a]
    return True


@jit
def _gradient(hessian: np.ndarray, linear: np.ndarray, x: np.ndarray, grad: np.ndarray,
              size: np.ndarray) -> None:
    """``grad = H x + f``; ``size`` the sum of the magnitudes of its terms."""
    n = x.shape[0]
    for i in range(n):
        total = linear[i]
        magnitude = abs(linear[i])
        for j in range(n):
            term = hessian[i, j] * x[j]
            total += term
            magnitude += abs(term)
        grad[i] = total
        size[i] = magnitude


@jit
def box_qp(hessian: np.ndarray, linear: np.ndarray, lower: np.ndarray, upper: np.ndarray,
           x: np.ndarray, state: np.ndarray, work: np.ndarray) -> int:
    """Minimise ``x^T H x / 2 + f^T x`` subject to ``lower <= x <= upper``.

    A primal active-set method (Nocedal and Wright, *Numerical Optimization*, 2nd ed.,
    Algorithm 16.3) for a symmetric positive definite ``H``: the minimiser is unique, so
    the method ends at it whatever its path. It starts from the unconstrained minimiser
    clipped to the bounds, takes Newton steps on the free variables up to the first bound
    they reach (which then holds its variable), and at a face's minimiser releases the bound
    whose multiplier is most negative, until none is. The same method for control allocation:
    Harkegard, "Efficient active set algorithms for solving constrained least squares
    problems in aircraft control allocation", IEEE CDC 2002.

    Parameters
    ----------
    hessian : numpy.ndarray
        (n, n) symmetric positive definite H.
    linear : numpy.ndarray
        (n,) f.
    lower, upper : numpy.ndarray
        (n,) bounds, ``lower <= upper`` (equal bounds fix a variable).
    x : numpy.ndarray
        (n,) output: the minimiser, within the bounds.
    state : numpy.ndarray
        (n,) int64 output: 0 for a free variable, -1 or 1 at its lower or upper bound, 2
        fixed by equal bounds.
    work : numpy.ndarray
        (n + 3, n) float workspace.

    Returns
    -------
    int
        The number of variables a bound holds at the minimiser (0 when the unconstrained
        minimiser is within the bounds), or :data:`QP_FAILED`: inconsistent or non-finite
        bounds, a non-finite or indefinite problem, or no end in ``4 n + 10`` steps (``x``
        is then meaningless).
    """
    n = x.shape[0]
    chol, grad, size, step = work[:n], work[n], work[n + 1], work[n + 2]
    for i in range(n):
        if not (lower[i] <= upper[i] and math.isfinite(lower[i]) and math.isfinite(upper[i])
                and math.isfinite(linear[i])):
            return QP_FAILED
        for j in range(n):
            if not math.isfinite(hessian[i, j]):
                return QP_FAILED
        state[i] = _FREE
        grad[i] = -linear[i]
    if not _solve_free(hessian, grad, state, chol, x):  # the unconstrained minimiser
        return QP_FAILED
    for i in range(n):
        if lower[i] == upper[i]:
            x[i], state[i] = lower[i], _FIXED
        elif x[i] <= lower[i]:
            x[i], state[i] = lower[i], _AT_LOWER
        elif x[i] >= upper[i]:
            x[i], state[i] = upper[i], _AT_UPPER
    for _ in range(4 * n + 10):
        free = 0
        for i in range(n):
            if state[i] == _FREE:
                free += 1
        if free:  # the Newton step on the free variables, up to the first bound
            _gradient(hessian, linear, x, grad, size)
            for i in range(n):
                grad[i] = -grad[i]
            if not _solve_free(hessian, grad, state, chol, step):
                return QP_FAILED
            fraction, blocking, side = 1.0, -1, _FREE
            for i in range(n):
                if state[i] != _FREE:
                    continue
                if step[i] < 0.0 and x[i] + step[i] < lower[i]:
                    reach = (lower[i] - x[i]) / step[i]
                    if reach < fraction:
                        fraction, blocking, side = reach, i, _AT_LOWER
                elif step[i] > 0.0 and x[i] + step[i] > upper[i]:
                    reach = (upper[i] - x[i]) / step[i]
                    if reach < fraction:
                        fraction, blocking, side = reach, i, _AT_UPPER
            for i in range(n):
                if state[i] == _FREE:
                    x[i] += fraction * step[i]
            if blocking >= 0:
                x[blocking] = lower[blocking] if side == _AT_LOWER else upper[blocking]
                state[blocking] = side
                continue
        # x minimises over the face: release the bound with the most negative multiplier
        _gradient(hessian, linear, x, grad, size)
        release, worst = -1, 0.0
        for i in range(n):
            if state[i] == _AT_LOWER or state[i] == _AT_UPPER:
                multiplier = grad[i] if state[i] == _AT_LOWER else -grad[i]
                if multiplier < -_MULTIPLIER_TOL * size[i] and multiplier < worst:
                    release, worst = i, multiplier
        if release < 0:
            held = 0
            for i in range(n):
                if state[i] != _FREE:
                    held += 1
                x[i] = min(max(x[i], lower[i]), upper[i])
            return held
        state[release] = _FREE
    return QP_FAILED


# --- actuator model and hedge (adaptive.hedging) ---------------------------------------------
# state: (2, n) float, lag state (row 0) and position (row 1); coefficients: (2, n) float,
# lag decay over a frame exp(-lag dt) and largest step rate dt


@jit
def actuator_reset(state: np.ndarray, minimum: np.ndarray, maximum: np.ndarray,
                   positions: np.ndarray) -> None:
    """Lag state and position of every surface at ``positions``, clipped to the limits.

    Parameters
    ----------
    state : numpy.ndarray
        (2, n) lag states and positions, written.
    minimum, maximum : numpy.ndarray
        (n,) position limits, rad.
    positions : numpy.ndarray
        (n,) positions, rad.
    """
    for i in range(state.shape[1]):
        value = min(max(positions[i], minimum[i]), maximum[i])
        state[0, i] = value
        state[1, i] = value


@jit
def actuator_advance(state: np.ndarray, coefficients: np.ndarray, cmd: np.ndarray,
                     mean: np.ndarray) -> None:
    """Run the actuator model one frame with ``cmd``; the mean position over it into
    ``mean``.

    Commands and the starting state are inside the position limits, and so then is every
    lag output and every rate-limited step towards it: no position clip.

    Parameters
    ----------
    state : numpy.ndarray
        (2, n) lag states and positions, advanced in place.
    coefficients : numpy.ndarray
        (2, n) lag decay over a frame and largest step in one frame.
    cmd : numpy.ndarray
        (n,) commands, rad.
    mean : numpy.ndarray
        (n,) the mean positions over the frame, written.
    """
    for i in range(cmd.shape[0]):
        c = cmd[i]
        start = state[1, i]
        lag = (state[0, i] - c) * coefficients[0, i] + c
        move = lag - start
        step = coefficients[1, i]
        if move > step:  # rate limit (step > 0): min(max(move, -step), step)
            move = step
        elif move < -step:
            move = -step
        state[0, i] = lag
        state[1, i] = start + move
        mean[i] = move * 0.5 + start


@jit
def unmet_into(demand: np.ndarray, b: np.ndarray, achieved: np.ndarray,
               out: np.ndarray) -> None:
    """``out = demand - B achieved``: the demand the positions ``achieved`` do not meet.

    Parameters
    ----------
    demand : numpy.ndarray
        (3,) demanded pseudo-moment, rad/s^2.
    b : numpy.ndarray
        (3, n) effectiveness, rad/s^2 per rad.
    achieved : numpy.ndarray
        (n,) positions, rad.
    out : numpy.ndarray
        (3,) written, rad/s^2.
    """
    rows, n = b.shape
    for k in range(rows):
        total = 0.0
        for j in range(n):
            total += b[k, j] * achieved[j]
        out[k] = demand[k] - total



# --- the paper's law, one frame (adaptive.controller) ----------------------------------------
#: Entries of a frame's ``inputs`` array: sensed rates, the pilot's command, air data, the
#: positions of all eight surfaces.
RATES, COMMAND, AIR, POSITIONS = 0, 3, 6, 10
INPUT_SIZE = 18
#: Entries of a frame's ``out`` array: the commands, then the law's internals in
#: :data:`adaptive.paper_law.INTERNALS` order.
CMD, REF, ERR, HEDGE, NET, NODES, SATURATED, CAP, FALLBACK = 0, 6, 9, 12, 15, 18, 21, 22, 23
FRAME_SIZE = 24
#: Rows of a frame's ``work`` array (one column per surface): the bounds, the unconstrained
#: answer, the actuator model's mean positions, the QP's linear term.
LOWER, UPPER, FREE_ANSWER, MEAN, LINEAR = 0, 1, 2, 3, 4
WORK_ROWS = 5
#: Rows of a frame's ``axes`` array (one column per axis).
E1, E2, V0, BPE, NORM, M_ALLOC, RESIDUAL = range(7)
AXES_ROWS = 7
#: What a frame's first half leaves: the commands allocated; a problem for a solver in
#: Python (another QP solver, a held surface, or the fallback): ``axes[M_ALLOC]``, ``b`` and
#: the bounds in ``work``; or non-finite inputs (nothing changed, the commands to be held).
ALLOCATED, ALLOCATE_IN_PYTHON, HOLD = 0, 1, 2


class FrameArray(NamedTuple):
    """One array of a frame, as :data:`FRAME_ARRAYS` declares it.

    Attributes
    ----------
    name : str
        Its field of :class:`FrameArrays`, the name the frame's kernels read it by.
    dtype : type
        ``np.float64``, ``np.int64`` or ``np.bool_`` (which of the packed buffers holds it).
    ndim : int
        Its dimensions, 1 to 3.
    owner : str
        Where :class:`adaptive.controller.Controller` keeps it, an attribute path on the
        controller (``_pi.integral_rad``): what it packs, and where it puts the packed view
        back, so that the parts' Python methods and the compiled frame work on one array.
    text : str
        What it holds.
    """

    name: str
    dtype: type
    ndim: int
    owner: str
    text: str


_F, _I, _B = np.float64, np.int64, np.bool_

#: The frame's arrays, declared once: the one place a law parameter or state array of the
#: compiled frame is added (ARCHITECTURE.md, "add a law parameter"). From this table follow
#: :class:`FrameArrays` (what :func:`paper_frame_begin` and :func:`paper_frame_end` take),
#: :func:`unpack_frame` (the views cut out of the packed buffers in compiled code), and the
#: controller's packing (:func:`pack_arrays` of the owners' arrays, in this order, and the
#: views put back into the owners). ``n`` is the number of controlled surfaces.
FRAME_ARRAYS: tuple[FrameArray, ...] = tuple(FrameArray(*row) for row in (
    ("started", _B, 1, "_started", "(1,) the first frame has run (else it starts the "
     "references and the actuator model from the measurements)"),
    ("ref_state", _F, 2, "_references.state", "(2, 3) reference rates and model "
     "accelerations (reference_advance)"),
    ("ref_shape", _F, 1, "_references.shape", "(5,) roll tau, pitch wn and zeta, yaw wn "
     "and zeta"),
    ("integral", _F, 1, "_pi.integral_rad", "(3,) the PI integrals, rad"),
    ("gains", _F, 2, "_pi.gains", "(3, 3) Kp, Ki and the integral limits, one column per "
     "axis"),
    ("p_entries", _F, 2, "_p_entries", "(3, 3) P00, P01, P11 of the Lyapunov matrix per "
     "axis"),
    ("lin", _F, 3, "_networks._lin", "the networks' centers as [2 k c, -k |c|^2] "
     "(network_step)"),
    ("centers", _F, 3, "_networks._centers", "the networks' centers"),
    ("slot_f", _F, 3, "_networks._slot_f", "the networks' per-slot float rows"),
    ("slot_i", _I, 3, "_networks._slot_i", "the networks' per-slot int rows"),
    ("axis_f", _F, 2, "_networks._axis_f", "the networks' per-axis float rows"),
    ("axis_i", _I, 2, "_networks._axis_i", "the networks' per-axis int rows"),
    ("x_filtered", _F, 1, "_networks._x_filtered", "the growth tests' low-passed input"),
    ("clock", _I, 1, "_networks._clock", "steps to the next pruning check, filter started"),
    ("net_params", _F, 1, "_networks.params", "(NET_PARAMS,) the networks' settings"),
    ("aero", _F, 2, "_inversion.aero", "(3, 4) the onboard model's base coefficients "
     "(aero_moment)"),
    ("geometry", _F, 1, "_inversion.geometry", "(3,) S, b, c-bar"),
    ("scheduled_index", _I, 1, "_inversion.scheduled_index", "(k,) where each scheduled "
     "surface is in the positions"),
    ("scheduled_coeffs", _F, 2, "_inversion.scheduled_coeffs", "(k, 3) their (Cl, Cm, Cn) "
     "per rad"),
    ("inertia", _F, 3, "_inversion.inertia", "(2, 3, 3) the inertia tensor and its inverse"),
    ("b_per_qbar", _F, 2, "_inversion.b_per_qbar", "(3, n) effectiveness per psf"),
    ("project", _F, 2, "_allocator.project", "(k, 3) the unconstrained allocation "
     "(unconstrained_into)"),
    ("lift", _F, 2, "_allocator.lift", "(n, k) the unconstrained allocation"),
    ("modes", _F, 1, "_allocator.modes", "(k,) the unconstrained allocation"),
    ("limits", _F, 2, "_allocator.limits", "(3, n) position minimum, maximum and largest "
     "step in one frame"),
    ("regularization", _F, 1, "_allocator.regularization", "(n,) the allocation's effort "
     "term lambda W^2"),
    ("allocated", _B, 1, "_available", "(n,) surfaces the onboard model allocates (the "
     "others are held)"),
    ("actuator_state", _F, 2, "_actuators.state", "(2, n) the actuator model "
     "(actuator_advance)"),
    ("actuator_coefficients", _F, 2, "_actuators.coefficients", "(2, n) its lag decay and "
     "largest step over a frame"),
    ("previous", _F, 1, "_previous", "(n,) last frame's commands"),
    ("b", _F, 2, "_b", "(3, n) buffer: this frame's effectiveness"),
    ("hessian", _F, 2, "_hessian", "(n, n) buffer: the QP's H"),
    ("qp_state", _I, 1, "_qp_state", "(n,) buffer: box_qp's bound states"),
    ("qp_work", _F, 2, "_qp_work", "(n + 3, n) buffer: box_qp's workspace"),
    ("work", _F, 2, "_work", "(WORK_ROWS, n) buffer: per-surface rows"),
    ("axes", _F, 2, "_axes", "(AXES_ROWS, 3) buffer: per-axis rows"),
    ("out", _F, 1, "_out", "(FRAME_SIZE,) the frame's results: commands, then the law's "
     "internals"),
))  # fmt: skip

#: The arrays of a frame, one field per row of :data:`FRAME_ARRAYS` (a named tuple: numba
#: passes it between compiled functions as one value).
FrameArrays = namedtuple("FrameArrays", [array.name for array in FRAME_ARRAYS])


@jit_inlined
def paper_frame_begin(inputs: np.ndarray, a: FrameArrays, has_networks: bool,
                      all_allocated: bool, compiled_qp: bool) -> int:
    """The first half of a frame: errors, networks, pseudo-control, allocation.

    Parameters
    ----------
    inputs : numpy.ndarray
        (INPUT_SIZE,) the frame's measurements and command (RATES, COMMAND, AIR, POSITIONS).
    a : FrameArrays
        The frame's arrays (:data:`FRAME_ARRAYS`): the controller's parts' own and its
        buffers.
    has_networks : bool
        Mode with networks (else the network arrays are not read).
    all_allocated : bool
        Every surface allocated.
    compiled_qp : bool
        The QP is solved here (:func:`box_qp`), not by a solver in Python.

    Returns
    -------
    int
        :data:`ALLOCATED`, :data:`ALLOCATE_IN_PYTHON` or :data:`HOLD`.
    """
    for i in range(inputs.shape[0]):
        if not math.isfinite(inputs[i]):
            return HOLD
    ref_state, limits, actuator_state = a.ref_state, a.limits, a.actuator_state
    previous, axes, work, out = a.previous, a.axes, a.work, a.out
    n = previous.shape[0]
    positions = inputs[POSITIONS:]
    if not a.started[0]:  # references at the measured rates, the actuator model and the
        # previous commands at the measured positions (within the position limits)
        reference_reset(ref_state, inputs[RATES:RATES + 3])
        actuator_reset(actuator_state, limits[0], limits[1], positions)
        for i in range(n):
            previous[i] = actuator_state[1, i]
        a.started[0] = True
    rates, command = inputs[RATES:RATES + 3], inputs[COMMAND:COMMAND + 3]
    p, q, r = rates[0], rates[1], rates[2]
    alpha, beta, vtrue, qbar = inputs[AIR], inputs[AIR + 1], inputs[AIR + 2], inputs[AIR + 3]
    e1, e2 = axes[E1], axes[E2]
    for axis in range(3):
        out[REF + axis] = ref_state[0, axis]
        e1[axis] = a.integral[axis]
        e2[axis] = rates[axis] - ref_state[0, axis]
        out[ERR + axis] = e2[axis]
        out[NET + axis] = 0.0
        out[NODES + axis] = 0.0
    out[CAP] = 0.0
    if has_networks:
        _lyapunov_terms(a.p_entries, e1, e2, axes[V0], axes[BPE], axes[NORM])
        network_step(a.lin, a.centers, a.slot_f, a.slot_i, a.axis_f, a.axis_i, a.x_filtered,
                     a.clock, a.net_params, rates, axes[V0], axes[BPE], e2, axes[NORM])
        for axis in range(3):
            out[NET + axis] = a.axis_f[OUTPUT, axis]
            out[NODES + axis] = a.axis_i[COUNT, axis]
            if a.axis_i[CAP_HIT, axis]:
                out[CAP] = 1.0
    # pseudo-control (eq. 57) and the moment to allocate (Sec. V.C)
    accel = reference_accels(ref_state, a.ref_shape, command)
    moment = aero_moment(a.aero, a.geometry, a.scheduled_index, a.scheduled_coeffs, p, q, r,
                         alpha, beta, vtrue, qbar, positions)
    free = free_accel(a.inertia, p, q, r, moment[0], moment[1], moment[2])
    m_alloc, gains = axes[M_ALLOC], a.gains
    for axis in range(3):  # the PI term -Kp e2 - Ki e1, written out
        m_alloc[axis] = (accel[axis] - gains[0, axis] * e2[axis] - gains[1, axis] * e1[axis]
                         - out[NET + axis] - free[axis])
    scale_into(qbar, a.b_per_qbar, a.b)
    # allocation within the tighter of position and per-frame rate limits
    lower, upper = work[LOWER], work[UPPER]
    frame_bounds_into(previous, limits[0], limits[1], limits[2], lower, upper)
    out[SATURATED] = 0.0
    out[FALLBACK] = 0.0
    if not all_allocated:
        for i in range(n):  # held surfaces: the actuator model holds them too
            if not a.allocated[i]:
                actuator_state[0, i] = positions[i]
                actuator_state[1, i] = positions[i]
        return ALLOCATE_IN_PYTHON
    answer = work[FREE_ANSWER]
    unconstrained_into(a.project, a.lift, a.modes, m_alloc, qbar, answer)
    cmd = out[CMD:CMD + n]
    if within(answer, lower, upper):  # then it is the QP's answer
        for i in range(n):
            cmd[i] = answer[i]
        return ALLOCATED
    if not compiled_qp:
        return ALLOCATE_IN_PYTHON
    linear = work[LINEAR]
    qp_terms(a.b, m_alloc, a.regularization, a.hessian, linear)
    held = box_qp(a.hessian, linear, lower, upper, cmd, a.qp_state, a.qp_work)
    if held == QP_FAILED:
        return ALLOCATE_IN_PYTHON
    out[SATURATED] = 1.0 if held > 0 else 0.0
    return ALLOCATED


@jit_inlined
def paper_frame_end(inputs: np.ndarray, a: FrameArrays, all_allocated: bool,
                    dt_s: float) -> None:
    """The second half of a frame, with the commands and flags in ``a.out``: the hedge from
    the actuator model, then integrators, references and the next rate-limit origin.

    Parameters
    ----------
    inputs : numpy.ndarray
        The frame's inputs (as for :func:`paper_frame_begin`).
    a : FrameArrays
        The frame's arrays, as the first half left them.
    all_allocated : bool
        Every surface allocated (else the next rate-limit origin is clipped to the limits).
    dt_s : float
        Frame length, s.
    """
    previous, out, axes, limits = a.previous, a.out, a.axes, a.limits
    n = previous.shape[0]
    cmd = out[CMD:CMD + n]
    m_alloc = axes[M_ALLOC]
    mean = a.work[MEAN]
    actuator_advance(a.actuator_state, a.actuator_coefficients, cmd, mean)
    hedge = out[HEDGE:HEDGE + 3]
    unmet_into(m_alloc, a.b, mean, hedge)
    # unmet demand of the commands themselves (zero unless the allocation saturated)
    residual = axes[RESIDUAL]
    if out[SATURATED] != 0.0:
        unmet_into(m_alloc, a.b, cmd, residual)
    else:
        for axis in range(3):
            residual[axis] = 0.0
    pi_advance(a.integral, a.gains[2], axes[E2], residual, dt_s)
    reference_advance(a.ref_state, a.ref_shape, inputs[COMMAND:COMMAND + 3], hedge, dt_s)
    for i in range(n):
        value = cmd[i]
        if not all_allocated:  # next frame's rate-limit origin stays inside the limits
            value = min(max(value, limits[0, i]), limits[1, i])
        previous[i] = value


# --- a frame's arrays in three buffers (adaptive.controller) ---------------------------------
# Each array passed from Python to compiled code costs the call a conversion (about 60 ns);
# a frame has 37. :func:`pack_arrays` copies them into one buffer per dtype and gives back
# views, which the controller's parts then use as their arrays; :func:`paper_frame_packed`
# takes the buffers and a layout (row k: offset, then three dimensions, 1 where unused) and
# cuts the same views out inside compiled code (:func:`unpack_frame`, with :func:`c_view`).

#: The dtypes of the buffers, in :func:`pack_arrays`'s order.
PACKED_DTYPES = (np.float64, np.int64, np.bool_)


def pack_arrays(arrays: tuple[np.ndarray, ...]) -> tuple[tuple[np.ndarray, ...],
                                                         tuple[np.ndarray, ...]]:
    """Copy arrays into one buffer per dtype (:data:`PACKED_DTYPES`).

    Parameters
    ----------
    arrays : tuple of numpy.ndarray
        Arrays of at most three dimensions, each of a dtype of :data:`PACKED_DTYPES`.

    Returns
    -------
    packed : tuple of numpy.ndarray
        The float64, int64 and bool buffers, then the (len(arrays), 4) int64 layout.
    views : tuple of numpy.ndarray
        One C-contiguous view into its buffer per array, its shape and values.

    Raises
    ------
    ValueError
        For an array of another dtype or of more than three dimensions.
    """
    dtypes = [np.dtype(d) for d in PACKED_DTYPES]
    sizes = [0] * len(dtypes)
    layout = np.ones((len(arrays), 4), dtype=np.int64)
    kinds = []
    for k, array in enumerate(arrays):
        if array.dtype not in dtypes or array.ndim > 3:
            raise ValueError(f"cannot pack an array of {array.dtype} with shape {array.shape}")
        kind = dtypes.index(array.dtype)
        layout[k, 0] = sizes[kind]
        layout[k, 1:1 + array.ndim] = array.shape
        sizes[kind] += array.size
        kinds.append(kind)
    buffers = tuple(np.zeros(size, dtype=d) for size, d in zip(sizes, PACKED_DTYPES,
                                                                strict=True))
    views = []
    for k, (array, kind) in enumerate(zip(arrays, kinds, strict=True)):
        offset = int(layout[k, 0])
        view = buffers[kind][offset:offset + array.size].reshape(array.shape)
        view[...] = array
        views.append(view)
    return (*buffers, layout), tuple(views)


#: The packed buffer of each dtype, by the name :func:`unpack_frame` gives it.
_BUFFER_NAMES = {np.float64: "reals", np.int64: "counts", np.bool_: "flags"}


@intrinsic
def c_view(typingctx: Any, buffer: Any, offset: Any, shape: Any) -> Any:
    """In compiled code: a C-contiguous view of ``shape`` into ``buffer`` from element
    ``offset`` on, sharing its memory (no copy and no bounds check: :func:`pack_arrays`'s
    layout keeps every view inside its buffer).

    numba types a view made by ``as_strided``, or by ``reshape`` of a slice, as of any
    layout ("A"), so a function called with such a view and with a C array from Python is
    compiled twice. This view is typed as the arrays Python passes, so each function is
    compiled once; building it is a few instructions inlined into the caller (numba's own
    ``reshape_unchecked``, used by its ``as_strided``, with C strides), where ``reshape``
    would call numba's runtime.

    Parameters
    ----------
    typingctx : numba.core.typing.Context
        numba's typing context, which numba passes to an intrinsic; the caller does not
        (``c_view(buffer, offset, shape)``).
    buffer : numpy.ndarray
        A 1-dimensional C-contiguous array.
    offset : int
        The view's first element in ``buffer``.
    shape : tuple of int
        The view's shape.

    Returns
    -------
    numpy.ndarray
        The view, C-contiguous, of ``buffer``'s dtype.
    """
    if not (isinstance(buffer, types.Array) and buffer.ndim == 1 and buffer.layout == "C"
            and isinstance(offset, types.Integer) and isinstance(shape, types.UniTuple)
            and isinstance(shape.dtype, types.Integer)):
        return None
    view_type = buffer.copy(ndim=shape.count, layout="C")

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        # numba's array lowering, imported only to compile: importing it at this module's
        # import would set numba's compiler up in every process that loads the cache
        from numba.np.arrayobj import make_array, populate_array  # noqa: PLC0415

        buffer_type, offset_type, shape_type = signature.args
        source = make_array(buffer_type)(context, builder, args[0])
        view = make_array(view_type)(context, builder)
        dims = [context.cast(builder, d, shape_type.dtype, types.intp)
                for d in cgutils.unpack_tuple(builder, args[2])]
        strides, stride = [], source.itemsize  # C order: the last dimension's items adjacent
        for dim in reversed(dims):
            strides.insert(0, stride)
            stride = builder.mul(stride, dim)
        start = context.cast(builder, args[1], offset_type, types.intp)
        populate_array(view, data=builder.gep(source.data, [start]), shape=dims,
                       strides=strides, itemsize=source.itemsize, meminfo=source.meminfo)
        return impl_ret_borrowed(context, builder, view_type, view._getvalue())

    return view_type(buffer, offset, shape), codegen


if config.DISABLE_JIT:  # the pure-Python reading: an intrinsic has no Python body
    def c_view(buffer: np.ndarray, offset: int, shape: tuple[int, ...]) -> np.ndarray:  # noqa: F811
        """The view :func:`c_view` builds in compiled code, in Python."""
        return buffer[offset:offset + math.prod(shape)].reshape(shape)


def _unpack_frame_source() -> str:
    """Python source of :func:`unpack_frame`, one line per row of :data:`FRAME_ARRAYS`."""
    views = "\n".join(
        f"        c_view({_BUFFER_NAMES[array.dtype]}, layout[{k}, 0], "
        f"({', '.join(f'layout[{k}, {d}]' for d in range(1, array.ndim + 1))},)),"
        for k, array in enumerate(FRAME_ARRAYS))
    return f'''def unpack_frame(reals, counts, flags, layout):
    """The frame's arrays, cut out of the buffers of :func:`pack_arrays` (generated from
    :data:`FRAME_ARRAYS`, one view per row).

    Parameters
    ----------
    reals, counts, flags, layout : numpy.ndarray
        The float64, int64 and bool buffers and the layout of :func:`pack_arrays`, packed
        in :data:`FRAME_ARRAYS` order.

    Returns
    -------
    FrameArrays
        One view per array.
    """
    return FrameArrays(
{views}
    )
'''


# The frame's unpacking is written by :func:`_unpack_frame_source` from the declaration and
# compiled as if it were written here (this file's name, so it is cached with the rest, and
# versioned by this file's content, which holds the declaration).
exec(compile(_unpack_frame_source(), __file__, "exec"), globals())
unpack_frame = jit(unpack_frame)  # noqa: F821 (defined by the exec above)


@jit
def paper_frame_packed(inputs: np.ndarray, reals: np.ndarray, counts: np.ndarray,
                       flags: np.ndarray, layout: np.ndarray, has_networks: bool,
                       all_allocated: bool, compiled_qp: bool, dt_s: float) -> int:
    """A whole frame on the arrays of :data:`FRAME_ARRAYS`, packed by :func:`pack_arrays`
    (nine arguments to convert instead of 41): :func:`paper_frame_begin`, then, when it
    allocated, :func:`paper_frame_end`.

    Parameters
    ----------
    inputs : numpy.ndarray
        (INPUT_SIZE,) the frame's measurements and command.
    reals, counts, flags, layout : numpy.ndarray
        The float64, int64 and bool buffers and the layout of :func:`pack_arrays`.
    has_networks, all_allocated, compiled_qp : bool
        As for :func:`paper_frame_begin`.
    dt_s : float
        Frame length, s.

    Returns
    -------
    int
        The status of :func:`paper_frame_begin`: :data:`ALLOCATED` (the frame is done),
        :data:`ALLOCATE_IN_PYTHON` (the caller allocates, then calls
        :func:`paper_frame_end_packed`) or :data:`HOLD`.
    """
    a = unpack_frame(reals, counts, flags, layout)
    status = paper_frame_begin(inputs, a, has_networks, all_allocated, compiled_qp)
    if status == ALLOCATED:
        paper_frame_end(inputs, a, all_allocated, dt_s)
    return status


@jit
def paper_frame_end_packed(inputs: np.ndarray, reals: np.ndarray, counts: np.ndarray,
                           flags: np.ndarray, layout: np.ndarray, all_allocated: bool,
                           dt_s: float) -> None:
    """:func:`paper_frame_end` on the packed arrays (after an allocation in Python).

    Parameters
    ----------
    inputs : numpy.ndarray
        (INPUT_SIZE,) the frame's measurements and command.
    reals, counts, flags, layout : numpy.ndarray
        As for :func:`paper_frame_packed`.
    all_allocated : bool
        As for :func:`paper_frame_end`.
    dt_s : float
        Frame length, s.
    """
    paper_frame_end(inputs, unpack_frame(reals, counts, flags, layout), all_allocated, dt_s)


#: The types of the packed frame's arrays, as the controller packs them (C-contiguous).
_PACKED_TYPES = (types.float64[::1], types.float64[::1], types.int64[::1], types.boolean[::1],
                 types.int64[:, ::1])


def compile_frame() -> None:
    """Compile the frame's two entry points for the arrays the controller packs, or load
    them from the cache: :func:`paper_frame_packed`, and :func:`paper_frame_end_packed`,
    which a frame calls only when it allocates in Python (another QP solver, a held surface,
    the fallback). A pool's parent calls this before its workers get runs
    (:func:`harness.flight.compiled.compile_law`), so that no worker compiles either.
    Nothing to do with numba's compiler off (``NUMBA_DISABLE_JIT=1``).
    """
    if config.DISABLE_JIT:
        return
    flag, real = types.boolean, types.float64
    paper_frame_packed.compile((*_PACKED_TYPES, flag, flag, flag, real))
    paper_frame_end_packed.compile((*_PACKED_TYPES, flag, real))


def undispatched(dispatcher: Any, args: tuple[Any, ...]) -> Callable[..., Any]:
    """The compiled function ``dispatcher`` calls for arguments of the types of ``args``,
    to be called without numba's dispatch, or ``dispatcher`` itself when it has compiled no
    function for exactly those types or numba's compiler is off (``NUMBA_DISABLE_JIT=1``).

    A dispatcher resolves the numba type of every argument at every call before it calls
    the compiled function: about 0.6 us of the frame's nine arguments, a call that costs
    some 5 us in all. The compiled function converts the arguments as they come and does
    not check their types, so it may be called only with arguments of the same types as
    ``args`` (the controller's packed buffers and flags keep theirs for its life).

    Parameters
    ----------
    dispatcher : numba dispatcher
        A compiled function of this module, called once with ``args`` already.
    args : tuple
        Arguments of that call.

    Returns
    -------
    callable
    """
    if config.DISABLE_JIT:
        return dispatcher
    signature = tuple(typeof(arg) for arg in args)
    compiled = dispatcher.overloads.get(signature)
    return dispatcher if compiled is None else compiled.entry_point


def cache_writable() -> bool:
    """Whether this process caches the compiled functions (:func:`cache_folder` could be
    written when this module was imported).

    Returns
    -------
    bool
    """
    return _CACHED
