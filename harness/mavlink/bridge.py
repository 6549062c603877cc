"""The vehicle side of the MAVLink bridge: links, pacing, dispatch, telemetry and logs.

:class:`Bridge` owns the links (:class:`~harness.mavlink.links.Radio`) and the vehicle
(:class:`~harness.mavlink.vehicle.Vehicle`) and runs one single-threaded loop: control
frames paced to wall-clock time times ``speed``, and between frames the packets that arrive,
each handled at once (so a parameter, a fault or a stick input is in the tree before the
next frame). Nothing a ground station sends can stop it: a handler that fails on a
well-formed but absurd message is counted as a dropped packet and reported in a STATUSTEXT.

Fair input: incoming packets are parsed one datagram per peer in turn (:mod:`.links`: per
peer queues that drop a flooding peer's oldest datagrams, a budget of datagrams per peer
and control frame) only until the next frame is due, and each frame leaves them at least
:data:`MIN_INPUT_SHARE` of a frame's wall-clock time. Frames and telemetry therefore keep
their simulated rates and a ``--speed 1`` vehicle keeps real time under a flood, while
every other peer's commands and parameter sets are handled within a frame or two. A peer
whose datagrams are dropped is named in a STATUSTEXT (at most every 5 s; ``harness serve``
prints it) and in the per-peer counts ``harness serve`` prints when it stops.

Lockstep (``serve --lockstep``, as simulator lockstep in PX4 and ArduPilot): a frame flies
only once the driving ground tool has released it with MAV_CMD_USER_5 (p1 = the frame's
index on the card clock, sent after that frame's inputs), and never earlier than
``speed`` allows. ``harness fly`` drives it: each frame gets exactly the inputs the card
gives it however slowly the ground side runs. Until a frame is released the aircraft
holds; heartbeats, parameters and commands are answered meanwhile. MAN_TIMEOUT_S then
counts simulated time.

Identity: system 1, component 1, MAV_TYPE_FIXED_WING, MAV_AUTOPILOT_GENERIC, armed, state
ACTIVE, custom mode as :mod:`.modes` defines (piloted, flying a card). HEARTBEAT at 1 Hz
wall-clock. PROTOCOL_VERSION (MAVLink 2) on MAV_CMD_REQUEST_MESSAGE or
MAV_CMD_REQUEST_PROTOCOL_VERSION; AUTOPILOT_VERSION with :data:`CAPABILITIES`; messages it
does not have (COMPONENT_METADATA, COMPONENT_INFORMATION, AVAILABLE_MODES, ...) are
answered UNSUPPORTED, so QGroundControl's connection sequence moves straight on.

Piloted input: MANUAL_CONTROL (target 0 or 1) x = pitch (+1000 forward stick = nose down,
so longitudinal stick ``-x/1000``), y = roll (``y/1000``, right +), r = yaw (``r/1000``,
right pedal +); z and buttons ignored (the autothrottle holds Mach); an axis at INT16_MAX
(invalid) reads neutral. The loop maps sticks to rate commands with the card's command
gradients. When no MANUAL_CONTROL arrives for ``MAN_TIMEOUT_S`` (0.5 s of wall-clock time
by default) the sticks return to neutral and a STATUSTEXT says so.

Missions (https://mavlink.io/en/services/mission.html): the vehicle stores none. A download
gets MISSION_COUNT 0 for mission, fence and rally; a request for an item MISSION_ACK
INVALID_SEQUENCE; an upload of zero items or a clear MISSION_ACK ACCEPTED, of any item
MISSION_ACK NO_SPACE. MAVLink FTP is answered with a NAK, and a request for the parameter
file with the parameter list too (:mod:`.ftp`).

Signing: with a key, every message sent is signed; HEARTBEAT, PARAM_REQUEST_LIST,
PARAM_REQUEST_READ, TIMESYNC, SYSTEM_TIME, MISSION_REQUEST_LIST, MISSION_REQUEST_INT,
MISSION_ACK, FILE_TRANSFER_PROTOCOL (always refused) and RADIO_STATUS are accepted unsigned
(they change nothing); anything else unsigned or wrongly signed (commands, parameter sets,
manual control, mode changes, stream requests, mission uploads) is refused and counted
(``rx_refused``), with a STATUSTEXT at most every 5 s.
"""

from __future__ import annotations

