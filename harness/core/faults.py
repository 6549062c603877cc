"""Faults, disturbances and plant uncertainties, applied through the property tree.

A card's timeline (surface faults, gyro faults, plant faults, disturbances) becomes a
:class:`FaultTimeline`: switch events at their start and end times, plus disturbance
moments sampled at every control frame. Everything is written into JSBSim properties of the
catalog; nothing reaches the plant around the tree.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from adaptive.law import FaultNotice
from harness import properties as props
from harness.cards import Card
from harness.cards.schema import KT_TO_FPS
from harness.properties import SURFACES, Property

#: Tolerance when comparing an event time with a frame time, s.
_TIME_EPS_S = 1e-9

Writer = Callable[[Property, float], None]


@dataclass(frozen=True)
class PropertyWrite:
    """One property write of an event."""

    prop: Property
    value: float


@dataclass(frozen=True)
class TimelineEvent:
    """Property writes that take effect at ``time_s``, with a text for logs and STATUSTEXT,
    and what an informed law is told of it (:class:`adaptive.law.FaultNotice`)."""

    time_s: float
    text: str
    writes: tuple[PropertyWrite, ...]
    notice: FaultNotice | None = None


def _notice(item: Any, category: str, active: bool) -> FaultNotice:
    """The notice of a timeline entry's onset (``active``) or removal."""
    spec = item.model_dump(mode="json", exclude={"id", "start_s", "end_s"})
    time_s = item.start_s if active else item.end_s
    return FaultNotice(time_s, item.id, category, active, spec)


def fault_surfaces(surface: str) -> tuple[str, ...]:
    """Surfaces a fault names: one surface, or all of them for ``"all"``.

    Parameters
    ----------
    surface : str
        A surface name or ``"all"``.

    Returns
    -------
    tuple of str
        The surface names, SURFACES order for ``"all"``.
    """
    return SURFACES if surface == "all" else (surface,)


def surface_fault_writes(
    kind: str,
    surface: str,
    *,
    angle_rad: float = 0.0,
    direction: int = 0,
    effectiveness: float = 1.0,
) -> tuple[PropertyWrite, ...]:
    """Property writes that switch one surface fault on.

    Parameters
    ----------
    kind : {"lock", "stuck", "float", "hardover", "loss"}
        Fault kind.
    surface : str
        Surface name (from :data:`harness.properties.SURFACES`).
    angle_rad : float
        Absolute lock angle, for ``lock``.
    direction : int
        +1 upper or -1 lower limit, for ``hardover``.
    effectiveness : float
        Remaining effectiveness 0..1, for ``loss``.

    Returns
    -------
    tuple of PropertyWrite

    Raises
    ------
    ValueError
        When ``kind`` is not one of the kinds above.
    """
    s = props.surface[surface]
    if kind == "lock":
        return (PropertyWrite(s.fault_lock_angle_rad, angle_rad), PropertyWrite(s.fault_lock, 1.0))
    if kind == "stuck":
        return (PropertyWrite(s.fault_stuck, 1.0),)
    if kind == "float":
        return (PropertyWrite(s.fault_float, 1.0),)
    if kind == "hardover":
        return (PropertyWrite(s.fault_hardover, float(direction)),)
    if kind == "loss":
        return (PropertyWrite(s.fault_effectiveness, effectiveness),)
    raise ValueError(f"unknown surface fault kind '{kind}'")


def lock_angle_rad(angle_deg: float, relative_to: str, trim_rad: float) -> float:
    """Absolute position of a surface lock, rad.

    Parameters
    ----------
    angle_deg : float
        Lock angle, deg.
    relative_to : str
        ``"trim"`` to measure ``angle_deg`` from ``trim_rad``; anything else measures it
        from zero (``"absolute"``).
    trim_rad : float
        The surface's trim position, rad.

    Returns
    -------
    float
        The lock position, rad.
    """
    base = trim_rad if relative_to == "trim" else 0.0
    return base + math.radians(angle_deg)


def surface_mode_clear_writes(surface: str) -> tuple[PropertyWrite, ...]:
    """Property writes that clear the lock, stuck, float and hardover faults of one surface.

    Its effectiveness is left as it is.

    Parameters
    ----------
    surface : str
        Surface name (from :data:`harness.properties.SURFACES`).

    Returns
    -------
    tuple of PropertyWrite
    """
    s = props.surface[surface]
    return (
        PropertyWrite(s.fault_lock, 0.0),
        PropertyWrite(s.fault_stuck, 0.0),
        PropertyWrite(s.fault_float, 0.0),
        PropertyWrite(s.fault_hardover, 0.0),
    )


