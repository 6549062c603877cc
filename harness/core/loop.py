"""The closed loop, built from parts: plant, law, pilot inputs, fault timeline, recorder.

One control frame::

    fault timeline -> property tree
    pilot inputs (card shapes, live sticks, or the compensatory pilot on the true attitude
        plus the card's shapes) -> rate command -> property tree
    sensor properties -> Measurements -> law.step -> surface commands -> property tree
    law internals, desired response -> property tree
    recorder row (harness.columns): truth, sensed, command, response, surfaces, internals
    JSBSim steps sim_rate / controller_rate times; truth -> abort limits

The law reads sensor outputs (not truth); the recorder and the abort checks read truth.
:meth:`ClosedLoop.from_card` builds every part from a test card; a caller with its own law
passes ``law=`` (see :mod:`adaptive.law`).
"""

from __future__ import annotations

import math
import operator
import sys
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from adaptive.law import ControlLaw, InformedLaw, ValuesLaw
from adaptive.types import Measurements, RateCommand
from aircraft.table import shipped_table
from harness import columns
from harness import properties as props
from harness.cards import AbortLimits, Card, stick_to_rate_commands_radps
from harness.cards.schema import PilotSettings
from harness.columns import Column
from harness.core.faults import FaultTimeline, apply_writes, initial_writes, post_trim_writes
from harness.core.laws import ConfigError, build_law
from harness.core.pilot import CompensatoryPilot
from harness.core.record import Recorder
from harness.core.response import ResponseModel
from harness.core.sim import Simulation, TrimResult
from harness.properties import AXES, CONTROLLED_SURFACES, SURFACES, Property

#: A surface within this of a position limit counts as at the limit, rad (0.1 deg): the
#: actuator lag approaches a limit asymptotically.
POSITION_LIMIT_TOL_RAD = math.radians(0.1)
#: A surface that moved at least this fraction of its rate limit over a frame counts as
#: rate-limited (JSBSim's rate limit holds it at exactly the limit).
RATE_LIMIT_FRACTION = 0.99

_INF = math.inf
_LARGEST = sys.float_info.max
#: ``_drain(map(_call, writers, values))`` calls each writer with its value, the loop in C.
_drain = deque(maxlen=0).extend
_call = operator.call

#: Where the air data the law is told are in a truth row (:data:`harness.columns.TRUTH`).
_VTRUE, _QBAR, _MACH = (columns.column_names(columns.TRUTH).index(name)
                        for name in ("vtrue_fps", "qbar_psf", "mach"))

__all__ = ["ClosedLoop", "ConfigError", "FrameTiming", "PilotInputs", "card_loop_parts"]


@dataclass(frozen=True)
class FrameTiming:
    """Rates and length of a run.

    Attributes
    ----------
    controller_rate_hz, sim_rate_hz, record_rate_hz : int
        Control frames, JSBSim steps and recorded rows per second.
    duration_s : float
        Length of the run.
    """

    controller_rate_hz: int
    sim_rate_hz: int
    record_rate_hz: int
    duration_s: float

    @classmethod
    def of(cls, card: Card) -> FrameTiming:
        """The timing a card asks for."""
        return cls(card.controller_rate_hz, card.sim_rate_hz, card.record_rate_hz,
                   card.duration_s)  # fmt: skip

    @property
    def frame_dt_s(self) -> float:
        """Length of a control frame, s."""
        return 1.0 / self.controller_rate_hz

    @property
    def steps_per_frame(self) -> int:
        """JSBSim steps per control frame."""
        return self.sim_rate_hz // self.controller_rate_hz

    @property
    def record_every(self) -> int:
        """Control frames per recorded row."""
        return self.controller_rate_hz // self.record_rate_hz

    @property
    def frame_count(self) -> int:
        """Control frames in the run."""
        return int(round(self.duration_s * self.controller_rate_hz))



def _bad_command(applied: Sequence[float], expected: int) -> str:
    """Why a law's surface commands cannot be flown: their count or a value not finite."""
    if len(applied) != expected:
        return f"the law returned {len(applied)} surface commands, expected {expected}"
    return f"the law returned a surface command that is not finite: {list(applied)}"