import math
import select
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink2

from harness.cards import Card, shipped_cards
from harness.core.cards import apply_overrides, load_card
from harness.core.record import TELEMETRY_FILE, Recorder, write_telemetry
from harness.core.sim import SimulationError

from . import commands, ftp, modes, telemetry
from .links import Endpoint, Radio, Tlog, UdpLink
from .params import ENCODING_CAPABILITY, ParamServer, ParamTable
from .vehicle import TELEMETRY_COLUMNS, Vehicle

M = mavlink2
SYSTEM_ID = 1
COMPONENT_ID = 1
#: Version reported in AUTOPILOT_VERSION (major, minor, patch).
VERSION = (0, 1, 0)
#: AUTOPILOT_VERSION capability bits, each one true of this bridge: integer parameters are
#: encoded bytewise (PARAM_ENCODE_BYTEWISE; see :mod:`.params`), COMMAND_INT, the mission
#: protocol with MISSION_ITEM_INT (an empty mission), MAVLink 2.
CAPABILITIES = (
    ENCODING_CAPABILITY
    | M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | M.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | M.MAV_PROTOCOL_CAPABILITY_MAVLINK2
)
#: Messages accepted without a valid signature when signing is on.
UNSIGNED_OK = frozenset({
    M.MAVLINK_MSG_ID_HEARTBEAT,
    M.MAVLINK_MSG_ID_PARAM_REQUEST_LIST,
    M.MAVLINK_MSG_ID_PARAM_REQUEST_READ,
    M.MAVLINK_MSG_ID_TIMESYNC,
    M.MAVLINK_MSG_ID_SYSTEM_TIME,
    M.MAVLINK_MSG_ID_MISSION_REQUEST_LIST,
    M.MAVLINK_MSG_ID_MISSION_REQUEST_INT,
    M.MAVLINK_MSG_ID_MISSION_ACK,
    M.MAVLINK_MSG_ID_FILE_TRANSFER_PROTOCOL,
    M.MAVLINK_MSG_ID_RADIO_STATUS,
})
DEFAULT_MANUAL_TIMEOUT_S = 0.5
#: Share of a frame's wall-clock time that incoming packets always get.
MIN_INPUT_SHARE = 0.25
#: Parameter changes are looked for every this many frames (and after every command).
ANNOUNCE_EVERY_FRAMES = 10
_INT16_MAX = 32767
_REFUSAL_NOTICE_S = 5.0
_TELEMETRY_FLUSH_S = 30.0
_MAX_LAG_S = 0.25
_STATUSTEXT_CHARS = 50
_PARAM_PUMP_S = 0.01
_IDLE_WAIT_S = 0.05


@dataclass(frozen=True)
class BridgeOptions:
    """How ``harness serve`` runs.

    Parameters
    ----------
    endpoints : list of Endpoint
        Links (``udpout`` and ``udpin``).
    speed : float
        Simulated seconds per wall-clock second.
    signing_key : bytes, optional
        Sign everything, refuse unsigned commands.
    tlog : Tlog, optional
        Open ``.tlog`` of every packet sent and every packet accepted (closed with the
        bridge).
    telemetry_dir : Path, optional
        Existing folder for ``telemetry.parquet`` (one row per control frame).
    lockstep : bool
        Fly a frame only once a ground tool has released it (MAV_CMD_USER_5).
    """

    endpoints: list[Endpoint]
    speed: float = 1.0
    signing_key: bytes | None = None
    tlog: Tlog | None = None
    telemetry_dir: Path | None = None
    lockstep: bool = False


@dataclass
class _Counters:
    handler_errors: int = 0
    overruns: int = 0
    frames: int = 0
    notices: dict[str, float] = field(default_factory=dict)


