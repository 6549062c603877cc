"""Incremental nonlinear dynamic inversion (INDI), sensor-based, behind :mod:`adaptive.law`.

The textbook form (Sieberling, Chu and Mulder, "Robust flight control using incremental
nonlinear dynamic inversion and angular acceleration prediction", J. Guidance, Control, and
Dynamics 33(6), 2010; Smeur, Chu and de Croon, "Adaptive incremental nonlinear dynamic
inversion for attitude control of micro air vehicles", JGCD 39(3), 2016; Grondman et al.,
"Design and flight testing of incremental nonlinear dynamic inversion-based control laws for
a passenger aircraft", AIAA SciTech 2018). One frame (:meth:`INDILaw.step`)::

    w_f, w'_f = H(gyros)            second-order low-pass H, its derivative: w'_f = H(s w)
    delta_f   = H(measured surface positions)        the same H: synchronized with w'_f
    e   = w - w_ref                 w_ref: the reference models, unhedged
    nu  = w_ref'(model) - Kp e - Ki integral(e)      desired angular acceleration
    d_delta = argmin ||B d_delta - (nu - w'_f)||^2 + small effort,
              delta_f + d_delta within the position limits and the per-frame rate limits
    command = delta_f + d_delta

``B = I^-1 G(qbar)`` is the only model the law uses (control effectiveness, rad/s^2 per rad,
:class:`adaptive.inversion.Inversion`): the aerodynamic moments, the inertia coupling, a
disturbance or a wrong damping derivative are all in the measured acceleration ``w'_f``.
With the filter applied to both signals, an actuator ``A(s)`` and an unmodelled
acceleration ``d``, substituting the command into ``w' = d + B A(s) command`` gives
``w' = A(s) nu + (1 - A(s) H(s)) d``: at low frequency the law rejects ``d`` (and, by the same
argument, errors in ``B``) completely, without an integrator; what is left is the lag of
actuator and filter (``1 - A H``).

The increment is solved by the paper law's allocator (:class:`adaptive.allocation.Allocator`,
a box-constrained least-squares QP with a small effort term) with the bounds of the command
shifted by ``delta_f``. A surface that does not move (locked, stuck) keeps being measured at
its position, its share of each increment is lost, and the next frame's ``w'_f`` shows it:
the other surfaces take over with no fault detection (on the paper's stabilator lock the
roll error peaks at 5.8 deg/s 0.27 s after the lock and is below 1.7 deg/s 0.5 s after it).

Hedging: this law does **not** hedge its reference (no pseudo-control hedging). Its
reference is the pilot's desired response (the same reference models, driven by the same
command, unhedged), so its own tracking error is the one a pilot would see: the paper's
measure and the flight-test measure of an INDI run differ only by sensor errors, and a
saturated actuator shows as tracking error on both. Hedging would hide saturation from the
reference (Johnson and Calise's motivation is to protect an adaptation law from it; INDI
adapts nothing) and the incremental command needs no anti-windup for actuator saturation:
it is rebuilt every frame from measured positions. The optional integrator (off by default)
integrates conditionally while the allocation leaves demand unmet, as the paper law's PI.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from adaptive.allocation import Allocator, SolverChoices, frame_bounds
from adaptive.controller import ControllerConfig
from adaptive.inversion import Inversion
from adaptive.law import LawOutput, Parameter, Signal, check_parameters
from adaptive.reference import ReferenceModels
from adaptive.types import (
    AXES,
    CONTROLLED_SURFACES,
    GYROS,
    Measurements,
    OnboardModel,
    RateCommand,
)

_PAPER = ControllerConfig()
_ZERO3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class INDIConfig:
    """Every tunable of the INDI law, with its default and the reason for it.

    Defaults are for the NF-15B at Mach 0.9 / 25,000 ft (actuator lags 26.7 rad/s for the
    ailerons and stabilators, 22.7 rad/s for the rudders) with the law at 100 Hz.

    Attributes
    ----------
    kp_1ps : tuple of 3 float
        Proportional gain on the rate error per axis (roll, pitch, yaw), (14, 15, 10) 1/s:
        per axis the largest whole gain that keeps 45 deg of phase margin and 6 dB of gain
        margin with the loop broken at the gyro (the classical single-loop requirement of
        MIL-F-9490D), on a linear one-axis model of the frame at the design point: the
        actuator lag held over the frame (26.7 rad/s; rudders 22.7), the rigid body (roll
        subsidence, short period, yaw damping of the derivative table), the filter below
        and the one-frame delay. Margins: roll 46.1 deg / 12.3 dB, pitch 45.6 deg / 12.2 dB,
        yaw 45.4 deg / 13.0 dB (15, 16 and 11 give 44.8, 44.4 and 43.8 deg; the test
        ``tests/adaptive/test_indi.py`` recomputes them). Most of the loop gain at the gyro
        is the acceleration feedback itself (``w'_f`` through ``B^-1``), so the margins
        depend on the filter as much as on Kp. The error of a disturbance decays with
        ``e^(-Kp t)``, about five times faster than the paper law's PI (3 rad/s).
    ki_1ps2 : tuple of 3 float
        Integral gain per axis, 0 (off): at low frequency the incremental law already makes
        ``w'`` equal ``nu`` whatever the disturbance or the effectiveness error, so a
        constant disturbance leaves no steady rate error without an integrator (tested).
        Available for rate biases of the plant the law cannot measure.
    integral_limit_rad : tuple of 3 float
        Clamp on each integral of the rate error, 0.3 rad, as the paper law's.
    filter_wn_radps : float
        Natural frequency of the second-order low-pass filter on gyros and surface
        positions, 60 rad/s. Its lag (2 zeta / wn = 23 ms) sits in the acceleration
        feedback, so it sets the margins above: at 40 rad/s the same rule gives gains of
        (12, 13, 8). It is 2.2 to 2.6 times the actuator bandwidths, so the measured
        acceleration is not much slower than the surfaces that cause it (the lag of filter
        plus actuator, ``1 - A H``, decides how much of a disturbance gets through), and a
        fifth of the 314 rad/s Nyquist rate of the 100 Hz law (28 dB of attenuation there).
        Faster loops use more: the INDI sensor filter of the open-source LADAC library
        (TU Braunschweig) defaults to 100 rad/s. Gyro noise: with 0.3 deg/s of white noise
        on every gyro (the ``nominal`` card with ``sensors.gyro_noise_dps``), the filtered
        accelerations jitter by 0.16 rad/s^2 and the surfaces move at 14-26 deg/s RMS, the
        allocation at a per-frame rate bound in nearly every frame (the paper law: 6-10 deg/s
        RMS); a lower frequency hardly helps (30 rad/s: 0.07 rad/s^2, still 12-20 deg/s RMS):
        the proportional path and the filtered positions carry as much of the noise. INDI on
        noisy gyros needs a better sensor model than this law has.
    filter_zeta : float
        Damping ratio of that filter, 0.7: a Butterworth-like response, no overshoot worth
        mentioning in the filtered acceleration after a surface step.
    roll_tau_s, pitch_wn_radps, pitch_zeta, yaw_wn_radps, yaw_zeta : float
        The reference models, the paper law's (0.4 s; 4 rad/s, 0.75; 2.5 rad/s, 0.7; Level 1
        targets, reasons in :class:`adaptive.controller.ControllerConfig`) and the harness's
        default desired response: the law's reference is that response.
    effort_gain : float
        lambda of the allocation's effort term on the increment, 1e-3, as the paper law's:
        it only picks the least-effort increment from the null space of ``B``.
    effort_weights : tuple of 6 float
        Per-surface effort weights (CONTROLLED_SURFACES order), all 1.
    qp_solver : str
        QP solver, the paper law's (``"active-set"``, compiled). Frames whose unconstrained
        increment is within the bounds skip the solver.
    """

    kp_1ps: tuple[float, float, float] = (14.0, 15.0, 10.0)
    ki_1ps2: tuple[float, float, float] = (0.0, 0.0, 0.0)
    integral_limit_rad: tuple[float, float, float] = (0.3, 0.3, 0.3)
    filter_wn_radps: float = 60.0
    filter_zeta: float = 0.7
    roll_tau_s: float = _PAPER.roll_tau_s
    pitch_wn_radps: float = _PAPER.pitch_wn_radps
    pitch_zeta: float = _PAPER.pitch_zeta
    yaw_wn_radps: float = _PAPER.yaw_wn_radps
    yaw_zeta: float = _PAPER.yaw_zeta
    effort_gain: float = _PAPER.effort_gain
    effort_weights: tuple[float, ...] = _PAPER.effort_weights
    qp_solver: str = _PAPER.qp_solver


def _positive(name: str, default: Any, maximum: float, description: str) -> Parameter:
    return Parameter(name, default, 0.0, maximum, description, open_minimum=True)


_DEFAULTS = INDIConfig()

#: The INDI law's parameters (the fields of :class:`INDIConfig`, reasons there).
PARAMETERS: tuple[Parameter, ...] = (
    _positive("kp_1ps", _DEFAULTS.kp_1ps, 100.0,
              "proportional gain on the rate error per axis (roll, pitch, yaw), 1/s"),
    Parameter("ki_1ps2", _DEFAULTS.ki_1ps2, 0.0, 1000.0,
              "integral gain on the rate error per axis, 1/s^2 (0: off)"),
    _positive("integral_limit_rad", _DEFAULTS.integral_limit_rad, 10.0,
              "clamp on each integral of the rate error, rad"),
    _positive("filter_wn_radps", _DEFAULTS.filter_wn_radps, 1000.0,
              "natural frequency of the gyro and surface-position filter, rad/s "
              "(at most the Nyquist rate pi / frame)"),
    _positive("filter_zeta", _DEFAULTS.filter_zeta, 10.0, "damping ratio of that filter"),
    _positive("roll_tau_s", _DEFAULTS.roll_tau_s, 100.0, "roll reference time constant, s"),
    _positive("pitch_wn_radps", _DEFAULTS.pitch_wn_radps, 100.0,
              "pitch reference natural frequency, rad/s"),
    _positive("pitch_zeta", _DEFAULTS.pitch_zeta, 10.0, "pitch reference damping ratio"),
    _positive("yaw_wn_radps", _DEFAULTS.yaw_wn_radps, 100.0,
              "yaw reference natural frequency, rad/s"),
    _positive("yaw_zeta", _DEFAULTS.yaw_zeta, 10.0, "yaw reference damping ratio"),
    _positive("effort_gain", _DEFAULTS.effort_gain, 1e6, "allocation effort weight lambda"),
    _positive("effort_weights", _DEFAULTS.effort_weights, 1e6,
              "per-surface allocation effort weights (controlled-surface order)"),
    Parameter("qp_solver", _DEFAULTS.qp_solver, description="QP solver of the allocation",
              choices=SolverChoices(_DEFAULTS.qp_solver)),
)  # fmt: skip

#: The internals the INDI law reports every frame, in LawOutput.internals order.
INTERNALS: tuple[Signal, ...] = (
    *(Signal(f"{g}_ref_radps", "rad/s", f"{a} reference rate (unhedged: the desired response)")
      for g, a in zip(GYROS, AXES, strict=True)),
    *(Signal(f"{g}_err_radps", "rad/s", f"{a} tracking error the law sees (sensed - reference)")
      for g, a in zip(GYROS, AXES, strict=True)),
    *(Signal(f"{a}_accel_filtered_radps2", "rad/s^2",
             f"{a} angular acceleration from the filtered gyro derivative") for a in AXES),
    *(Signal(f"{a}_accel_desired_radps2", "rad/s^2", f"{a} desired angular acceleration nu")
      for a in AXES),
    *(Signal(f"{a}_accel_unmet_radps2", "rad/s^2",
             f"{a} acceleration increment the allocated increment does not deliver")
      for a in AXES),
    *(Signal(f"{s}_pos_filtered_rad", "rad", f"{s.replace('_', ' ')} position, filtered")
      for s in CONTROLLED_SURFACES),
    Signal("alloc_saturated", "1", "allocation at a position or rate limit", integer=True),
    Signal("alloc_fallback", "1", "the QP gave no answer, or the measurements were not "
           "finite: the fallback was used", integer=True),
)  # fmt: skip


class SecondOrderFilter:
    """Second-order low-pass filters ``y'' = wn^2 (u - y) - 2 zeta wn y'`` over channels.

    Discretized exactly for an input that varies linearly between samples (the triangle-hold
    equivalent, ``scipy.signal.cont2discrete(..., method="foh")``; here from the matrix
    exponential of the system augmented by the input and its slope)::

        x_k = Phi x_{k-1} + g0 u_{k-1} + g1 u_k,   x = (y, y')

    so the filtered derivative of a ramp is its slope, and the derivative of the filtered
    samples of ``w`` is the filtered samples of ``w'`` whenever the samples of ``w'`` are
    linear between frames: the filtered acceleration of the gyros and the filtered surface
    positions are synchronized to that accuracy (tested). Every channel has the same filter.

    Parameters
    ----------
    wn_radps, zeta : float
        Natural frequency and damping ratio, positive.
    dt_s : float
        Frame length, s.
    """

    def __init__(self, wn_radps: float, zeta: float, dt_s: float) -> None:
        augmented = np.zeros((4, 4))
        augmented[:2, :2] = [[0.0, dt_s], [-wn_radps**2 * dt_s, -2.0 * zeta * wn_radps * dt_s]]
        augmented[1, 2] = wn_radps**2 * dt_s
        augmented[2, 3] = 1.0
        exp = scipy.linalg.expm(augmented)
        self.phi = exp[:2, :2]
        self.g0 = exp[:2, 2] - exp[:2, 3]
        self.g1 = exp[:2, 3]
        self.value = np.zeros(0)
        self.derivative = np.zeros(0)
        self._input = np.zeros(0)

    def reset(self, u: np.ndarray) -> None:
        """Settle at ``u`` (value ``u``, derivative 0, previous input ``u``).

        Parameters
        ----------
        u : numpy.ndarray
            One value per channel.
        """
        self.value = np.array(u, dtype=float)
        self.derivative = np.zeros_like(self.value)
        self._input = self.value.copy()

    def update(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Take the frame's sample and return the filtered value and derivative.

        Parameters
        ----------
        u : numpy.ndarray
            One sample per channel.

        Returns
        -------
        tuple of numpy.ndarray
            ``(y, y')`` per channel.
        """
        (p00, p01), (p10, p11) = self.phi
        a0, a1 = self.g0
        b0, b1 = self.g1
        y, dy, previous = self.value, self.derivative, self._input
        self.value = p00 * y + p01 * dy + a0 * previous + b0 * u
        self.derivative = p10 * y + p11 * dy + a1 * previous + b1 * u
        self._input = np.array(u, dtype=float)
        return self.value, self.derivative

    def copy_state(self, other: SecondOrderFilter) -> None:
        """Take over the states (values, derivatives, previous inputs) of ``other``.

        Parameters
        ----------
        other : SecondOrderFilter
            The filter to copy from; its frequency and damping are not copied.
        """
        self.value, self.derivative = other.value.copy(), other.derivative.copy()
        self._input = other._input.copy()


class INDILaw:
    """Sensor-based INDI rate control law (see the module notes).

    Parameters
    ----------
    model : OnboardModel
        Onboard model; only its control effectiveness, inertia and actuator limits are used.
    dt_s : float
        Frame length, s.
    config : INDIConfig
        Tunables (checked by :func:`indi_law`).
    """

    internals = INTERNALS

    def __init__(self, model: OnboardModel, dt_s: float, config: INDIConfig) -> None:
        self.model = model
        self.dt_s = dt_s
        n = len(CONTROLLED_SURFACES)
        big = 1e3
        lim = [model.limits.get(name) for name in CONTROLLED_SURFACES]
        self._min_rad = np.array([-big if x is None else x.min_rad for x in lim])
        self._max_rad = np.array([big if x is None else x.max_rad for x in lim])
        self._step_rad = np.array([big if x is None else x.rate_radps for x in lim]) * dt_s
        self._inversion = Inversion(model, CONTROLLED_SURFACES)
        self._n = n
        self._configure(config, keep_state=False)
        self.reset()

    @property
    def config(self) -> INDIConfig:
        """The configuration in force."""
        return self._config

    def parameters(self) -> tuple[Parameter, ...]:
        """The declared parameters, defaults set to the values in force."""
        return tuple(dataclasses.replace(p, default=getattr(self._config, p.name))
                     for p in PARAMETERS)

    def reset(self) -> None:
        """Forget references, filters, the integrator and the previous commands."""
        self._started = False
        self._integral = [0.0, 0.0, 0.0]
        self._previous = np.zeros(self._n)

    def set_parameters(self, values: Mapping[str, Any]) -> None:
        """Change parameters from the next step on; references, filter states, integrals
        and commands carry over.

        Parameters
        ----------
        values : mapping of str to object
            Parameter name -> new value.

        Raises
        ------
        ValueError
            When a name is unknown or a value is refused (nothing changes then).
        """
        config = dataclasses.replace(self._config, **check_parameters(PARAMETERS, values))
        _check_config(config, self.dt_s)
        self._configure(config, keep_state=True)

    def _configure(self, config: INDIConfig, keep_state: bool) -> None:
        old_references = self._references if keep_state else None
        old_filter = self._filter if keep_state else None
        self._config = config
        self._kp = config.kp_1ps
        self._ki = config.ki_1ps2
        self._references = ReferenceModels(config.roll_tau_s, config.pitch_wn_radps,
                                           config.pitch_zeta, config.yaw_wn_radps,
                                           config.yaw_zeta)  # fmt: skip
        if old_references is not None:
            self._references.copy_state(old_references)
        self._filter = SecondOrderFilter(config.filter_wn_radps, config.filter_zeta, self.dt_s)
        if old_filter is not None:
            self._filter.copy_state(old_filter)
        try:
            self._allocator = Allocator(np.array(config.effort_weights), config.effort_gain,
                                        config.qp_solver)
        except ValueError as exc:
            raise ValueError(f"qp_solver: {exc}") from None
        self._allocator.prepare_unconstrained(self._inversion.effectiveness_radps2(1.0),
                                              self._min_rad, self._max_rad, self._step_rad)

    # --- one frame ---------------------------------------------------------------------
    def step(self, meas: Measurements, cmd: RateCommand) -> LawOutput:
        """One frame: filtered acceleration, desired acceleration, allocated increment.

        Parameters
        ----------
        meas : Measurements
            Gyros, air data and the measured surface positions.
        cmd : RateCommand
            Pilot rate command.

        Returns
        -------
        LawOutput
            Surface commands and :data:`INTERNALS`. With non-finite measurements the
            previous commands are held, no state changes and ``alloc_fallback`` is 1.
        """
        rates = (meas.p_radps, meas.q_radps, meas.r_radps)
        command = (cmd.p_radps, cmd.q_radps, cmd.r_radps)
        positions = np.array(meas.surface_pos_rad[: self._n], dtype=float)
        qbar = meas.qbar_psf
        if not (math.isfinite(sum(rates) + sum(command) + qbar) and np.all(np.isfinite(positions))):
            return self._hold_output(positions)
        if not self._started:
            self._start(rates, positions)

        filtered, derivative = self._filter.update(np.concatenate((rates, positions)))
        accel_f = derivative[:3]
        delta_f = filtered[3:]

        references = self._references
        refs = references.rates_radps()
        ref_accel = references.accels_radps2(command)
        kp, ki, integral = self._kp, self._ki, self._integral
        error = (rates[0] - refs[0], rates[1] - refs[1], rates[2] - refs[2])
        nu = np.array([ref_accel[i] - kp[i] * error[i] - ki[i] * integral[i] for i in range(3)])
        demand = nu - accel_f

        b_matrix = self._inversion.effectiveness_radps2(qbar)
        lower, upper = frame_bounds(self._previous, self._min_rad, self._max_rad, self._step_rad)
        low, high = lower - delta_f, upper - delta_f
        increment = self._allocator.unconstrained(demand, qbar)
        fallback = saturated = False
        if np.any(increment < low) or np.any(increment > high):
            increment, fallback, saturated = self._allocator.solve(
                b_matrix, demand, low, high, np.zeros(self._n))
        surface_cmd = np.minimum(np.maximum(delta_f + increment, lower), upper)
        unmet = demand - b_matrix @ (surface_cmd - delta_f)

        dt_s = self.dt_s
        for axis in range(3):
            if error[axis] * unmet[axis] < 0.0:
                continue  # would raise a demand the actuators cannot meet
            limit = self._config.integral_limit_rad[axis]
            integral[axis] = min(limit, max(-limit, integral[axis] + dt_s * error[axis]))
        references.advance(command, _ZERO3, dt_s)
        self._previous = surface_cmd

        return LawOutput(
            tuple(surface_cmd.tolist()),
            (*refs, *error, *accel_f.tolist(), *nu.tolist(), *unmet.tolist(),
             *delta_f.tolist(), int(saturated), int(fallback)),
        )  # fmt: skip

    def _start(self, rates: tuple[float, float, float], positions: np.ndarray) -> None:
        clipped = np.minimum(np.maximum(positions, self._min_rad), self._max_rad)
        self._references.reset(rates)
        self._filter.reset(np.concatenate((rates, clipped)))
        self._previous = clipped
        self._started = True

    def _hold_output(self, positions: np.ndarray) -> LawOutput:
        if self._started:
            held = self._previous
        else:
            held = np.where(np.isfinite(positions), positions, 0.0)
        refs = self._references.rates_radps() if self._started else _ZERO3
        zeros = (0.0,) * (len(INTERNALS) - 5)
        return LawOutput(tuple(held.tolist()), (*refs, *zeros, 0, 1))


def _check_config(config: INDIConfig, dt_s: float) -> None:
    """What the declared ranges cannot say: the filter below the Nyquist rate."""
    nyquist_radps = math.pi / dt_s
    if config.filter_wn_radps > nyquist_radps:
        raise ValueError(f"filter_wn_radps must be at most the Nyquist rate pi / frame = "
                         f"{nyquist_radps:.0f} rad/s, got {config.filter_wn_radps}")


def indi_law(model: OnboardModel, dt_s: float, params: Mapping[str, Any]) -> INDILaw:
    """Factory of the INDI law (``controller.law: indi``).

    Parameters
    ----------
    model : OnboardModel
        Onboard model, model errors applied (only its control effectiveness matters).
    dt_s : float
        Frame length, s.
    params : mapping of str to object
        Parameter values (see :data:`PARAMETERS`); omitted ones keep their defaults.

    Returns
    -------
    INDILaw

    Raises
    ------
    ValueError
        One line naming the parameter, for the first problem found.
    """
    if not (math.isfinite(dt_s) and dt_s > 0.0):
        raise ValueError(f"frame length must be positive, got {dt_s}")
    config = dataclasses.replace(INDIConfig(), **check_parameters(PARAMETERS, params))
    _check_config(config, dt_s)
    return INDILaw(model, dt_s, config)


__all__ = ["INTERNALS", "PARAMETERS", "INDIConfig", "INDILaw", "SecondOrderFilter", "indi_law"]