class PilotInputs:
    """The pilot's inputs: a card's shapes sampled at every frame, or live sticks, or a
    compensatory pilot (:mod:`harness.core.pilot`) closing the attitude loop of the card's
    ``pilot`` section, its stick added to the card's shapes on that axis.

    Parameters
    ----------
    card : Card
        The card (its shapes and pilot, or its command gradients for live sticks).
    sim : Simulation
        The simulation whose stick and rate-command properties are written (and, live, read;
        with a pilot, the attitude it sees).
    live : bool
        Take the sticks from the tree (written by MAVLink MANUAL_CONTROL) instead of the
        card's shapes.

    Raises
    ------
    ConfigError
        Live sticks for a card with a pilot (both would move the stick).
    """

    def __init__(self, card: Card, sim: Simulation, *, live: bool = False) -> None:
        if live and card.pilot is not None:
            raise ConfigError("pilot: a card with a compensatory pilot cannot take live sticks")
        self.live = live
        #: The compensatory pilot, or None.
        self.pilot: CompensatoryPilot | None = None
        self._gradients = card.command_gradients
        self._stick_nodes = [sim.node(props.lat_stick_norm), sim.node(props.lon_stick_norm),
                             sim.node(props.pedal_norm)]  # fmt: skip
        self._write_sticks = [n.set_double_value for n in self._stick_nodes]
        self._write_rates = [sim.node(props.rate_cmd_radps[a]).set_double_value for a in AXES]
        self._write_inputs = self._write_sticks + self._write_rates  # sticks, then rates
        self._rows: list[list[float]] = []
        self._rates_radps = np.zeros((0, 3))
        if not live:  # per frame: sticks (lat, lon, pedal) and rate commands (p, q, r)
            t_s = card.frame_times_s()
            self._rates_radps = np.stack(card.rate_commands_radps(t_s), axis=1)
            sticks = np.stack(card.stick_inputs_norm(t_s), axis=1)
            self._rows = np.concatenate([sticks, self._rates_radps], axis=1).tolist()
        if card.pilot is not None:
            self._bind_pilot(card.pilot, card, sim)

    def _bind_pilot(self, settings: PilotSettings, card: Card, sim: Simulation) -> None:
        """The pilot, its attitude reader, where its stick goes (the row's stick and rate
        on its axis, through the axis' command gradient) and its signals' properties."""
        attitude = props.theta_rad if settings.axis == "pitch" else props.phi_rad
        self._read_attitude = sim.node(attitude).get_double_value
        self.pilot = CompensatoryPilot(settings, 1.0 / card.controller_rate_hz,
                                       card.attitude_commands_deg(card.frame_times_s()))
        gradients = card.command_gradients
        pitch = settings.axis == "pitch"
        self._pilot_columns = (4, 1) if pitch else (3, 0)  # (rate, stick) in a row
        self._pilot_gradient_radps = math.radians(gradients.pitch_dps if pitch
                                                  else gradients.roll_dps)
        self._write_pilot = [sim.node(c.prop, create=True).set_double_value
                             for c in columns.PILOT if c.prop is not None]

    def planned_commands_radps(self, frames: int) -> np.ndarray | None:
        """The rate commands of the first ``frames`` frames, known before the flight.

        Parameters
        ----------
        frames : int
            Frames of the run (the last frame's inputs are held beyond the card's end).

        Returns
        -------
        numpy.ndarray or None
            (frames, 3) roll, pitch and yaw rate commands, rad/s, as :meth:`rate_command`
            gives them; None for live sticks and for a pilot (the loop closes through them).
        """
        if self.live or self.pilot is not None:
            return None
        last = self._rates_radps.shape[0] - 1
        return self._rates_radps[np.minimum(np.arange(frames), last)]

    def _with_pilot(self, pilot: CompensatoryPilot, frame: int, row: list[float]
                    ) -> list[float]:
        """A frame's row with the pilot's stick added on its axis (the sum clipped to the
        stick's stops, as :func:`harness.cards.stick_to_rate_commands_radps` clips); the
        pilot's signals written into the tree."""
        rate_at, stick_at = self._pilot_columns
        stick = min(1.0, max(-1.0, row[stick_at] + pilot.step(frame, self._read_attitude())))
        for write, value in zip(self._write_pilot, pilot.values(), strict=True):
            write(value)
        row = list(row)
        row[stick_at] = stick
        row[rate_at] = self._pilot_gradient_radps * stick
        return row

    def rate_command_radps(self, frame: int) -> tuple[float, float, float]:
        """The roll, pitch and yaw rate commands of a frame, rad/s (written into the tree
        with the sticks).

        Parameters
        ----------
        frame : int
            Frame index (the last frame's inputs are held beyond the card's end).

        Returns
        -------
        tuple of 3 float
        """
        if self.live:
            lat, lon, ped = [n.get_double_value() for n in self._stick_nodes]
            rates = stick_to_rate_commands_radps(lat, lon, ped, self._gradients)
            p, q, r = (float(v) for v in rates)
            _drain(map(_call, self._write_rates, (p, q, r)))
            return p, q, r
        row = self._rows[min(frame, len(self._rows) - 1)]
        if self.pilot is not None:
            row = self._with_pilot(self.pilot, frame, row)
        _drain(map(_call, self._write_inputs, row))
        _lat, _lon, _ped, p, q, r = row
        return p, q, r