class Bridge:
    """A live MAVLink vehicle.

    Parameters
    ----------
    vehicle : Vehicle
        The aircraft.
    options : BridgeOptions
        Links, speed, signing, logs.
    on_text : callable, optional
        ``on_text(boot_s, severity, text)`` for every STATUSTEXT sent (the console log of
        ``harness serve``).

    Raises
    ------
    ValueError
        When ``options.speed`` is not a positive finite number.
    """

    def __init__(
        self, vehicle: Vehicle, options: BridgeOptions,
        on_text: Callable[[float, int, str], None] | None = None,
    ) -> None:
        self.on_text = on_text
        if not options.speed > 0.0 or not math.isfinite(options.speed):
            raise ValueError(f"speed must be a positive number, not {options.speed}")
        self.vehicle = vehicle
        self.options = options
        self.radio = Radio(
            options.endpoints,
            system_id=SYSTEM_ID,
            component_id=COMPONENT_ID,
            key=options.signing_key,
            allow_unsigned=UNSIGNED_OK.__contains__,
            tlog=options.tlog,
        )
        self.mav = self.radio.mav
        ic = vehicle.serve_card.initial
        self.settings: dict[str, float] = {
            "CARD_ALT_FT": ic.alt_ft,
            "CARD_MACH": ic.mach,
            "CARD_HDG_DEG": ic.heading_deg,
            "MAN_TIMEOUT_S": DEFAULT_MANUAL_TIMEOUT_S,
        }
        self.params = ParamServer(ParamTable(vehicle, self.settings), self.mav, self.send,
                                  lambda text: self.statustext(text, M.MAV_SEVERITY_WARNING))
        self.scheduler = telemetry.StreamScheduler(vehicle.frame_us)
        self.counters = _Counters()
        self._after_ack: list[Callable[[], None]] = []
        self._statustext_id = 0
        self._last_manual: float | None = None  # wall s, or simulated s in lockstep
        #: Lockstep: the last frame index (card clock) released; -1 before the first.
        self.released_frame = -1
        self._load_args = (0, False, False)
        self._load_count = 0
        self._load_permille = 0
        self._recorder: Recorder | None = None
        if options.telemetry_dir is not None:
            self._recorder = Recorder((*TELEMETRY_COLUMNS, "boot_s", "load_count"), 1 << 16)
        self._last_flush_wall = time.monotonic()
        self._refused_reported = 0
        self._overflow_reported: dict[str, int] = {}
        self._round = (-1, -math.inf)  # (frame count, wall s) of the last input round
        self._restart_clock = False
        self._rows_seen = 0
        self._closed = False

    # --- sending ------------------------------------------------------------------------
    def send(self, msg: mavlink2.MAVLink_message) -> None:
        """Send one message on every link (and into the tlog).

        Parameters
        ----------
        msg : MAVLink_message
            The message, encoded with this bridge's MAVLink instance.
        """
        self.mav.send(msg)

    def statustext(self, text: str, severity: int | None = None) -> None:
        """Send a STATUSTEXT, in 50-character chunks when longer (and tell ``on_text``).

        Parameters
        ----------
        text : str
            The text (UTF-8; longer texts go out as chunks sharing one id).
        severity : int, optional
            MAV_SEVERITY; when omitted, chosen from the text (aborts and crashes CRITICAL,
            failed criteria WARNING, faults NOTICE, else INFO).
        """
        if severity is None:
            severity = _severity(text)
        if self.on_text is not None:
            self.on_text(self.vehicle.boot_us * 1e-6, severity, text)
        data = text.encode("utf-8", errors="replace")
        if len(data) <= _STATUSTEXT_CHARS:
            self.send(self.mav.statustext_encode(severity, data))
            return
        self._statustext_id = self._statustext_id % 65535 + 1
        chunks = [data[i : i + _STATUSTEXT_CHARS] for i in range(0, len(data), _STATUSTEXT_CHARS)]
        for seq, chunk in enumerate(chunks):
            self.send(self.mav.statustext_encode(severity, chunk, self._statustext_id, seq))

    def heartbeat(self) -> None:
        """Send one HEARTBEAT."""
        mode = modes.CARD if self.vehicle.mode == "card" else modes.PILOTED
        self.send(self.mav.heartbeat_encode(
            M.MAV_TYPE_FIXED_WING, M.MAV_AUTOPILOT_GENERIC, modes.BASE_MODE[mode],
            modes.CUSTOM_MODE[mode], M.MAV_STATE_ACTIVE,
        ))

    def after_ack(self, action: Callable[[], None]) -> None:
        """Run ``action`` right after the COMMAND_ACK of the command being handled.

        Parameters
        ----------
        action : callable
            Called with no arguments.
        """
        self._after_ack.append(action)

    def can_send_once(self, msg_id: int) -> bool:
        """Whether MAV_CMD_REQUEST_MESSAGE can send ``msg_id``.

        Parameters
        ----------
        msg_id : int
            MAVLink message id.

        Returns
        -------
        bool
            True for AUTOPILOT_VERSION, PROTOCOL_VERSION, HEARTBEAT and every streamed
            telemetry message.
        """
        return msg_id in (
            M.MAVLINK_MSG_ID_AUTOPILOT_VERSION, M.MAVLINK_MSG_ID_HEARTBEAT,
            telemetry.PROTOCOL_VERSION_ID,
        ) or self.scheduler.supports(msg_id)

    def send_once(self, msg_id: int) -> None:
        """Send one message now (requested by MAV_CMD_REQUEST_MESSAGE and friends).

        Parameters
        ----------
        msg_id : int
            MAVLink message id; check it first with :meth:`can_send_once`.
        """
        if msg_id == M.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            self.send(self.autopilot_version())
        elif msg_id == M.MAVLINK_MSG_ID_HEARTBEAT:
            self.heartbeat()
        elif msg_id == telemetry.PROTOCOL_VERSION_ID:
            self.send(telemetry.ProtocolVersion())
        else:
            self._emit([msg_id])

    def autopilot_version(self) -> mavlink2.MAVLink_message:
        """AUTOPILOT_VERSION with this bridge's capability bits."""
        major, minor, patch = VERSION
        sw = (major << 24) | (minor << 16) | (patch << 8) | M.FIRMWARE_VERSION_TYPE_DEV
        return self.mav.autopilot_version_encode(
            CAPABILITIES, sw, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, 0,
        )

    # --- the run loop -------------------------------------------------------------------
    def run(self, should_stop: Callable[[], bool], max_frames: int | None = None) -> None:
        """Fly until ``should_stop()`` is true (checked between frames and packets).

        Parameters
        ----------
        should_stop : callable
            Polled often; True ends the run (logs are closed by :meth:`close`).
        max_frames : int, optional
            Stop after this many control frames.
        """
        wall_frame_s = self.vehicle.frame_dt_s / self.options.speed
        min_input_s = MIN_INPUT_SHARE * wall_frame_s
        next_frame = time.monotonic()
        next_heartbeat = next_frame
        next_pump = next_frame
        input_until = next_frame
        self._report_events()
        filenos = self.radio.filenos()
        while not should_stop():
            now = time.monotonic()
            if now >= next_heartbeat:
                self.heartbeat()
                next_heartbeat += 1.0
                if next_heartbeat <= now:
                    next_heartbeat = now + 1.0
            if self._restart_clock:  # a reload: give ground stations one frame to react
                self._restart_clock = False
                next_frame = time.monotonic() + wall_frame_s
            released = self.frame_released()
            if released and now >= next_frame:
                self.frame(now)
                done = time.monotonic()
                spent = done - now
                self._load_permille = round(
                    0.9 * self._load_permille + 100.0 * spent / wall_frame_s
                )
                next_frame += wall_frame_s
                if now - next_frame > _MAX_LAG_S:
                    self.counters.overruns += 1
                    next_frame = now
                input_until = done + min_input_s
                if max_frames is not None and self.counters.frames >= max_frames:
                    break
            if now >= next_pump:
                self.params.pump()
                next_pump = now + _PARAM_PUMP_S
            frame_at = next_frame if self.frame_released() else now + _IDLE_WAIT_S
            drained = self._receive(max(frame_at, input_until))
            if drained:
                # a packet just handled may have released the next frame (lockstep)
                wake = min(next_frame if self.frame_released() else frame_at, next_heartbeat)
                if self.params.pending:
                    wake = min(wake, next_pump)
                wait = wake - time.monotonic()
                if wait > 0:
                    try:
                        select.select(filenos, [], [], wait)
                    except InterruptedError:
                        continue

    def frame_released(self) -> bool:
        """Whether the next frame may fly (always, unless in lockstep)."""
        return not self.options.lockstep or self.vehicle.frame_index <= self.released_frame

    def release_frames(self, frame_index: int) -> None:
        """Lockstep: allow the current loop's frames up to ``frame_index`` to fly.

        Parameters
        ----------
        frame_index : int
            Index on the card clock (0 = the first frame after a load or reset).
        """
        self.released_frame = max(self.released_frame, frame_index)

    def frame(self, now: float | None = None) -> None:
        """One control frame: manual-control timeout, step, record, events, telemetry.

        Telemetry due at the frame's start time describes that instant (the vehicle's
        snapshot of the frame); a frame in which the vehicle started over sends none.

        Parameters
        ----------
        now : float, optional
            Wall-clock ``time.monotonic()`` of the frame (default: now).
        """
        if now is None:
            now = time.monotonic()
        self._check_manual_timeout(now)
        loads_before = self.vehicle.loads
        sample_us = self.vehicle.boot_us
        try:
            self.vehicle.step()
        except Exception as exc:  # the loop itself failed: report and start over
            self.statustext(f"crash: {type(exc).__name__}: {exc}", M.MAV_SEVERITY_CRITICAL)
            self._reload_after_failure()
            return
        self.counters.frames += 1
        reloaded = self.vehicle.loads != loads_before
        if reloaded:  # the vehicle started over by itself
            self._loaded(self._load_args[0], self._load_args[1], False)
        elif self._recorder is not None and self.vehicle.rows_recorded > self._rows_seen:
            self._rows_seen = self.vehicle.rows_recorded
            row = self.vehicle.row()[: len(TELEMETRY_COLUMNS)]
            self._recorder.append(*row, sample_us * 1e-6, float(self._load_count))
            if now - self._last_flush_wall > _TELEMETRY_FLUSH_S:
                self._flush_in_flight()
        self._report_events()
        due = self.scheduler.due(sample_us)
        if due and not reloaded:
            self._emit(due)
        if self.counters.frames % ANNOUNCE_EVERY_FRAMES == 0:
            self.params.announce_changes()

    def _emit(self, msg_ids: list[int]) -> None:
        snap = self.vehicle.snapshot()
        stats = self.radio.stats()
        health = telemetry.LinkHealth(
            dropped=stats.dropped + self.counters.handler_errors,
            refused=stats.refused,
            received=stats.received,
            load_permille=self._load_permille,
            gyro_healthy=self.vehicle.gyros_healthy(),
            overruns=self.counters.overruns,
        )
        for msg_id in msg_ids:
            for msg in telemetry.build(msg_id, self.mav, snap, health):
                self.send(msg)

    def _report_events(self) -> None:
        for text in self.vehicle.take_events():
            self.statustext(text)

    def _manual_clock(self, now: float) -> float:
        """Clock of the manual-control timeout: wall-clock, simulated time in lockstep."""
        return self.vehicle.boot_us * 1e-6 if self.options.lockstep else now

    def _check_manual_timeout(self, now: float) -> None:
        if self._last_manual is None:
            return
        if self._manual_clock(now) - self._last_manual > self.settings["MAN_TIMEOUT_S"]:
            self._last_manual = None
            self.vehicle.set_sticks(0.0, 0.0, 0.0)
            self.statustext("manual control timeout: sticks neutral", M.MAV_SEVERITY_NOTICE)

    # --- receiving ----------------------------------------------------------------------
    def _receive(self, deadline: float) -> bool:
        """Handle incoming packets until nothing is due or ``deadline`` passes.

        A new input round (every peer's budget again) starts with every control frame,
        and every frame's worth of wall-clock time while no frame flies (lockstep holds).
        """
        now = time.monotonic()
        frames, since = self._round
        wall_frame_s = self.vehicle.frame_dt_s / self.options.speed
        if self.counters.frames != frames or now - since >= wall_frame_s:
            self.radio.new_round()
            self._round = (self.counters.frames, now)
            self._report_overflow()
        drained = self.radio.receive_until(deadline, self._handle)
        for link in self.radio.links:
            if link.new_peer:  # answer a new ground station at once
                link.new_peer = False
                self.heartbeat()
        refused = self.radio.stats().refused
        if refused > self._refused_reported:
            if self._notice("refused", f"refused {refused} unsigned or badly signed packets"):
                self._refused_reported = refused
        return drained

    def _report_overflow(self) -> None:
        """A warning naming each peer whose queue dropped datagrams since the last one."""
        grown = {addr: stats.overflow for addr, stats in self.radio.peer_stats().items()
                 if stats.overflow > self._overflow_reported.get(addr, 0)}
        if not grown:
            return
        text = "; ".join(f"peer {addr}: {n} dropped (flood)" for addr, n in sorted(grown.items()))
        if self._notice("overflow", text):
            self._overflow_reported.update(grown)

    def peer_lines(self) -> list[str]:
        """One status line per peer heard from (datagrams, messages, dropped)."""
        return [stats.describe(addr) for addr, stats in sorted(self.radio.peer_stats().items())]

    def _handle(self, link: UdpLink, msg: mavlink2.MAVLink_message) -> None:
        try:
            self._dispatch(link, msg)
        except Exception as exc:  # a well-formed message no handler could digest
            self.counters.handler_errors += 1
            self._notice("handler", f"dropped {msg.get_type()}: {type(exc).__name__}")

    def _notice(self, key: str, text: str) -> bool:
        """A warning STATUSTEXT, at most one per key every few seconds; True if sent."""
        now = time.monotonic()
        if now - self.counters.notices.get(key, -math.inf) < _REFUSAL_NOTICE_S:
            return False
        self.counters.notices[key] = now
        self.statustext(text, M.MAV_SEVERITY_WARNING)
        return True

    def _for_us(self, msg: mavlink2.MAVLink_message) -> bool:
        system = getattr(msg, "target_system", 0)
        component = getattr(msg, "target_component", 0)
        return system in (0, SYSTEM_ID) and component in (0, COMPONENT_ID)

    def _dispatch(self, link: UdpLink, msg: mavlink2.MAVLink_message) -> None:  # noqa: ARG002
        kind = msg.get_type()
        if kind in ("PARAM_REQUEST_LIST", "PARAM_REQUEST_READ", "PARAM_SET"):
            if self._for_us(msg):
                self.params.handle(msg)
        elif kind in ("COMMAND_LONG", "COMMAND_INT"):
            if self._for_us(msg):
                self._command(msg)
        elif kind == "MANUAL_CONTROL":
            if msg.target in (0, SYSTEM_ID):
                self._manual(msg)
        elif kind == "SET_MODE":
            if msg.target_system in (0, SYSTEM_ID):
                self._set_mode_message(msg)
        elif kind == "REQUEST_DATA_STREAM":
            if self._for_us(msg):
                self._data_stream(msg)
        elif kind == "TIMESYNC":
            if msg.tc1 == 0:
                self.send(self.mav.timesync_encode(time.monotonic_ns(), msg.ts1))
        elif kind == "SYSTEM_TIME":
            self.send(telemetry.system_time(self.mav, self.vehicle.boot_us))
        elif kind == "FILE_TRANSFER_PROTOCOL":
            if msg.target_system in (0, SYSTEM_ID) and msg.target_component in (0, COMPONENT_ID):
                reply = ftp.reply_payload(msg.payload)
                if reply is not None:
                    self.send(self.mav.file_transfer_protocol_encode(
                        0, msg.get_srcSystem(), msg.get_srcComponent(), reply))
                if ftp.asks_for_parameters(msg.payload):
                    self.params.request_list()
        elif kind.startswith("MISSION_"):
            if self._for_us(msg):
                self._mission(msg)

    def _mission(self, msg: mavlink2.MAVLink_message) -> None:
        """The mission protocol of a vehicle that stores no mission (see the docstring)."""
        kind = msg.get_type()
        system, component = msg.get_srcSystem(), msg.get_srcComponent()
        mission_type = getattr(msg, "mission_type", M.MAV_MISSION_TYPE_MISSION)
        if kind == "MISSION_REQUEST_LIST":
            self.send(self.mav.mission_count_encode(system, component, 0, mission_type))
            return
        if kind in ("MISSION_REQUEST_INT", "MISSION_REQUEST"):
            result = M.MAV_MISSION_INVALID_SEQUENCE
        elif kind == "MISSION_COUNT":
            result = M.MAV_MISSION_ACCEPTED if msg.count == 0 else M.MAV_MISSION_NO_SPACE
        elif kind == "MISSION_CLEAR_ALL":
            result = M.MAV_MISSION_ACCEPTED
        elif kind in ("MISSION_ITEM_INT", "MISSION_ITEM"):
            result = M.MAV_MISSION_NO_SPACE
        else:  # MISSION_ACK, MISSION_SET_CURRENT, ...: nothing to answer
            return
        self.send(self.mav.mission_ack_encode(system, component, result, mission_type))

    def _command(self, msg: mavlink2.MAVLink_message) -> None:
        self._after_ack = []
        try:
            result = commands.execute(self, int(msg.command), commands.command_params(msg))
        except Exception as exc:
            self.statustext(f"command {msg.command} failed: {type(exc).__name__}: {exc}",
                            M.MAV_SEVERITY_ERROR)
            result, self._after_ack = commands.FAILED, []
        self.send(self.mav.command_ack_encode(
            msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()))
        actions, self._after_ack = self._after_ack, []
        for action in actions:
            action()
        self._report_events()
        if msg.command != commands.CMD_LOCKSTEP:
            self.params.announce_changes()

    def _set_mode_message(self, msg: mavlink2.MAVLink_message) -> None:
        """SET_MODE: as MAV_CMD_DO_SET_MODE, acknowledged with that command's COMMAND_ACK."""
        mode = modes.requested(int(msg.custom_mode))
        result = commands.DENIED if mode is None else self.set_mode(mode)
        self.send(self.mav.command_ack_encode(
            M.MAV_CMD_DO_SET_MODE, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()))
        self._report_events()
        self.params.announce_changes()

    def set_mode(self, mode: str) -> int:
        """Switch to piloted flight or to flying the current card; a MAV_RESULT.

        Parameters
        ----------
        mode : str
            :data:`.modes.PILOTED` (stops a card being flown) or :data:`.modes.CARD` (flies
            the card loaded last, from its trim).

        Returns
        -------
        int
            ACCEPTED (also when the vehicle is in that mode already), or the result of
            loading the card.
        """
        flying = self.vehicle.mode == "card"
        if mode == modes.PILOTED:
            return self.stop_card() if flying else commands.ACCEPTED
        if flying:
            return commands.ACCEPTED
        return self.load_card(self._load_args[0], timeline=True, fly_card=True)

    def _manual(self, msg: mavlink2.MAVLink_message) -> None:
        def axis(raw: int) -> float:
            return 0.0 if raw == _INT16_MAX else max(-1000, min(1000, raw)) / 1000.0

        self.vehicle.set_sticks(axis(msg.y), -axis(msg.x), axis(msg.r))
        self._last_manual = self._manual_clock(time.monotonic())

    def _data_stream(self, msg: mavlink2.MAVLink_message) -> None:
        ids = telemetry.DATA_STREAM_GROUPS.get(int(msg.req_stream_id))
        if ids is None:
            return
        rate = float(msg.req_message_rate)
        now = self.vehicle.boot_us
        for msg_id in ids:
            if msg.start_stop == 0 or rate <= 0.0:
                self.scheduler.set_interval(msg_id, None, now)
            else:
                self.scheduler.set_interval(msg_id, round(1e6 / rate), now)

    # --- cards --------------------------------------------------------------------------
    def card_by_number(self, number: int) -> Card | None:
        """Card 0 (the serve card with CARD_* initial conditions) or shipped card k.

        Parameters
        ----------
        number : int
            0 for the serve card at the ``CARD_ALT_FT``, ``CARD_MACH`` and ``CARD_HDG_DEG``
            parameters, k >= 1 for the k-th shipped card (sorted by name).

        Returns
        -------
        Card or None
            The card; None when there is no shipped card ``number``.

        Raises
        ------
        CardError
            When the card or the initial conditions do not validate.
        """
        if number == 0:
            s = self.settings
            return apply_overrides(self.vehicle.serve_card, {
                "initial.alt_ft": s["CARD_ALT_FT"],
                "initial.mach": s["CARD_MACH"],
                "initial.heading_deg": s["CARD_HDG_DEG"] % 360.0,
            })
        cards = list(shipped_cards().values())
        if not 1 <= number <= len(cards):
            return None

        return load_card(cards[number - 1])

    def load_card(self, number: int, *, timeline: bool, fly_card: bool) -> int:
        """Load (and maybe fly) a card by number; a card being flown is stopped first.

        Parameters
        ----------
        number : int
            Card number, as for :meth:`card_by_number`.
        timeline : bool
            Piloted only: keep the card's faults, gyro faults and disturbances.
        fly_card : bool
            Fly the card's own inputs and timeline.

        Returns
        -------
        int
            MAV_RESULT: ACCEPTED, DENIED when there is no such card, FAILED when it does not
            load (the reason goes out as a STATUSTEXT).
        """
        try:
            card = self.card_by_number(number)
        except Exception as exc:
            self.statustext(f"card {number} not loaded: {exc}", M.MAV_SEVERITY_ERROR)
            return commands.FAILED
        if card is None:
            return commands.DENIED
        if self.vehicle.mode == "card":
            self.vehicle.finish_card(stopped=True)
            self._report_events()
        try:
            self.vehicle.load(card, timeline=timeline, fly_card=fly_card)
        except SimulationError as exc:  # e.g. no trim at CARD_ALT_FT / CARD_MACH: keep flying
            self.statustext(f"card {number} not loaded: {exc}", M.MAV_SEVERITY_ERROR)
            return commands.FAILED
        self._loaded(number, timeline, fly_card)
        return commands.ACCEPTED

    def _loaded(self, number: int, timeline: bool, fly_card: bool) -> None:
        self._load_args = (number, timeline, fly_card)
        self._load_count += 1
        self._rows_seen = 0
        self._restart_clock = True
        self._last_manual = None
        self.released_frame = -1
        if number != 0:
            ic = self.vehicle.card.initial
            self.settings.update(
                CARD_ALT_FT=ic.alt_ft, CARD_MACH=ic.mach, CARD_HDG_DEG=ic.heading_deg
            )
        self._report_events()
        self.params.announce_changes()

    def stop_card(self) -> int:
        """End the card being flown and reload it piloted; a MAV_RESULT."""
        if self.vehicle.mode != "card":
            return commands.DENIED
        self.vehicle.finish_card(stopped=True)
        self._report_events()
        number = self._load_args[0]
        self.vehicle.load(self.vehicle.card, timeline=False, fly_card=False)
        self._loaded(number, False, False)
        return commands.ACCEPTED

    def reset(self) -> int:
        """Reload the current card as it was loaded; a MAV_RESULT."""
        number, timeline, fly_card = self._load_args
        if self.vehicle.mode == "card":
            self.vehicle.finish_card(stopped=True)
            self._report_events()
        self.vehicle.load(self.vehicle.card, timeline=timeline, fly_card=fly_card,
                          parameters=self.vehicle.ground_parameters())
        self._loaded(number, timeline, fly_card)
        return commands.ACCEPTED

    def _reload_after_failure(self) -> None:
        """Start over piloted at the current card's trim; failing that, at the serve card's."""
        number, timeline, _fly = self._load_args
        try:
            self.vehicle.load(self.vehicle.card, timeline=timeline, fly_card=False,
                              parameters=self.vehicle.ground_parameters())
        except Exception as exc:
            self.statustext(f"reload failed ({type(exc).__name__}: {exc}); back to card 0",
                            M.MAV_SEVERITY_CRITICAL)
            number, timeline = 0, False
            self.vehicle.load(self.vehicle.serve_card, timeline=False, fly_card=False)
        self._loaded(number, timeline, False)

    # --- logs ---------------------------------------------------------------------------
    def flush_telemetry(self) -> Path | None:
        """Write ``telemetry.parquet`` with every frame so far (None without a folder)."""
        self._last_flush_wall = time.monotonic()
        if self._recorder is None or self.options.telemetry_dir is None:
            return None
        if self.radio.tlog is not None:
            self.radio.tlog.flush()
        return write_telemetry(self.options.telemetry_dir / TELEMETRY_FILE,
                               self._recorder.arrays())

    def _flush_in_flight(self) -> None:
        """Periodic telemetry write: a failure is reported, the rows are kept for the next
        try and the flight goes on."""
        try:
            self.flush_telemetry()
        except OSError as exc:
            self._notice("telemetry", f"{TELEMETRY_FILE} not written: {exc}")

    def close(self) -> None:
        """Write the telemetry file and close links and the tlog (idempotent).

        Raises
        ------
        OSError
            When the telemetry file cannot be written (links and tlog are closed anyway).
        """
        if self._closed:
            return
        self._closed = True
        try:
            self.flush_telemetry()
        finally:
            self.radio.close()


def _severity(text: str) -> int:
    lowered = text.lower()
    if lowered.startswith(("abort", "crash")) or "aborted" in lowered:
        return M.MAV_SEVERITY_CRITICAL
    if ": fail" in lowered:
        return M.MAV_SEVERITY_WARNING
    if lowered.startswith("fault"):
        return M.MAV_SEVERITY_NOTICE
    return M.MAV_SEVERITY_INFO