def surface_clear_writes(surface: str) -> tuple[PropertyWrite, ...]:
    """Property writes that clear every fault of one surface (effectiveness back to 1).

    Parameters
    ----------
    surface : str
        Surface name (from :data:`harness.properties.SURFACES`).

    Returns
    -------
    tuple of PropertyWrite
    """
    return surface_mode_clear_writes(surface) + (
        PropertyWrite(props.surface[surface].fault_effectiveness, 1.0),
    )


def gyro_failure_writes(gyro: str, kind: str | None) -> tuple[PropertyWrite, ...]:
    """Property writes that set the failure of one rate gyro; the other failure is cleared.

    Parameters
    ----------
    gyro : str
        Gyro name (from :data:`harness.properties.GYROS`).
    kind : str or None
        ``"off"`` (reads zero), ``"stuck"`` (holds its output) or anything else,
        None included (working).

    Returns
    -------
    tuple of PropertyWrite
    """
    return (
        PropertyWrite(props.gyro_fail_off[gyro], 1.0 if kind == "off" else 0.0),
        PropertyWrite(props.gyro_fail_stuck[gyro], 1.0 if kind == "stuck" else 0.0),
    )


def gyro_clear_writes(
    gyro: str, base_bias_radps: float, base_noise_radps: float
) -> tuple[PropertyWrite, ...]:
    """Property writes that return one rate gyro to its card's sensor settings.

    Parameters
    ----------
    gyro : str
        Gyro name (from :data:`harness.properties.GYROS`).
    base_bias_radps, base_noise_radps : float
        The card's bias and noise of this gyro, rad/s.

    Returns
    -------
    tuple of PropertyWrite
        Writes that clear both failures and restore bias and noise.
    """
    return gyro_failure_writes(gyro, None) + (
        PropertyWrite(props.gyro_bias_radps[gyro], base_bias_radps),
        PropertyWrite(props.gyro_noise_radps[gyro], base_noise_radps),
    )


def _surface_fault_events(card: Card, trim_rad: dict[str, float]) -> list[TimelineEvent]:
    events = []
    for fault in card.faults:
        on: list[PropertyWrite] = []
        off: list[PropertyWrite] = []
        for name in fault_surfaces(fault.surface):
            if fault.kind == "lock":
                angle_rad = lock_angle_rad(fault.angle_deg, fault.relative_to, trim_rad[name])
                on += surface_fault_writes("lock", name, angle_rad=angle_rad)
            elif fault.kind == "hardover":
                on += surface_fault_writes("hardover", name, direction=fault.direction)
            elif fault.kind == "loss":
                on += surface_fault_writes("loss", name, effectiveness=fault.effectiveness)
            else:
                on += surface_fault_writes(fault.kind, name)
            off += surface_clear_writes(name)
        events.append(
            TimelineEvent(
                fault.start_s, f"fault {fault.id} on: {fault.surface} {fault.kind}", tuple(on),
                _notice(fault, "surface", True),
            )
        )
        if fault.end_s is not None:
            events.append(TimelineEvent(fault.end_s, f"fault {fault.id} off", tuple(off),
                                        _notice(fault, "surface", False)))
    return events


def _gyro_fault_events(card: Card) -> list[TimelineEvent]:
    events = []
    for fault in card.gyro_faults:
        g = fault.gyro
        base_bias = math.radians(getattr(card.sensors.gyro_bias_dps, g))
        base_noise = math.radians(getattr(card.sensors.gyro_noise_dps, g))
        if fault.kind == "off":
            on = (PropertyWrite(props.gyro_fail_off[g], 1.0),)
        elif fault.kind == "stuck":
            on = (PropertyWrite(props.gyro_fail_stuck[g], 1.0),)
        elif fault.kind == "bias":
            on = (
                PropertyWrite(props.gyro_bias_radps[g], base_bias + math.radians(fault.bias_dps)),
            )
        else:
            on = (PropertyWrite(props.gyro_noise_radps[g], math.radians(fault.noise_dps)),)
        events.append(
            TimelineEvent(fault.start_s, f"fault {fault.id} on: gyro {g} {fault.kind}", on,
                          _notice(fault, "gyro", True))
        )
        if fault.end_s is not None:
            events.append(
                TimelineEvent(
                    fault.end_s,
                    f"fault {fault.id} off",
                    gyro_clear_writes(g, base_bias, base_noise),
                    _notice(fault, "gyro", False),
                )
            )
    return events