def _trim_outside_tolerance(card: Card, trim: TrimResult, psi_rad: float) -> str | None:
    """Why the trimmed start is not the card's initial condition, or None when it is."""
    ic = card.initial
    heading_error_deg = (math.degrees(psi_rad) - ic.heading_deg + 180.0) % 360.0 - 180.0
    if abs(trim.alt_ft - ic.alt_ft) > ic.alt_tol_ft:
        return f"trim altitude {trim.alt_ft:.0f} ft is not {ic.alt_ft:.0f} +- {ic.alt_tol_ft} ft"
    if abs(trim.mach - ic.mach) > ic.mach_tol:
        return f"trim Mach {trim.mach:.3f} is not {ic.mach} +- {ic.mach_tol}"
    if abs(heading_error_deg) > ic.heading_tol_deg:
        return f"trim heading is {heading_error_deg:+.1f} deg off {ic.heading_deg} deg"
    return None


def _inside_rad(low_deg: float, high_deg: float) -> tuple[float, float]:
    """Angles in rad, ``low`` to ``high``, whose :func:`math.degrees` lies in ``[low_deg,
    high_deg]``: every angle between them does too, as ``degrees`` (one rounded product) is
    monotonic, so a check in rad against them decides as the check in degrees would."""
    low, high = math.radians(low_deg), math.radians(high_deg)
    while math.degrees(low) < low_deg:
        low = math.nextafter(low, math.inf)
    while math.degrees(high) > high_deg:
        high = math.nextafter(high, -math.inf)
    return low, high


@dataclass(frozen=True)
class _AbortLimits:
    """A card's abort limits, checked against the truth values of one frame."""

    limits: AbortLimits
    rate_max_radps: float
    #: Bounds inside which :meth:`violation` finds nothing (alpha and sideslip in rad,
    #: :func:`_inside_rad`): ``(alpha_min, alpha_max, beta_max, nz_min, nz_max, rate_max,
    #: alt_min, alt_max, vtrue_min)``; a frame inside them needs no further check.
    inside: tuple[float, ...]

    @classmethod
    def of(cls, limits: AbortLimits) -> _AbortLimits:
        alpha_min, alpha_max = _inside_rad(limits.alpha_min_deg, limits.alpha_max_deg)
        _, beta_max = _inside_rad(-limits.beta_max_deg, limits.beta_max_deg)
        rate_max_radps = math.radians(limits.rate_max_dps)
        box = (alpha_min, alpha_max, beta_max, limits.nz_min_g, limits.nz_max_g,
               rate_max_radps, limits.alt_min_ft, limits.alt_max_ft, limits.vtrue_min_fps)
        # finite bounds: an infinite value is never inside the box (the full check says why)
        return cls(limits, rate_max_radps,
                   tuple(max(-_LARGEST, min(_LARGEST, bound)) for bound in box))

    def violation(self, truth: list[float]) -> str | None:
        """Why the state ``truth`` (:data:`harness.columns.TRUTH` order) is outside the
        limits, or None when it is inside."""
        p, q, r, alpha, beta, phi, theta, _psi, alt, _mach, vt, _qbar, nz, *_pilot = truth
        lim = self.limits
        # a sum is finite only when every term is: the full check only when it is not
        if not math.isfinite(p + q + r + alpha + beta + phi + theta + alt + vt + nz) and not all(
                map(math.isfinite, (p, q, r, alpha, beta, phi, theta, alt, vt, nz))):
            return "state is not finite (NaN or infinite)"
        alpha_deg = math.degrees(alpha)
        if not lim.alpha_min_deg <= alpha_deg <= lim.alpha_max_deg:
            return (f"alpha {alpha_deg:.1f} deg outside "
                    f"[{lim.alpha_min_deg:g}, {lim.alpha_max_deg:g}]")  # fmt: skip
        beta_deg = math.degrees(beta)
        if abs(beta_deg) > lim.beta_max_deg:
            return f"sideslip {beta_deg:.1f} deg beyond +-{lim.beta_max_deg:g}"
        if not lim.nz_min_g <= nz <= lim.nz_max_g:
            return f"load factor {nz:.2f} g outside [{lim.nz_min_g}, {lim.nz_max_g}]"
        worst = max(abs(p), abs(q), abs(r))
        if worst > self.rate_max_radps:
            return f"body rate {math.degrees(worst):.0f} deg/s above {lim.rate_max_dps}"
        if not lim.alt_min_ft <= alt <= lim.alt_max_ft:
            return f"altitude {alt:.0f} ft outside [{lim.alt_min_ft}, {lim.alt_max_ft}]"
        if vt < lim.vtrue_min_fps:
            return f"airspeed {vt:.0f} ft/s below {lim.vtrue_min_fps}"
        return None


