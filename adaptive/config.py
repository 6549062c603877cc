"""The paper law's settings: :class:`ControllerConfig`, every tunable with its default and
the reason for it, and the checks of each field that need nothing but the values.

The standard library and :mod:`adaptive.types` only, so that what reads a card's controller
settings (the card schema, a suite's modes) does not load the compiled law (numba):
:mod:`adaptive.controller` builds the law from a config.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import NoReturn

from adaptive.types import CONTROLLED_SURFACES

#: The allocation's compiled active-set QP solver (:func:`adaptive.kernels.box_qp`), the
#: default of ``ControllerConfig.qp_solver``.
ACTIVE_SET = "active-set"

MODES: tuple[str, ...] = ("di", "di+rbf", "di+sorbfn")
_DEG = math.pi / 180.0


@dataclass(frozen=True)
class ControllerConfig:
    """Every tunable of the control law, with its default and the reason for it.

    Defaults are for the NF-15B at Mach 0.9 / 25,000 ft (qbar 445 psf), roll rates up to
    about 100 deg/s, the same values in every scenario.

    Construction checks every field's type, length and range and raises ValueError naming
    the field; :func:`adaptive.controller.validate_config` adds the checks that need the onboard
    model and the installed solvers (everything :class:`adaptive.controller.Controller` would
    reject).

    Attributes
    ----------
    mode : str
        ``"di"``, ``"di+rbf"`` or ``"di+sorbfn"``. Default ``"di+sorbfn"``, the paper's law.
    dt_s : float
        Frame length, 0.01 s (the controller at 100 Hz; the paper's cards also fly it at 200 Hz).
    kp_1ps : tuple of 3 float
        Proportional gains (roll, pitch, yaw), 6 1/s. With ``ki_1ps2`` = 9 the error
        dynamics ``s^2 + Kp s + Ki`` are critically damped at 3 rad/s: faster than the
        reference models, well below the actuator bandwidth (23-27 rad/s) and the 100 Hz
        frame (loop delay costs about 5 deg of phase at 6 rad/s). Kp also damps the mode
        the weight law adds (roughly ``s^2 + Kp s + P22 / gamma``), which is what allows
        the fast learning rate below; Kp = 4 rang more and learned no better on the
        test plant.
    ki_1ps2 : tuple of 3 float
        Integral gains, 9 1/s^2 (see ``kp_1ps``).
    integral_limit_rad : tuple of 3 float
        Clamp on each integral of the rate error, 0.3 rad (about 17 deg of accumulated
        error): ``Ki * 0.3`` = 2.7 rad/s^2, room for a large steady inversion error (a
        stabilator locked 10 deg off trim is about 1.6 rad/s^2 in roll) yet bounded.
    roll_tau_s : float
        Roll-subsidence time constant of the roll reference, 0.4 s (Level 1 for class IV,
        category A needs <= 1.0 s; F-15 roll mode is about 0.3-0.5 s; 100 deg/s needs at
        most 4.4 rad/s^2, within aileron + differential stabilator authority).
    pitch_wn_radps, pitch_zeta : float
        Short-period reference, 4 rad/s and 0.75: CAP = wn^2 / (n/alpha) ~ 0.57 with
        n/alpha ~ 28 g/rad at this condition (Level 1: 0.28-3.6), damping in 0.35-1.3.
    yaw_wn_radps, yaw_zeta : float
        Dutch-roll reference, 2.5 rad/s and 0.7 (Level 1 class IV cat A: zeta >= 0.4,
        wn >= 1 rad/s, zeta wn >= 0.4); slow enough for the rudder authority (~2 rad/s^2).
    sigma_radps : float
        Width of every SORBFN Gaussian, 0.6 rad/s (34 deg/s), the same as the fixed grid:
        a node covers a useful patch of the +-1.75 rad/s roll range. On the JSBSim NF-15B
        cards (Clp error, roll disturbance, stabilator lock) 0.4 needed 20-33 nodes and
        missed the 1 deg/s bound on the lock; 0.6 passes all three with 7-14 nodes.
    gamma : float
        SORBFN learning-rate denominator (``theta' = gamma^-1 phi B^T P e``), 3e-4.
        ``B^T P e`` is small (P22 = 0.09 for the default gains), so the effective gain
        ``P22 / gamma`` is about 300 1/s^2 per unit activation. On the test plant with a
        50 % Clp error over repeated +-60 deg/s doublets 5e-3 left 3-4 deg/s of roll
        error, 3e-4 is below 1 deg/s from the second doublet on (1e-3 stayed at 1.3 deg/s
        with Na = 30); on the JSBSim cards (Clp error, roll disturbance, stabilator lock)
        3e-4 passes all three with the widest margins. Small against the tracking error,
        as Sec. IV.B asks.
    add_time_s : float
        Na as a duration, 0.3 s (30 frames at 100 Hz; the paper states Na in time steps, a
        duration keeps the network the same at any controller rate): the state must have
        moved away from every node for 0.3 s. With 0.1 s the disturbance and lock cards
        grew 20-33 nodes (paper: fewer than 15).
    prune_time_s : float
        Nd as a duration, 10 s >> Na: nodes are removed much more slowly than added; with
        3 s, nodes learnt in one roll direction were pruned during the hold in the other
        and the error did not shrink from one doublet to the next.
    decision_filter_s : float
        tau_d, time constant of the low-pass filter on the network input of the growth and
        pruning tests, s (see :mod:`adaptive.rbf`); 0 is the paper's exact test. The exact
        test grows fewer nodes on noisy gyros (noise breaks its streaks); the filter restores
        the node counts but not the results (the Clp card with 0.05 deg/s of noise: 16 of
        20 seeds pass with 0, 10 with 0.05 s, none with 0.2 s; docs/results.md, "The law under
        noise"), so the default is the paper's test.
    prune_floor : float
        Activation below which a node counts as "about zero" for pruning, 0.01 (3 sigma).
    error_bound_radps : float
        epsilon, 0.5 deg/s (0.0087): half the paper's 1 deg/s requirement, so the dead
        zone leaves margin to the criterion. It bounds the norm of the whole error vector
        ``[e1, e2]`` (rad, rad/s, numerically), as the paper's bound on ``||e_p||``.
    max_nodes : int
        Hard cap per axis, 40 (about 3 times the paper's count); reported when hit.
    init_weight_gain_1ps : float
        k_w0, 1 1/s: a new node's weight is k_w0 * (w - w_ref) in rad/s^2 (numerically
        the tracking error, the paper's choice).
    fixed_half_range_radps : tuple of 3 float
        Half range of the fixed grid in (p, q, r): 0.349 rad/s (20 deg/s) in each. The paper
        calls the fixed network "designed to compensate for control surface failures"
        (Sec. VII; the abstract: "tuned to compensate for control surface failures") with
        its 36 centers "equally distributed on the state space that the flight dynamics are
        perceived to operate" (Sec. VI): we read that as the state space of the failure
        scenario, whose pilot flies +-20 deg/s roll pulses. The other reading, a grid over
        the envelope of every scenario (1.75, 0.35, 0.35 rad/s, i.e. up to 100 deg/s of
        roll, with ``fixed_sigma_radps`` 0.6), is flown beside it in the paper suite
        (``rbf_envelope`` runs); the claims report both.
    fixed_grid_shape : tuple of 3 int
        Grid points per input, (4, 3, 3) = 36 nodes per axis, as in the paper.
    fixed_sigma_radps : float
        Width of the fixed-grid Gaussians, 0.35 rad/s: 1.5 times the roll spacing
        (0.233 rad/s) and about the q and r spacing (0.349 rad/s), so neighbouring nodes
        overlap (activation 0.8 and 0.6 midway).
    fixed_gamma : float
        Learning-rate denominator of the fixed network, 3e-4: the SORBFN's value, so the
        paper comparison differs only in network structure. The paper tunes the fixed
        network for the control-surface failure; on the paper_stab_lock card its maximum
        error over the three axes was 0.77, 0.81, 1.66, 5.6 and 14.3 deg/s for 1e-4, 3e-4,
        1e-3, 3e-3 and 1e-2, so 3e-4 is also a good failure-case choice. Caveat: its 36
        overlapping nodes add up to a larger effective gain than the SORBFN's few: with
        0.3 deg/s of gyro noise it chattered the surfaces into their rate limits in 91 % of
        the frames of the test plant (32 % at 1e-3); raise it for noisy cards.
    effort_gain : float
        lambda of the allocation effort term, 1e-3 (rad/s^2)^2 per rad^2: five orders
        below B^T B for roll and three for yaw, so it only resolves the null space.
    effort_weights : tuple of 6 float
        Per-surface effort weights (CONTROLLED_SURFACES order), all 1.
    qp_solver : str
        QP solver, ``"active-set"``: the compiled active-set solver, inside the compiled
        frame (about 1 us a solve; :func:`adaptive.kernels.box_qp`). The QP is strictly
        convex, so every correct solver gives its one minimiser: ``"daqp"`` (daqp called
        directly, about 4 us plus the way out of the compiled frame and back) or another
        solver of qpsolvers give the same commands to rounding (the tests compare them).
        Frames whose exact unconstrained answer is within the bounds skip the solver (see
        :meth:`adaptive.allocation.Allocator.solve_scaled`).
    qp_via_qpsolvers : bool
        Route the QP through qpsolvers.solve_qp (with daqp for ``"active-set"`` and
        ``"daqp"``), False (slower, for cross-checks).
    onboard_scales : dict of str to float
        Controller-side error set: derivative key -> factor on the onboard model only,
        empty (exact onboard model). Example: ``{"Clp": 0.5}``.
    """

    mode: str = "di+sorbfn"
    dt_s: float = 0.01
    kp_1ps: tuple[float, float, float] = (6.0, 6.0, 6.0)
    ki_1ps2: tuple[float, float, float] = (9.0, 9.0, 9.0)
    integral_limit_rad: tuple[float, float, float] = (0.3, 0.3, 0.3)
    roll_tau_s: float = 0.4
    pitch_wn_radps: float = 4.0
    pitch_zeta: float = 0.75
    yaw_wn_radps: float = 2.5
    yaw_zeta: float = 0.7
    sigma_radps: float = 0.6
    gamma: float = 3e-4
    add_time_s: float = 0.3
    prune_time_s: float = 10.0
    decision_filter_s: float = 0.0
    prune_floor: float = 0.01
    error_bound_radps: float = 0.5 * _DEG
    max_nodes: int = 40
    init_weight_gain_1ps: float = 1.0
    fixed_half_range_radps: tuple[float, float, float] = (0.349, 0.349, 0.349)
    fixed_grid_shape: tuple[int, int, int] = (4, 3, 3)
    fixed_sigma_radps: float = 0.35
    fixed_gamma: float = 3e-4
    effort_gain: float = 1e-3
    effort_weights: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    qp_solver: str = ACTIVE_SET
    qp_via_qpsolvers: bool = False
    onboard_scales: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_fields(self)

    def replace(self, **changes) -> ControllerConfig:
        """A copy with some fields changed.

        Parameters
        ----------
        **changes
            Field names and their new values (as for :func:`dataclasses.replace`).

        Returns
        -------
        ControllerConfig
            The copy (not validated; see :func:`adaptive.controller.validate_config`).
        """
        return dataclasses.replace(self, **changes)


def steps(duration_s: float, dt_s: float) -> int:
    """Frames in a duration (at least one).

    Parameters
    ----------
    duration_s : float
        Duration, s.
    dt_s : float
        Frame length, s.

    Returns
    -------
    int
        ``round(duration_s / dt_s)``, at least 1.
    """
    return max(1, round(duration_s / dt_s))


#: Integer fields (a float, even 40.0, is rejected: the harness converts whole numbers).
_INT_FIELDS = ("max_nodes",)
#: Float fields that must be positive.
_POSITIVE_FIELDS = (
    "dt_s", "roll_tau_s", "pitch_wn_radps", "pitch_zeta", "yaw_wn_radps", "yaw_zeta",
    "sigma_radps", "gamma", "fixed_sigma_radps", "fixed_gamma", "effort_gain", "add_time_s",
    "prune_time_s",
)  # fmt: skip
#: Tuple fields of positive numbers and their lengths.
_POSITIVE_TUPLE_FIELDS = {
    "kp_1ps": 3,
    "ki_1ps2": 3,
    "integral_limit_rad": 3,
    "fixed_half_range_radps": 3,
    "effort_weights": len(CONTROLLED_SURFACES),
}


def _is_number(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _is_integer(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def check_fields(config: ControllerConfig) -> None:
    """Check the types, lengths and ranges of every field of ``config``.

    Parameters
    ----------
    config : ControllerConfig
        The settings to check.

    Raises
    ------
    ValueError
        Naming the first bad field.
    """

    def fail(name: str, need: str) -> NoReturn:
        value = getattr(config, name)
        raise ValueError(f"ControllerConfig.{name} must be {need}, got {value!r}")

    if config.mode not in MODES:
        fail("mode", f"one of {MODES}")
    for name in _POSITIVE_FIELDS:
        value = getattr(config, name)
        if not (_is_number(value) and 0.0 < value < math.inf):
            fail(name, "a positive finite number")
    if not (_is_number(config.error_bound_radps) and 0.0 <= config.error_bound_radps < math.inf):
        fail("error_bound_radps", "a finite number >= 0")
    if not (_is_number(config.prune_floor) and 0.0 <= config.prune_floor < 1.0):
        fail("prune_floor", "a number in [0, 1)")
    if not (_is_number(config.init_weight_gain_1ps) and math.isfinite(config.init_weight_gain_1ps)):
        fail("init_weight_gain_1ps", "a finite number")
    for name, length in _POSITIVE_TUPLE_FIELDS.items():
        value = getattr(config, name)
        if not (isinstance(value, tuple) and len(value) == length):
            axes = " (roll, pitch, yaw)" if length == 3 else " (one per controlled surface)"
            fail(name, f"a tuple of {length} numbers{axes}")
        if not all(_is_number(x) and 0.0 < x < math.inf for x in value):
            fail(name, f"{length} positive finite numbers")
    shape = config.fixed_grid_shape
    if not (isinstance(shape, tuple) and len(shape) == 3 and all(_is_integer(n) for n in shape)):
        fail("fixed_grid_shape", "a tuple of 3 integers (points in p, q, r)")
    if not all(n >= 1 for n in shape):
        fail("fixed_grid_shape", "3 integers >= 1")
    for name in _INT_FIELDS:
        if not _is_integer(getattr(config, name)):
            fail(name, "an integer")
    if config.max_nodes < 1:
        fail("max_nodes", "at least 1")
    if not (_is_number(config.decision_filter_s)
            and 0.0 <= config.decision_filter_s < math.inf):
        fail("decision_filter_s", "a finite number >= 0")
    if not config.add_time_s < config.prune_time_s:
        raise ValueError(
            "ControllerConfig: need add_time_s (Na) < prune_time_s (Nd), got "
            f"add_time_s={config.add_time_s}, prune_time_s={config.prune_time_s}"
        )
    if steps(config.add_time_s, config.dt_s) >= steps(config.prune_time_s, config.dt_s):
        raise ValueError("ControllerConfig: add_time_s and prune_time_s are the same number of "
                         f"frames at dt_s={config.dt_s}")
    if not isinstance(config.qp_solver, str):
        fail("qp_solver", "a solver name")
    if not isinstance(config.qp_via_qpsolvers, bool):
        fail("qp_via_qpsolvers", "True or False")
    scales = config.onboard_scales
    if not (isinstance(scales, Mapping) and all(isinstance(k, str) for k in scales)):
        fail("onboard_scales", "a mapping of derivative key to factor")
    bad = {k: v for k, v in scales.items() if not (_is_number(v) and math.isfinite(v))}
    if bad:
        raise ValueError(
            f"ControllerConfig.onboard_scales: factors must be finite numbers, got {bad}"
        )