def point_mass_writes(slot: int, weight_lbs: float, x_in: float, y_in: float,
                      z_in: float) -> tuple[PropertyWrite, ...]:
    """Property writes that set one of the model's point masses (location first, then weight).

    Parameters
    ----------
    slot : int
        Point-mass index, 0 to ``harness.properties.MASS_SLOTS - 1``.
    weight_lbs : float
        Weight, lbf (0 removes the point mass; negative is mass lost).
    x_in, y_in, z_in : float
        Structural location, in (x aft, y right, z up).

    Returns
    -------
    tuple of PropertyWrite
    """
    return (
        PropertyWrite(props.pointmass_x_in[slot], x_in),
        PropertyWrite(props.pointmass_y_in[slot], y_in),
        PropertyWrite(props.pointmass_z_in[slot], z_in),
        PropertyWrite(props.pointmass_weight_lbs[slot], weight_lbs),
    )


def _plant_fault_events(card: Card) -> list[TimelineEvent]:
    """Mass faults fill the model's point masses in card order; aero faults multiply the
    card's ``plant.derivative_scales`` (1 where it has none) from their onset and give them
    back at their end."""
    events = []
    slot = 0
    base = card.plant.derivative_scales
    for fault in card.plant_faults:
        if fault.kind == "mass":
            on: list[PropertyWrite] = []
            off: list[PropertyWrite] = []
            for pm in fault.point_masses:
                on += point_mass_writes(slot, pm.weight_lbs, pm.x_in, pm.y_in, pm.z_in)
                off.append(PropertyWrite(props.pointmass_weight_lbs[slot], 0.0))
                slot += 1
            total = sum(pm.weight_lbs for pm in fault.point_masses)
            text = f"fault {fault.id} on: mass {total:+g} lbf"
        else:
            on = [PropertyWrite(props.derivative_scale(key), base.get(key, 1.0) * scale)
                  for key, scale in fault.derivative_scales.items()]
            off = [PropertyWrite(props.derivative_scale(key), base.get(key, 1.0))
                   for key in fault.derivative_scales]
            scales = ", ".join(f"{k} x{v:g}" for k, v in fault.derivative_scales.items())
            text = f"fault {fault.id} on: aero {scales}"
        events.append(TimelineEvent(fault.start_s, text, tuple(on),
                                    _notice(fault, "plant", True)))
        if fault.end_s is not None:
            events.append(TimelineEvent(fault.end_s, f"fault {fault.id} off", tuple(off),
                                        _notice(fault, "plant", False)))
    return events


def _disturbance_events(card: Card) -> list[TimelineEvent]:
    events = []
    for dist in card.disturbances:
        events.append(
            TimelineEvent(dist.start_s, f"disturbance {dist.id} on: {dist.axis} {dist.shape}", (),
                          _notice(dist, "disturbance", True))
        )
        if dist.end_s is not None:
            events.append(TimelineEvent(dist.end_s, f"disturbance {dist.id} off", (),
                                        _notice(dist, "disturbance", False)))
    return events


def initial_writes(card: Card) -> tuple[PropertyWrite, ...]:
    """Writes that set a card's plant uncertainties and sensors before the trim.

    The steady wind is part of the initial condition (:meth:`Card.wind_ned_fps`, passed to
    :meth:`harness.core.sim.Simulation.initialize`).

    Parameters
    ----------
    card : Card
        The card: its plant derivative scales and sensor settings.

    Returns
    -------
    tuple of PropertyWrite
        Scales first, then every gyro's noise and bias (rad/s) and dynamics, then the vanes'
        and accelerometer's noise.
    """
    writes = [
        PropertyWrite(props.derivative_scale(key), scale)
        for key, scale in card.plant.derivative_scales.items()
    ]
    sensors = card.sensors
    dynamics = sensors.gyro_dynamics
    wn_radps = 0.0 if dynamics is None else 2.0 * math.pi * dynamics.natural_frequency_hz
    for g in props.GYROS:
        writes += [
            PropertyWrite(props.gyro_noise_radps[g],
                          math.radians(getattr(sensors.gyro_noise_dps, g))),
            PropertyWrite(props.gyro_bias_radps[g],
                          math.radians(getattr(sensors.gyro_bias_dps, g))),
            PropertyWrite(props.gyro_wn_radps[g], wn_radps),
            PropertyWrite(props.gyro_quantum_radps[g], math.radians(sensors.gyro_quantum_dps)),
        ]  # fmt: skip
        if dynamics is not None:
            writes.append(PropertyWrite(props.gyro_zeta[g], dynamics.damping))
    writes += [
        PropertyWrite(props.gyro_delay_frames, float(sensors.gyro_delay_frames(card.sim_rate_hz))),
        PropertyWrite(props.sensor_dynamics_on, 1.0 if sensors.gyro_dynamics_on else 0.0),
        PropertyWrite(props.alpha_vane_noise_rad, math.radians(sensors.vane_noise_deg.alpha)),
        PropertyWrite(props.beta_vane_noise_rad, math.radians(sensors.vane_noise_deg.beta)),
        PropertyWrite(props.accel_noise_g, sensors.accel_noise_g),
    ]  # fmt: skip
    return tuple(writes)