class _SurfaceMotion:
    """Per-surface rate over the last frame and 0/1 flags for sitting at a position limit
    and moving at the rate limit (the plant's actuator limits, from the derivative table).

    A frame records its surface group's commands and positions, and the positions of the
    frame before (:attr:`previous`) unless every frame is recorded (``derive_previous``:
    then they are the row before's); the rest of the group is left to :meth:`finish`, which
    turns blocks of such rows into the telemetry's surface columns, a whole block at a time
    (the same IEEE operations as one value at a time).

    Parameters
    ----------
    frame_dt_s : float
        Length of a control frame, s.
    positions_rad : sequence of float
        The surfaces' positions at the start (the origin of the first frame's rates), rad.
    first_column : int
        Index of the surface group's first column in a telemetry row.
    derive_previous : bool
        Every frame is recorded: the previous positions are taken from the rows.
    """

    def __init__(self, frame_dt_s: float, positions_rad: Sequence[float],
                 first_column: int, *, derive_previous: bool = False) -> None:
        table = shipped_table().actuators
        actuators = [table[s] for s in SURFACES]
        self._inv_dt = 1.0 / frame_dt_s
        self._low = np.array([a.min_rad + POSITION_LIMIT_TOL_RAD for a in actuators])
        self._high = np.array([a.max_rad - POSITION_LIMIT_TOL_RAD for a in actuators])
        self._step = np.array([RATE_LIMIT_FRACTION * a.rate_radps * frame_dt_s
                               for a in actuators])  # fmt: skip
        self._first = first_column
        self._columns = slice(first_column,
                              first_column + len(SURFACES) * len(columns.SURFACE_FIELDS))
        #: Whether the frames leave the previous positions to :meth:`finish`.
        self.derive_previous = derive_previous
        #: Positions of the frame before, rad (the origin of this frame's rates).
        self.previous: list[float] = list(positions_rad)
        # the origin of the rates of the next block of rows, when derived
        self._origin = np.array(positions_rad, dtype=float)

    def derived_columns(self, names: Sequence[Column]) -> list[str]:
        """The columns of a row (``names``, the recorder's) whose places in the surface
        group the frames do not fill: the previous positions when derived, the rest of the
        group always (as the rows are recorded, before :meth:`finish`)."""
        n = len(SURFACES)
        start = 2 * n if self.derive_previous else 3 * n
        first = self._first
        return [c.name for c in names[first + start:first + n * len(columns.SURFACE_FIELDS)]]

    def advance(self, positions_rad: list[float]) -> None:
        """This frame's positions become the origin of the next frame's rates."""
        self.previous = positions_rad

    def finish(self, rows: np.ndarray) -> None:
        """Turn the surface groups of recorded rows (commands, positions, previous
        positions or nothing, nothing) into :data:`harness.columns.SURFACE_FIELDS` per
        surface: command, position, rate over the frame, at a position limit, at the rate
        limit (flags as 0/1), in place.

        Parameters
        ----------
        rows : numpy.ndarray
            (rows, columns) telemetry rows as the frames recorded them, every row once and
            in order.
        """
        group = rows[:, self._columns]
        n = len(SURFACES)
        commands, positions, previous = group[:, :n], group[:, n:2 * n], group[:, 2 * n:3 * n]
        if self.derive_previous and len(rows):
            previous[0] = self._origin
            previous[1:] = positions[:-1]
            self._origin = positions[-1].copy()
        move = positions - previous
        fields = (commands, positions, move * self._inv_dt,
                  (positions <= self._low) | (positions >= self._high),
                  np.abs(move) >= self._step)  # fmt: skip
        group[:] = np.stack(fields, axis=2).reshape(len(rows), -1)


class _RowFinisher:
    """The recorder's ``finish`` of a closed loop: what its frames leave out of the rows,
    filled in blocks of rows (the same IEEE operations on the same values as a frame at a
    time). Apart from the loop, so that the recorder holds no reference back to it.

    Parameters
    ----------
    frame_dt_s : float
        Length of a control frame, s.
    record_every : int
        Control frames per recorded row.
    planned : tuple of (numpy.ndarray, numpy.ndarray) or None
        The commands and desired responses of every frame, (frames, 3) each, when known
        ahead (then the rows leave them out).
    motion : _SurfaceMotion
        The surface group's finish.
    """

    def __init__(self, frame_dt_s: float, record_every: int,
                 planned: tuple[np.ndarray, np.ndarray] | None, motion: _SurfaceMotion) -> None:
        self._frame_dt_s, self._every, self._planned, self._motion = (
            frame_dt_s, record_every, planned, motion)

    def finish(self, rows: np.ndarray, first: int) -> None:
        """Fill the time, the commands and desired responses known ahead and the surface
        group (:meth:`_SurfaceMotion.finish`) of a block of recorded rows, in place.

        Parameters
        ----------
        rows : numpy.ndarray
            (rows, columns) telemetry rows as the frames recorded them.
        first : int
            Index of the first of them among the rows recorded.
        """
        frames = np.arange(first, first + len(rows)) * self._every
        rows[:, 0] = frames * self._frame_dt_s
        if self._planned is not None:
            commands, desired = self._planned
            start = 1 + len(columns.TRUTH) + len(columns.SENSED)
            rows[:, start:start + 3] = commands[frames]
            rows[:, start + 3:start + 6] = desired[frames]
        self._motion.finish(rows)