def post_trim_writes(card: Card, seed: int) -> tuple[PropertyWrite, ...]:
    """Writes that start what must not act during the trim: turbulence, second-order actuators.

    Parameters
    ----------
    card : Card
        The card: its turbulence and actuator model.
    seed : int
        Run seed (the turbulence's random stream is drawn from it).

    Returns
    -------
    tuple of PropertyWrite
        Empty for calm air and first-order actuators.
    """
    writes = []
    actuators = card.plant.actuators
    if actuators.order == 2:
        writes += [
            PropertyWrite(props.actuator_damping, actuators.damping),
            PropertyWrite(props.actuator_second_order, 1.0),
        ]
    turbulence = card.atmosphere.turbulence
    if turbulence is not None:
        writes += [
            PropertyWrite(props.turbulence_seed, float(turbulence.seed(seed))),
            PropertyWrite(props.turbulence_windspeed_20ft_fps,
                          turbulence.windspeed_at_20ft_kts * KT_TO_FPS),
            PropertyWrite(props.turbulence_severity, float(turbulence.severity_index)),
            PropertyWrite(props.turbulence_model,
                          float(props.TURBULENCE_MODELS[turbulence.model])),
        ]  # fmt: skip
    return tuple(writes)


#: What :meth:`FaultTimeline.apply` returns in a frame where nothing takes effect.
_NOTHING_DUE: tuple[TimelineEvent, ...] = ()


class FaultTimeline:
    """A card's faults and disturbances as timed property writes.

    Parameters
    ----------
    card : Card
        The test card.
    trim_rad : dict of str to float
        Trim position of every surface, for trim-relative locks.
    seed : int
        Run seed, for noise disturbances.
    """

    def __init__(self, card: Card, trim_rad: dict[str, float], seed: int) -> None:
        events = _surface_fault_events(card, trim_rad) + _gyro_fault_events(card)
        events += _plant_fault_events(card) + _disturbance_events(card)
        self.events: tuple[TimelineEvent, ...] = tuple(sorted(events, key=lambda e: e.time_s))
        self._next = 0
        frame_t_s = card.frame_times_s()
        moments = card.disturbance_moments_lbsft(frame_t_s, seed=seed)
        # per axis, the moment of every frame as floats (the same doubles), written each frame
        self._disturbance = [
            (props.disturbance_lbsft[axis], np.asarray(moments[axis], dtype=float).tolist())
            for axis in props.AXES if card.disturbances
        ]  # fmt: skip

    def apply(self, frame: int, time_s: float, write: Writer) -> Sequence[TimelineEvent]:
        """Apply the events due at ``time_s`` and the disturbance moments of ``frame``.

        Parameters
        ----------
        frame : int
            Control frame index (selects the disturbance moment sample).
        time_s : float
            Time of the frame, s; every event not yet applied whose time is at or
            before it takes effect.
        write : callable
            ``write(prop, value)``, e.g. :meth:`harness.core.sim.Simulation.set`.

        Returns
        -------
        sequence of TimelineEvent
            The events that took effect in this frame.
        """
        if not self._disturbance and (self._next == len(self.events)
                                      or time_s + _TIME_EPS_S < self.events[self._next].time_s):
            return _NOTHING_DUE  # the common frame: nothing to write
        due = []
        while (
            self._next < len(self.events) and self.events[self._next].time_s <= time_s + _TIME_EPS_S
        ):
            event = self.events[self._next]
            for w in event.writes:
                write(w.prop, w.value)
            due.append(event)
            self._next += 1
        for prop, moments in self._disturbance:
            if frame < len(moments):
                write(prop, moments[frame])
        return due


def apply_writes(writes: Iterable[PropertyWrite], write: Writer) -> None:
    """Apply property writes in order.

    Parameters
    ----------
    writes : iterable of PropertyWrite
        The writes.
    write : callable
        ``write(prop, value)``, e.g. :meth:`harness.core.sim.Simulation.set`.
    """
    for w in writes:
        write(w.prop, w.value)