class ClosedLoop:
    """An aircraft, a control law and a timeline, advanced one control frame at a time.

    Build it with :meth:`from_card`, or from its parts.

    Parameters
    ----------
    sim : Simulation
        The trimmed plant.
    trim : TrimResult
        Its trim.
    law : ControlLaw
        The control law (reset here).
    inputs : PilotInputs
        The pilot's inputs.
    timeline : FaultTimeline
        Faults and disturbances.
    response : ResponseModel
        The desired response to the pilot's command.
    timing : FrameTiming
        Rates and duration.
    abort : AbortLimits
        Limits that end the run as ABORTED.
    extra_signals : sequence of str
        Names of catalog properties to record as extra columns.
    seed : int
        The run's seed (recorded in the telemetry metadata).
    abort_reason : str, optional
        A reason the run cannot start (a trim outside the card's tolerances).
    delay_frames : int
        Control frames between the measurements a command is computed from and the command
        reaching the actuators (a computational delay; the trim commands fill the first).
    added_delay_steps : int
        JSBSim steps of transport delay added to ``delay_frames`` (the delay margin's
        flights): a frame's command reaches the actuators that many steps later, the
        previous command held until then (the zero-order hold delayed as a whole, exact to
        one JSBSim step).
    informed : bool
        Tell the law each timeline entry's onset and removal through its ``on_fault``, when
        it has one (:class:`adaptive.law.InformedLaw`; the card's ``controller.informed``).
    """

    def __init__(
        self,
        sim: Simulation,
        trim: TrimResult,
        law: ControlLaw,
        inputs: PilotInputs,
        timeline: FaultTimeline,
        response: ResponseModel,
        timing: FrameTiming,
        abort: AbortLimits,
        *,
        extra_signals: Sequence[str] = (),
        seed: int = 0,
        abort_reason: str | None = None,
        delay_frames: int = 0,
        added_delay_steps: int = 0,
        informed: bool = False,
    ) -> None:
        self.sim, self.trim, self.law, self.inputs = sim, trim, law, inputs
        self.timeline, self.response, self.timing, self.seed = timeline, response, timing, seed
        self.frame_dt_s = timing.frame_dt_s
        self.steps_per_frame = timing.steps_per_frame
        self.record_every = timing.record_every
        self.frame_count = timing.frame_count
        self.frame = 0
        self.events: list[tuple[float, str]] = []
        self.abort_reason = abort_reason
        if abort_reason is not None:
            self.events.append((0.0, f"ABORTED: {abort_reason}"))
        #: The law's ``on_fault`` on the informed track, None on the passive one.
        self._on_fault = law.on_fault if informed and isinstance(law, InformedLaw) else None
        self._abort_limits = _AbortLimits.of(abort)
        #: The law's ``step_values`` when it has one (:class:`adaptive.law.ValuesLaw`).
        self._step_values = law.step_values if isinstance(law, ValuesLaw) else None
        self._inside = self._abort_limits.inside
        self._bind_nodes(extra_signals)
        trim_cmd = tuple(n.get_double_value() for n in self._cmd_nodes)
        whole_frames, self._delay_steps = divmod(
            delay_frames * self.steps_per_frame + added_delay_steps, self.steps_per_frame)
        self._delayed: deque[tuple[float, ...]] = deque([trim_cmd] * whole_frames)
        #: The command applied in the previous frame (held for the first ``_delay_steps``).
        self._held: tuple[float, ...] = trim_cmd
        law.reset()
        response.reset(tuple(self._truth[:3]))
        # the desired response to commands known ahead (a card's shapes) is integrated once,
        # before the flight; to live sticks, frame by frame
        planned = inputs.planned_commands_radps(self.frame_count)
        #: The commands and desired responses of every frame when known ahead, else None.
        self._planned: tuple[np.ndarray, np.ndarray] | None = (
            None if planned is None else (planned, response.trajectory_radps(planned)))
        self._desired: list[list[float]] | None = (
            None if self._planned is None else self._planned[1].tolist())
        self._motion = _SurfaceMotion(self.frame_dt_s,
                                      [read() for read in self._read_positions],
                                      len(columns.HARNESS) - len(columns.SURFACE),
                                      derive_previous=self.record_every == 1)
        self.columns: tuple[Column, ...] = (
            columns.HARNESS
            + tuple(Column(s.name, s.unit, s.description, s.integer) for s in law.internals)
            + tuple(Column(name, getattr(props, name).unit, getattr(props, name).description)
                    for name in extra_signals)
            + (columns.PILOT if inputs.pilot is not None else ())
        )  # fmt: skip
        #: Whether a row records the previous positions (not every frame recorded); the
        #: pilot, whose signals a row records.
        self._recorded_previous = not self._motion.derive_previous
        self._pilot = inputs.pilot
        # what the frames do not record, the recorder's finish derives in blocks of rows
        finisher = _RowFinisher(self.frame_dt_s, self.record_every, self._planned, self._motion)
        derived = [columns.TIME[0].name, *self._motion.derived_columns(self.columns)]
        if self._planned is not None:
            derived += [c.name for c in columns.COMMAND + columns.MODEL]
        self.recorder = Recorder(self.columns, self.frame_count // self.record_every + 1,
                                 finish=finisher.finish, derived=derived)

    @classmethod
    def from_card(
        cls,
        card: Card,
        *,
        seed: int | None = None,
        live: bool = False,
        law: ControlLaw | None = None,
        card_dir: Path | None = None,
        sim_outputs: Sequence[Path] = (),
        added_delay_steps: int = 0,
    ) -> ClosedLoop:
        """Every part from a test card: trimmed plant, law, inputs, timeline, response.

        Parameters
        ----------
        card : Card
            The test card.
        seed : int, optional
            Run seed (sensor noise, noise disturbances); the card's own when omitted.
        live : bool
            Pilot inputs from the stick properties of the tree (MAVLink MANUAL_CONTROL).
        law : ControlLaw, optional
            A law to fly instead of the card's ``controller.law``.
        card_dir : Path, optional
            The card's folder (for a law given as a file next to the card).
        sim_outputs : sequence of Path
            JSBSim output directives for the plant (see :class:`harness.core.sim.Simulation`).
        added_delay_steps : int
            JSBSim steps of transport delay added to the card's ``controller.delay_frames``.

        Returns
        -------
        ClosedLoop

        Raises
        ------
        ConfigError
            When the card's law cannot be built or refuses a parameter.
        SimulationError
            When JSBSim cannot load, initialize or trim the model. A trim outside the
            card's tolerances is not an error: the loop starts aborted (``abort_reason``).
        """
        parts = card_loop_parts(card, seed=seed, live=live, law=law, card_dir=card_dir,
                                sim_outputs=sim_outputs)
        return cls(**parts, added_delay_steps=added_delay_steps)

    # --- property access ----------------------------------------------------------------
    def read(self, prop: Property) -> float:
        """Value of a property of the simulation's tree.

        Parameters
        ----------
        prop : Property
            Catalog property (:mod:`harness.properties`).

        Returns
        -------
        float
            Its current value, in the unit its name carries.
        """
        return self.sim.get(prop)

    def write(self, prop: Property, value: float) -> None:
        """Set a property of the simulation's tree.

        Parameters
        ----------
        prop : Property
            Catalog property (:mod:`harness.properties`).
        value : float
            New value, in the unit the property's name carries.
        """
        self.sim.set(prop, value)

    @property
    def time_s(self) -> float:
        """Time of the next control frame, s."""
        return self.frame * self.frame_dt_s

    @property
    def done(self) -> bool:
        """Whether the run's duration is flown or the run aborted."""
        return self.abort_reason is not None or self.frame >= self.frame_count

    def _bind_nodes(self, extra_signals: Sequence[str]) -> None:
        """Look every property of a frame up once; keep bound readers and writers (a call
        per value, no attribute lookups in the frame)."""
        node = self.sim.node
        self._truth_nodes = [node(c.prop) for c in columns.TRUTH]
        self._read_truth = [n.get_double_value for n in self._truth_nodes]
        self._truth = [read() for read in self._read_truth]
        self._read_sensed = [node(c.prop).get_double_value for c in columns.SENSED]
        self._pos_nodes = [node(props.surface[s].pos_rad) for s in SURFACES]
        self._read_positions = [n.get_double_value for n in self._pos_nodes]
        self._cmd_nodes = [node(props.surface[s].cmd_rad) for s in CONTROLLED_SURFACES]
        self._write_cmd = [n.set_double_value for n in self._cmd_nodes]
        self._commands = len(self._write_cmd)
        self._set, self._step = self.sim.set, self.sim.step
        self._read_scheduled_cmd = [node(props.surface[s].cmd_rad).get_double_value
                                    for s in SURFACES[len(CONTROLLED_SURFACES):]]
        self._write_model = [node(c.prop, create=True).set_double_value for c in columns.MODEL]
        self._write_internals = [node(props.law_internal(s.name, s.unit, s.description),
                                      create=True).set_double_value
                                 for s in self.law.internals]  # fmt: skip
        self._read_extra = [node(getattr(props, name)).get_double_value
                            for name in extra_signals]
        # what a frame reads before the law and writes after it, each in one pass
        self._read_measured = self._read_sensed + self._read_positions
        self._sensors = len(self._read_sensed)
        self._write_frame = self._write_cmd + self._write_internals + self._write_model

    # --- one frame ----------------------------------------------------------------------
    def step_frame(self) -> None:
        """Advance one control frame (no-op once the run is done)."""
        frame = self.frame
        if self.abort_reason is not None or frame >= self.frame_count:
            return
        t_s = frame * self.frame_dt_s
        for event in self.timeline.apply(frame, t_s, self._set):
            self.events.append((t_s, event.text))
            if self._on_fault is not None and event.notice is not None:
                self._on_fault(event.notice)
        command = self.inputs.rate_command_radps(frame)
        measured = list(map(_call, self._read_measured))  # sensors, then surface positions
        sensed, positions = measured[:self._sensors], measured[self._sensors:]
        # air data: the truth read after the last step (nothing between changes it)
        truth = self._truth
        vt, qbar, mach = truth[_VTRUE], truth[_QBAR], truth[_MACH]
        step_values = self._step_values
        if step_values is not None:
            values = step_values(*sensed, vt, qbar, mach, positions, *command)
            applied, internals = values[:self._commands], values[self._commands:]
        else:
            # positional, in field order (time_s, p, q, r, alpha, beta, vtrue, qbar, mach,
            # surface positions): measurably cheaper than keywords per frame
            out = self.law.step(Measurements(t_s, *sensed, vt, qbar, mach, tuple(positions)),
                                RateCommand(*command))
            applied, internals = out.surface_cmd_rad, out.internals
        # a sum is finite only when every term is (one check per frame, not six)
        if len(applied) != self._commands or not math.isfinite(sum(applied)):
            self.abort_reason = _bad_command(applied, self._commands)
            self.events.append((t_s, f"ABORTED: {self.abort_reason}"))
            return
        if len(internals) != len(self._write_internals):
            raise ValueError(f"the law returned {len(internals)} internals, expected "
                             f"{len(self._write_internals)} (its internals)")
        if self._delayed:
            self._delayed.append(applied)
            applied = self._delayed.popleft()
        held_steps = self._delay_steps
        if held_steps:  # the previous command still reaches the actuators for a part frame
            _drain(map(_call, self._write_cmd, self._held))
            self.sim.step(held_steps)
            self._held = applied
        planned = self._desired
        desired = self.response.rates_radps() if planned is None else planned[frame]
        # surface commands, the law's internals, the desired response: one pass in C
        _drain(map(_call, self._write_frame, [*applied, *internals, *desired]))
        if frame % self.record_every == 0:
            # one row, group by group in harness.columns.HARNESS order, then the law's
            # internals, the extra signals and the pilot's signals, from the values the frame
            # already read or wrote (surface commands as applied), without the columns
            # _RowFinisher derives; unpacked straight into the recorder (no row list)
            previous, pilot = self._recorded_previous, self._pilot
            ahead = planned is not None  # commands and desired response derived
            self.recorder.append(
                *truth, *sensed, *(() if ahead else command), *(() if ahead else desired),
                *applied, *map(_call, self._read_scheduled_cmd), *positions,
                *(self._motion.previous if previous else ()), *internals,
                *map(_call, self._read_extra), *(pilot.values() if pilot is not None else ()))
        if self._recorded_previous:
            self._motion.advance(positions)
        if planned is None:
            self.response.advance(command)
        self._step(self.steps_per_frame - held_steps)
        self.frame = frame + 1
        self._truth = truth = list(map(_call, self._read_truth))
        # inside the limits' box nothing is violated: the full check only outside it
        a_lo, a_hi, b_hi, nz_lo, nz_hi, w_hi, alt_lo, alt_hi, vt_lo = self._inside
        p, q, r, alpha, beta, phi, theta, _psi, alt, _mach, vt, _qbar, nz = truth[:13]
        if not (a_lo <= alpha <= a_hi and -b_hi <= beta <= b_hi and nz_lo <= nz <= nz_hi
                and -w_hi <= p <= w_hi and -w_hi <= q <= w_hi and -w_hi <= r <= w_hi
                and alt_lo <= alt <= alt_hi and vt_lo <= vt < _INF
                and -_INF < phi < _INF and -_INF < theta < _INF):
            reason = self._abort_limits.violation(truth)
            if reason is not None:
                self.abort_reason = reason
                self.events.append((self.time_s, f"ABORTED: {reason}"))

    def run(self) -> None:
        """Fly the rest of the run."""
        step_frame = self.step_frame
        while self.abort_reason is None and self.frame < self.frame_count:  # not done
            step_frame()


def card_loop_parts(
    card: Card,
    *,
    seed: int | None = None,
    live: bool = False,
    law: ControlLaw | None = None,
    card_dir: Path | None = None,
    sim_outputs: Sequence[Path] = (),
) -> dict[str, object]:
    """The parts of a card's closed loop, as keyword arguments of :class:`ClosedLoop`.

    Parameters
    ----------
    card : Card
        The test card.
    seed : int, optional
        Run seed; the card's own when omitted.
    live : bool
        Pilot inputs from the tree's stick properties.
    law : ControlLaw, optional
        A law instead of the card's.
    card_dir : Path, optional
        The card's folder (a law given as a file).
    sim_outputs : sequence of Path
        JSBSim output directives for the plant (see :class:`harness.core.sim.Simulation`).

    Returns
    -------
    dict of str to object

    Raises
    ------
    ConfigError
        When the card's law cannot be built.
    SimulationError
        When JSBSim cannot load, initialize or trim the model.
    """
    run_seed = card.seed if seed is None else seed
    from_card = law is None
    if from_card:
        build_law(card, card_dir)  # before JSBSim: a bad parameter costs nothing
    sim = Simulation(dt_s=1.0 / card.sim_rate_hz, seed=run_seed, outputs=sim_outputs)
    ic = card.initial
    wind = card.atmosphere.wind
    north, east = wind.ned_fps() if wind is not None else (0.0, 0.0)
    sim.initialize(alt_ft=ic.alt_ft, mach=ic.mach, psi_deg=ic.heading_deg,
                   wind_north_fps=north, wind_east_fps=east)
    apply_writes(initial_writes(card), sim.set)
    trim = sim.trim()
    apply_writes(post_trim_writes(card, run_seed), sim.set)
    if from_card:  # the onboard model is the table at the trimmed start
        law = build_law(card, card_dir, point=trim.aero_point())
    return {
        "sim": sim,
        "trim": trim,
        "law": law,
        "inputs": PilotInputs(card, sim, live=live),
        "timeline": FaultTimeline(card, trim.surface_pos_rad, run_seed),
        "response": ResponseModel(card.response, 1.0 / card.controller_rate_hz),
        "timing": FrameTiming.of(card),
        "abort": card.abort.with_envelope(shipped_table().envelope),
        "extra_signals": tuple(card.record.extra_signals),
        "seed": run_seed,
        "abort_reason": _trim_outside_tolerance(card, trim, sim.get(props.psi_rad)),
        "delay_frames": card.controller.delay_frames,
        "informed": card.controller.informed,
    }

