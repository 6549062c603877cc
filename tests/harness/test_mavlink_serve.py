"""``harness serve`` on real UDP loopback with the real closed loop (JSBSim + controller).

One serve process is shared by the tests of this module (module fixture); tests that change
the aircraft put it back (faults cleared, card reset). Ports are chosen free at run time.

No assertion depends on how fast the machine is: the tests wait for events (a message, a
STATUSTEXT) with generous deadlines and measure durations in the vehicle's simulated time
(``time_boot_ms``, ``time_usec``), never by counting what arrives in so many wall-clock
seconds.
"""

from __future__ import annotations

import math
import struct
import time

import pytest
from pymavlink.dialects.v20 import common as M

from harness.mavlink import commands, modes
from harness.mavlink.ground import INT32, REAL32, GroundStation
from harness.mavlink.params import decode_value
from harness.mavlink.telemetry import join_telem_rows

# pytest-xdist's --dist loadgroup: this module's tests on one worker, its module fixture made once
pytestmark = [pytest.mark.filterwarnings("ignore::DeprecationWarning"),
              pytest.mark.xdist_group("test_mavlink_serve")]


@pytest.fixture(scope="module")
def serve(serve_process):
    with serve_process() as proc:
        yield proc
        assert proc.alive(), f"serve died: {proc.stderr}"
        assert proc.stop() == 0, proc.stderr


class Recorder:
    """Keeps every message a ground station receives."""

    def __init__(self) -> None:
        self.msgs: list = []

    def __call__(self, msg) -> None:
        self.msgs.append((time.monotonic(), msg))

    def of(self, kind: str, since: float = 0.0) -> list:
        return [m for t, m in self.msgs if m.get_type() == kind and t >= since]

    def texts(self, since: float = 0.0) -> list[str]:
        return [m.text for m in self.of("STATUSTEXT", since)]


@pytest.fixture()
def gcs(serve):
    rec = Recorder()
    station = GroundStation(serve.url, on_message=rec)
    station.rec = rec
    station.wait_heartbeat(10.0)
    yield station
    station.close()


#: Longest wait for an event, s: generous, so a loaded machine only makes a test slower.
DEADLINE_S = 60.0


def until(gs: GroundStation, condition, each=None, deadline_s: float = DEADLINE_S):
    """Poll until ``condition()`` is truthy (its value is returned); ``each()`` every poll."""
    end = time.monotonic() + deadline_s
    while True:
        if each is not None:
            each()
        gs.poll(0.02)
        value = condition()
        if value:
            return value
        assert time.monotonic() < end, f"no event within {deadline_s} s"


def boot_ms(rec: Recorder, kind: str = "ATTITUDE", since: float = 0.0) -> int:
    """Simulated time of the vehicle's latest message of a kind, ms (-1 before any)."""
    msgs = rec.of(kind, since)
    return msgs[-1].time_boot_ms if msgs else -1


def seen_or_wait(gs: GroundStation, predicate, since: float, timeout_s: float = DEADLINE_S):
    """The first message since ``since`` that satisfies ``predicate``, waiting if none has
    come yet (a poll that returned an answer may already have taken what followed it)."""
    for t, msg in gs.rec.msgs:
        if t >= since and predicate(msg):
            return msg
    return gs.wait(predicate, timeout_s)


def telem_rows(rec: Recorder, since: float = 0.0) -> list[dict[str, float]]:
    return join_telem_rows(rec.of("DEBUG_FLOAT_ARRAY", since))


# --- identity and discovery ----------------------------------------------------------
def test_heartbeat_identifies_an_armed_active_fixed_wing(gcs):
    hb = gcs.wait_type("HEARTBEAT")
    assert hb.get_srcSystem() == 1 and hb.get_srcComponent() == 1
    assert hb.type == M.MAV_TYPE_FIXED_WING
    assert hb.autopilot == M.MAV_AUTOPILOT_GENERIC
    assert hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
    assert hb.system_status == M.MAV_STATE_ACTIVE
    assert hb.get_msgbuf()[0] == 0xFD, "MAVLink 2 framing"


def test_autopilot_version_has_honest_capabilities(gcs):
    av = gcs.request_message(M.MAVLINK_MSG_ID_AUTOPILOT_VERSION, "AUTOPILOT_VERSION")
    caps = av.capabilities
    assert caps & M.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    assert caps & M.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE  # integers as their bytes
    assert caps & M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    assert caps & M.MAV_PROTOCOL_CAPABILITY_MISSION_INT          # an empty mission
    for unsupported in (M.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST,
                        M.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT,
                        M.MAV_PROTOCOL_CAPABILITY_FTP,
                        M.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET,
                        M.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE):
        assert not caps & unsupported
    # the older request answers too
    since = time.monotonic()
    assert gcs.command(M.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, 1) == M.MAV_RESULT_ACCEPTED
    until(gcs, lambda: gcs.rec.of("AUTOPILOT_VERSION", since))


@pytest.mark.parametrize("mission_type", [M.MAV_MISSION_TYPE_MISSION, M.MAV_MISSION_TYPE_FENCE,
                                          M.MAV_MISSION_TYPE_RALLY])
def test_mission_fence_and_rally_lists_are_empty(gcs, mission_type):
    def ask() -> None:
        gcs.send(gcs.mav.mission_request_list_encode(1, 1, mission_type))

    msg = gcs.wait(lambda m: m.get_type() == "MISSION_COUNT", DEADLINE_S, resend=ask)
    assert msg.count == 0 and msg.mission_type == mission_type
    assert msg.target_system == 255


def test_timesync_and_system_time_are_answered(gcs):
    ts1 = 123456789

    def ask() -> None:
        gcs.send(gcs.mav.timesync_encode(0, ts1))

    msg = gcs.wait(lambda m: m.get_type() == "TIMESYNC" and m.ts1 == ts1, DEADLINE_S, resend=ask)
    assert msg.tc1 > 0
    since = time.monotonic()
    before_s = time.time()
    gcs.send(gcs.mav.system_time_encode(int(before_s * 1e6), 0))
    reply = until(gcs, lambda: gcs.rec.of("SYSTEM_TIME", since))[-1]
    after_s = time.time()
    # the vehicle's clock, read between our request and its answer (1 ms for rounding)
    assert before_s - 1e-3 <= reply.time_unix_usec / 1e6 <= after_s + 1e-3


# --- commands ----------------------------------------------------------------------
def test_every_command_gets_an_ack(gcs):
    assert gcs.command(40000) == M.MAV_RESULT_UNSUPPORTED      # unknown
    assert gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1) == M.MAV_RESULT_ACCEPTED
    assert gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 0) == M.MAV_RESULT_DENIED
    assert gcs.command(M.MAV_CMD_REQUEST_MESSAGE, 9999) == M.MAV_RESULT_UNSUPPORTED
    assert gcs.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, 9999, 1000) == M.MAV_RESULT_UNSUPPORTED
    # COMMAND_INT is acknowledged as well
    def send_int() -> None:
        gcs.send(gcs.mav.command_int_encode(1, 1, 0, 41000, 0, 0, 0, 0, 0, 0, 0, 0, 0))

    ack = gcs.wait(lambda m: m.get_type() == "COMMAND_ACK" and m.command == 41000, DEADLINE_S,
                   resend=send_int)
    assert ack.result == M.MAV_RESULT_UNSUPPORTED


@pytest.mark.parametrize(("unit", "kind", "instance", "result"), [
    (M.FAILURE_UNIT_SYSTEM_SERVO, M.FAILURE_TYPE_SLOW, 1, M.MAV_RESULT_UNSUPPORTED),
    (M.FAILURE_UNIT_SYSTEM_SERVO, M.FAILURE_TYPE_DELAYED, 1, M.MAV_RESULT_UNSUPPORTED),
    (M.FAILURE_UNIT_SYSTEM_SERVO, M.FAILURE_TYPE_STUCK, 9, M.MAV_RESULT_DENIED),
    (M.FAILURE_UNIT_SENSOR_GYRO, M.FAILURE_TYPE_SLOW, 1, M.MAV_RESULT_UNSUPPORTED),
    (M.FAILURE_UNIT_SENSOR_GYRO, M.FAILURE_TYPE_OFF, 4, M.MAV_RESULT_DENIED),
    (M.FAILURE_UNIT_SENSOR_GPS, M.FAILURE_TYPE_OFF, 0, M.MAV_RESULT_UNSUPPORTED),
    (M.FAILURE_UNIT_SYSTEM_MOTOR, M.FAILURE_TYPE_OK, 0, M.MAV_RESULT_UNSUPPORTED),
])
def test_meaningless_failures_are_refused(gcs, unit, kind, instance, result):
    assert gcs.command(M.MAV_CMD_INJECT_FAILURE, unit, kind, instance) == result


def _drive(gcs, lateral: float, rows_since: float, sim_s: float) -> list[dict[str, float]]:
    """Send MANUAL_CONTROL until the telemetry rows received since ``rows_since`` span
    ``sim_s`` of simulated time; those rows."""
    def spanned():
        rows = telem_rows(gcs.rec, rows_since)
        return rows if rows and rows[-1]["time_s"] - rows[0]["time_s"] >= sim_s else None

    return until(gcs, spanned, each=lambda: gcs.manual_control(lateral, 0.0, 0.0))


def test_stuck_servo_holds_within_one_frame_and_ok_clears(gcs):
    assert gcs.set_message_rate(M.MAVLINK_MSG_ID_DEBUG_FLOAT_ARRAY, 100) == M.MAV_RESULT_ACCEPTED
    try:
        # a steady roll command keeps the right stabilator moving
        rows = _drive(gcs, 0.3, time.monotonic(), 1.0)
        before = [r["stab_right_pos_rad"] for r in rows if r["time_s"] >= rows[-1]["time_s"] - 0.5]
        assert max(before) - min(before) > 1e-4, "the surface should be moving"
        gcs.manual_control(-0.3, 0.0, 0.0)
        result = gcs.command(M.MAV_CMD_INJECT_FAILURE, M.FAILURE_UNIT_SYSTEM_SERVO,
                             M.FAILURE_TYPE_STUCK, 4)
        acked = time.monotonic()
        assert result == M.MAV_RESULT_ACCEPTED
        after = _drive(gcs, -0.3, acked, 0.6)
        assert len(after) > 50
        # every frame after the ack (the fault was in the tree before the next frame) holds
        held = {r["stab_right_pos_rad"] for r in after}
        assert len(held) == 1, f"stab_right moved after STUCK: {sorted(held)[:5]}"
        cmds = [r["stab_right_cmd_rad"] for r in after]
        assert max(abs(c - next(iter(held))) for c in cmds) > 1e-4, "controller kept commanding"
        assert gcs.param_get("SIM_FAIL_SRV4") == (3.0, INT32)
        assert gcs.command(M.MAV_CMD_INJECT_FAILURE, M.FAILURE_UNIT_SYSTEM_SERVO,
                           M.FAILURE_TYPE_OK, 0) == M.MAV_RESULT_ACCEPTED
        cleared = time.monotonic()
        moving = {r["stab_right_pos_rad"] for r in _drive(gcs, 0.3, cleared, 0.6)}
        assert len(moving) > 10
        assert gcs.param_get("SIM_FAIL_SRV4") == (0.0, INT32)
        texts = until(gcs, lambda: [t for t in gcs.rec.texts() if "stab_right off" in t]
                      and gcs.rec.texts())
        assert any("stab_right on (stuck)" in t for t in texts)
    finally:
        gcs.set_message_rate(M.MAVLINK_MSG_ID_DEBUG_FLOAT_ARRAY, 0)
        gcs.command(commands.CMD_RESET)


def test_gyro_failure_reaches_the_rate_gyro(gcs):
    assert gcs.command(M.MAV_CMD_INJECT_FAILURE, M.FAILURE_UNIT_SENSOR_GYRO,
                       M.FAILURE_TYPE_OFF, 1) == M.MAV_RESULT_ACCEPTED
    try:
        since = time.monotonic()
        assert gcs.param_get("SIM_GYR_FAIL_P") == (1.0, INT32)
        until(gcs, lambda: len(gcs.rec.of("HIGHRES_IMU", since)) >= 3
              and gcs.rec.of("SYS_STATUS", since))
        imu = gcs.rec.of("HIGHRES_IMU", since)
        assert all(m.xgyro == 0.0 for m in imu)
        status = gcs.rec.of("SYS_STATUS", since)
        gyro_bit = M.MAV_SYS_STATUS_SENSOR_3D_GYRO
        assert status and not status[-1].onboard_control_sensors_health & gyro_bit
        assert gcs.command(M.MAV_CMD_INJECT_FAILURE, M.FAILURE_UNIT_SENSOR_GYRO,
                           M.FAILURE_TYPE_WRONG, 2, 3.0) == M.MAV_RESULT_ACCEPTED
        bias, kind = gcs.param_get("SIM_GYR_BIAS_Q")
        assert kind == REAL32 and bias == pytest.approx(3.0, abs=1e-4)
    finally:
        assert gcs.command(M.MAV_CMD_INJECT_FAILURE, M.FAILURE_UNIT_SENSOR_GYRO,
                           M.FAILURE_TYPE_OK, 0) == M.MAV_RESULT_ACCEPTED
    assert gcs.param_get("SIM_GYR_FAIL_P") == (0.0, INT32)
    assert gcs.param_get("SIM_GYR_BIAS_Q")[0] == 0.0


# --- parameters --------------------------------------------------------------------
def test_parameter_list_read_and_types(gcs):
    params = gcs.param_list()
    count = len(params)
    assert count > 60
    assert sorted(index for _v, _t, index in params.values()) == list(range(count))
    # each parameter travels typed as declared: whole-number ones INT32 (bytewise)
    assert {t for _v, t, _i in params.values()} == {REAL32, INT32}
    assert all(len(name) <= 16 for name in params)
    for n in range(1, 9):
        assert params[f"SIM_FAIL_SRV{n}"][:2] == (0.0, INT32)
        assert params[f"SIM_LOCK_SRV{n}"][1] == REAL32
    for name in ("SIM_DIST_ROLL", "SIM_DIST_PITCH", "SIM_DIST_YAW", "SIM_GYR_FAIL_R",
                 "CTL_MODE", "CTL_KP_ROLL", "RBF_GAMMA", "RBF_MAX_NODES", "MAN_TIMEOUT_S"):
        assert name in params
    assert params["CTL_MODE"] == (2.0, INT32, params["CTL_MODE"][2])  # di+sorbfn
    assert params["RBF_MAX_NODES"][:2] == (40.0, INT32)
    assert params["CTL_KP_ROLL"][1] == REAL32
    assert -5.0 < params["TRIM_ALPHA_DEG"][0] < 10.0                  # read-only trim
    # read by index gives the same parameter as the list
    index = params["RBF_SIGMA"][2]

    def ask() -> None:
        gcs.send(gcs.mav.param_request_read_encode(1, 1, b"", index))

    msg = gcs.wait(lambda m: m.get_type() == "PARAM_VALUE" and m.param_index == index, DEADLINE_S,
                   resend=ask)
    assert msg.param_id == "RBF_SIGMA" and msg.param_count == count


def test_parameter_set_is_echoed_and_bad_values_are_refused(gcs):
    try:
        assert gcs.param_set("SIM_DIST_ROLL", 1500.0) == 1500.0
        assert gcs.param_set("RBF_GAMMA", 0.05) == pytest.approx(0.05)
        since = time.monotonic()
        assert gcs.param_set("SIM_DIST_ROLL", 5e7) == 1500.0           # out of range
        assert gcs.param_set("SIM_FAIL_SRV2", 9, INT32) == 0.0         # no such mode
        assert gcs.param_set("SIM_LOE_SRV1", math.nan) == 0.0           # not a number
        assert gcs.param_set("RBF_GAMMA", -1.0) == pytest.approx(0.05)  # must be > 0
        assert gcs.param_set("RBF_MAX_NODES", 2.5, REAL32) == 40.0      # INT32 only
        refusals = until(gcs, lambda: len(r := [t for t in gcs.rec.texts(since)
                                                  if "refused" in t]) >= 5 and r)
        assert any("SIM_DIST_ROLL" in t and "outside" in t for t in refusals)
        gcs.send(gcs.mav.param_set_encode(1, 1, b"NO_SUCH_PARAM", 1.0, REAL32))
        until(gcs, lambda: any("NO_SUCH_PARAM" in t for t in gcs.rec.texts(since)))
        # a reset keeps what the ground station tuned and clears the faults; a load does not
        assert gcs.param_set("SIM_LOE_SRV2", 0.25) == 0.25
        assert gcs.command(commands.CMD_RESET) == M.MAV_RESULT_ACCEPTED
        assert gcs.param_get("RBF_GAMMA")[0] == pytest.approx(0.05)
        assert gcs.param_get("SIM_LOE_SRV2")[0] == 0.0
    finally:
        gcs.param_set("SIM_DIST_ROLL", 0.0)
        gcs.command(commands.CMD_LOAD_CARD, 0)
        assert gcs.command(commands.CMD_LOAD_CARD, 0) == M.MAV_RESULT_ACCEPTED
    assert gcs.param_get("RBF_GAMMA")[0] != pytest.approx(0.05)


def test_lock_parameters_hold_the_surface_and_respect_limits(gcs):
    try:
        assert gcs.param_set("SIM_LOCK_SRV4", -5.0) == -5.0
        assert gcs.param_set("SIM_FAIL_SRV4", 1, INT32) == 1.0
        since = time.monotonic()
        t0_us = until(gcs, lambda: gcs.rec.of("SERVO_OUTPUT_RAW", since))[0].time_usec
        # one simulated second after the lock the surface is there and stays (5 Hz servos)
        until(gcs, lambda: gcs.rec.of("SERVO_OUTPUT_RAW")[-1].time_usec > t0_us + 1_500_000)
        servo = [m for m in gcs.rec.of("SERVO_OUTPUT_RAW", since) if m.time_usec > t0_us + 1e6]
        assert servo and all(m.servo4_raw == 1450 for m in servo)   # 1500 + 10 us/deg * -5
        # a lock angle outside the stabilator's limits is refused while locked
        assert gcs.param_set("SIM_LOCK_SRV4", 40.0) == -5.0
        assert any("outside" in t for t in gcs.rec.texts(since))
    finally:
        gcs.param_set("SIM_FAIL_SRV4", 0, INT32)
        gcs.command(commands.CMD_RESET)


# --- telemetry ---------------------------------------------------------------------
@pytest.mark.slow  # a live session of several seconds
def test_default_telemetry_carries_every_message(gcs):
    kinds = ("SYS_STATUS", "ATTITUDE", "ATTITUDE_QUATERNION", "GLOBAL_POSITION_INT",
             "GPS_RAW_INT", "VFR_HUD", "HOME_POSITION", "HIGHRES_IMU", "SERVO_OUTPUT_RAW",
             "NAMED_VALUE_FLOAT", "NAMED_VALUE_INT", "SYSTEM_TIME")
    since = time.monotonic()
    # HOME_POSITION is the slowest stream: 0.2 Hz, once every 5 s of simulated time
    until(gcs, lambda: all(gcs.rec.of(kind, since) for kind in kinds))
    pos = gcs.rec.of("GLOBAL_POSITION_INT", since)[-1]
    assert pos.alt / 1000 / 0.3048 == pytest.approx(25000, abs=1500)
    hud = gcs.rec.of("VFR_HUD", since)[-1]
    assert 250 < hud.groundspeed < 320                  # Mach 0.9 at 25,000 ft ~ 280 m/s
    until(gcs, lambda: len({m.name for m in gcs.rec.of("NAMED_VALUE_FLOAT", since)}) >= 6)
    names = {m.name for m in gcs.rec.of("NAMED_VALUE_FLOAT", since)}
    assert {"p_err_dps", "q_err_dps", "r_err_dps", "p_net_dps2", "p_nodes", "r_nodes"} <= names
    att = gcs.rec.of("ATTITUDE", since)
    assert att[-1].time_boot_ms > att[0].time_boot_ms


def test_heartbeats_keep_coming_no_faster_than_1_hz(gcs):
    def beats(since: float) -> list:
        return [m for m in gcs.rec.of("HEARTBEAT", since) if m.get_srcSystem() == 1]

    since = time.monotonic()
    until(gcs, lambda: len(beats(since)) >= 3)
    elapsed_s = time.monotonic() - since
    # load can only delay a heartbeat: more than one a second would be a bug
    assert len(beats(since)) <= elapsed_s + 2


@pytest.mark.slow  # a live session of several seconds
def test_attitude_group_at_50_hz_drops_nothing(gcs):
    assert gcs.set_message_rate(M.MAVLINK_MSG_ID_ATTITUDE, 50) == M.MAV_RESULT_ACCEPTED
    gcs.send(gcs.mav.request_data_stream_encode(1, 1, M.MAV_DATA_STREAM_EXTRA1, 50, 1))
    try:
        # from one simulated second after the change, four simulated seconds of messages
        t0_ms = until(gcs, lambda: boot_ms(gcs.rec) >= 0 and boot_ms(gcs.rec)) + 1000
        t1_ms = t0_ms + 4000
        until(gcs, lambda: boot_ms(gcs.rec) > t1_ms + 200)

        def inside(m) -> bool:
            return m.get_srcSystem() == 1 and t0_ms <= getattr(m, "time_boot_ms", -1) < t1_ms

        att = [m for _t, m in gcs.rec.msgs if m.get_type() == "ATTITUDE" and inside(m)]
        quat = [m for _t, m in gcs.rec.msgs if m.get_type() == "ATTITUDE_QUATERNION"
                and inside(m)]
        assert len(att) == 200 and len(quat) == 200
        # simulated timestamps exactly 20 ms apart: none skipped
        steps = {b.time_boot_ms - a.time_boot_ms for a, b in zip(att, att[1:], strict=False)}
        assert steps == {20}, steps
        # and no packet from the vehicle was lost: sequence numbers are contiguous
        first = next(i for i, (_t, m) in enumerate(gcs.rec.msgs) if m is att[0])
        last = next(i for i, (_t, m) in enumerate(gcs.rec.msgs) if m is att[-1])
        seqs = [m.get_seq() for _t, m in gcs.rec.msgs[first:last + 1]
                if m.get_srcSystem() == 1]
        gaps = [(b - a) % 256 for a, b in zip(seqs, seqs[1:], strict=False)]
        assert set(gaps) == {1}
    finally:
        gcs.set_message_rate(M.MAVLINK_MSG_ID_ATTITUDE, 10)
        gcs.send(gcs.mav.request_data_stream_encode(1, 1, M.MAV_DATA_STREAM_EXTRA1, 10, 1))


def test_message_interval_can_be_read_and_turned_off(gcs):
    assert gcs.set_message_rate(M.MAVLINK_MSG_ID_VFR_HUD, 0) == M.MAV_RESULT_ACCEPTED
    try:
        since = time.monotonic()
        assert gcs.command(M.MAV_CMD_GET_MESSAGE_INTERVAL,
                           M.MAVLINK_MSG_ID_VFR_HUD) == M.MAV_RESULT_ACCEPTED
        reply = until(gcs, lambda: gcs.rec.of("MESSAGE_INTERVAL", since))
        assert reply[-1].interval_us == -1
        # what the vehicle sends after its reply: a simulated second of it, and no VFR_HUD
        index = next(i for i, (_t, m) in enumerate(gcs.rec.msgs) if m is reply[-1])
        t_ms = boot_ms(gcs.rec)
        until(gcs, lambda: boot_ms(gcs.rec) > t_ms + 1000)
        assert not [m for _t, m in gcs.rec.msgs[index:] if m.get_type() == "VFR_HUD"]
    finally:
        assert gcs.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_VFR_HUD,
                           0) == M.MAV_RESULT_ACCEPTED


# --- piloted input -----------------------------------------------------------------
def test_manual_control_drives_the_rate_command_and_times_out(gcs):
    def p_cmd(since: float) -> list[float]:
        return [m.value for m in gcs.rec.of("NAMED_VALUE_FLOAT", since) if m.name == "p_cmd_dps"]

    # a timeout far longer than the 20 ms between our sticks, so a loaded machine cannot trip it
    assert gcs.param_set("MAN_TIMEOUT_S", 2.0) == 2.0
    try:
        since = time.monotonic()
        until(gcs, lambda: len(p_cmd(since)) >= 3 and p_cmd(since)[-1] != 0.0,
              each=lambda: gcs.manual_control(0.1, 0.0, 0.0))  # 0.1 lateral * 100 deg/s
        assert p_cmd(since)[-1] == pytest.approx(10.0, abs=1e-3)
        stopped = time.monotonic()
        until(gcs, lambda: any("manual control timeout" in t for t in gcs.rec.texts(stopped)))
        timed_out = time.monotonic()
        until(gcs, lambda: len(p_cmd(timed_out)) >= 2)
        assert all(v == 0.0 for v in p_cmd(timed_out))
    finally:
        gcs.param_set("MAN_TIMEOUT_S", 0.5)
        gcs.command(commands.CMD_RESET)


# --- cards -------------------------------------------------------------------------
def test_card_commands_load_stop_and_reset(gcs):
    from harness.cards import shipped_cards

    names = list(shipped_cards())
    number = names.index("nominal") + 1
    since = time.monotonic()
    assert gcs.command(commands.CMD_LOAD_CARD, number) == M.MAV_RESULT_ACCEPTED
    until(gcs, lambda: any(t.startswith("card nominal loaded") for t in gcs.rec.texts(since)))
    assert gcs.command(commands.CMD_LOAD_CARD, len(names) + 5) == M.MAV_RESULT_DENIED
    assert gcs.command(commands.CMD_STOP_CARD) == M.MAV_RESULT_DENIED   # nothing flying
    assert gcs.command(commands.CMD_START_CARD, number) == M.MAV_RESULT_ACCEPTED
    hb = gcs.wait(lambda m: m.get_type() == "HEARTBEAT"
                  and m.custom_mode == modes.CUSTOM_MODE[modes.CARD], DEADLINE_S)
    assert hb.base_mode & M.MAV_MODE_FLAG_AUTO_ENABLED
    assert gcs.command(commands.CMD_STOP_CARD) == M.MAV_RESULT_ACCEPTED
    texts = until(gcs, lambda: any(t.startswith("card nominal end:") for t in gcs.rec.texts(since))
                  and gcs.rec.texts(since))
    assert any(t == "card nominal start" for t in texts)
    assert any(t.startswith("card nominal end: ABORTED (stopped") for t in texts)
    assert gcs.command(commands.CMD_LOAD_CARD, 0) == M.MAV_RESULT_ACCEPTED
    assert gcs.command(commands.CMD_RESET) == M.MAV_RESULT_ACCEPTED


def test_an_abort_is_reported_and_the_vehicle_starts_over(gcs):
    since = time.monotonic()
    try:
        assert gcs.param_set("CTL_KP_ROLL", 9.0) == 9.0       # a ground-set gain
        assert gcs.param_set("SIM_DIST_ROLL", 1e6) == 1e6     # far beyond roll authority
        texts = until(gcs, lambda: any(t.startswith("abort: reloading")
                                       for t in gcs.rec.texts(since)) and gcs.rec.texts(since))
        assert any(t.startswith("ABORTED: body rate") for t in texts), texts
        assert any(t.startswith("abort: reloading") for t in texts), texts
        # the reload cleared the disturbance, said so unasked, kept the gain, flies on trimmed
        def cleared(m) -> bool:
            return (m.get_type() == "PARAM_VALUE" and m.param_id == "SIM_DIST_ROLL"
                    and m.param_value == 0.0)

        seen_or_wait(gcs, cleared, since)    # the announcement follows the STATUSTEXT
        assert gcs.param_get("SIM_DIST_ROLL")[0] == 0.0
        assert gcs.param_get("CTL_KP_ROLL")[0] == 9.0
        after = time.monotonic()
        until(gcs, lambda: len(gcs.rec.of("ATTITUDE", after)) >= 10)   # a simulated second
        att = gcs.rec.of("ATTITUDE", after)
        assert all(abs(m.roll) < 0.05 for m in att)
    finally:
        gcs.param_set("SIM_DIST_ROLL", 0.0)
        gcs.command(commands.CMD_LOAD_CARD, 0)


# --- what ground stations do on connect -----------------------------------------------
def _msg_id(msg) -> int:
    """Message id from the MAVLink 2 header (pymavlink has no id for unknown messages)."""
    buf = msg.get_msgbuf()
    return buf[7] | buf[8] << 8 | buf[9] << 16 if buf[0] == 0xFD else buf[5]


def _raw_messages(port: int, packets: list[bytes], until, timeout_s: float = DEADLINE_S
                  ) -> list:
    """Send raw packets from a fresh socket; every message (unknown ids too) until ``until``."""
    import socket

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(0.2)
    parser = M.MAVLink(None, 0, 0)
    parser.robust_parsing = True
    got: list = []
    try:
        for packet in packets:
            sock.sendto(packet, ("127.0.0.1", port))
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not until(got):
            try:
                data = sock.recv(65535)
            except TimeoutError:
                continue
            got += [m for m in parser.parse_buffer(data) or []
                    if not isinstance(m, M.MAVLink_bad_data)]
    finally:
        sock.close()
    return got


def test_qgroundcontrol_connection_sequence_is_answered(gcs, serve):
    """QGroundControl's InitialConnectStateMachine, in its order: autopilot version,
    protocol version, component information, standard modes, parameters, missions."""
    from pymavlink.generator.mavcrc import x25crc

    av = gcs.request_message(M.MAVLINK_MSG_ID_AUTOPILOT_VERSION, "AUTOPILOT_VERSION")
    assert av.capabilities & M.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    assert av.flight_sw_version >> 24 == 0 and av.flight_sw_version & 0xFF == \
        M.FIRMWARE_VERSION_TYPE_DEV
    # PROTOCOL_VERSION (id 300, not in pymavlink's dialect): checked byte by byte, asked by
    # another ground station component so its acknowledgments do not answer ``gcs``
    mav = M.MAVLink(None, 255, 191)
    request = mav.command_long_encode(1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0, 300, 0, 0, 0, 0, 0, 0)
    msgs = _raw_messages(serve.port, [bytes(request.pack(mav))],
                         lambda got: any(_msg_id(m) == 300 for m in got))
    acks = [m for m in msgs if m.get_type() == "COMMAND_ACK"
            and m.command == M.MAV_CMD_REQUEST_MESSAGE and m.target_component == 191]
    assert acks and acks[0].result == M.MAV_RESULT_ACCEPTED
    packet = bytes(next(m for m in msgs if _msg_id(m) == 300).get_msgbuf())
    length = packet[1]
    assert packet[0] == 0xFD and struct.unpack("<HHH", (packet[10:10 + length]
                                                        + bytes(22))[:6]) == (200, 200, 200)
    crc = x25crc(packet[1:10 + length])
    crc.accumulate(bytes([217]))
    assert struct.unpack("<H", packet[10 + length:12 + length])[0] == crc.crc
    # the older command gets the same answer
    request = mav.command_long_encode(1, 1, M.MAV_CMD_REQUEST_PROTOCOL_VERSION, 0, 1, 0, 0, 0,
                                      0, 0, 0)
    assert any(_msg_id(m) == 300 for m in _raw_messages(
        serve.port, [bytes(request.pack(mav))], lambda got: any(_msg_id(m) == 300
                                                                for m in got)))
    # component metadata / information and available modes: not here, said at once
    for msg_id in (397, 395, 435):   # COMPONENT_METADATA, COMPONENT_INFORMATION, AVAILABLE_MODES
        assert gcs.command(M.MAV_CMD_REQUEST_MESSAGE, msg_id) == M.MAV_RESULT_UNSUPPORTED
    # parameters, then the mission (fence and rally are not advertised, asked anyway)
    params = gcs.param_list(timeout_s=5.0)
    assert len(params) == max(index for _v, _t, index in params.values()) + 1
    for mission_type in (M.MAV_MISSION_TYPE_MISSION, M.MAV_MISSION_TYPE_FENCE,
                         M.MAV_MISSION_TYPE_RALLY):
        count = gcs.wait(lambda m, t=mission_type: m.get_type() == "MISSION_COUNT"
                         and m.mission_type == t, DEADLINE_S,
                         resend=lambda t=mission_type: gcs.send(
                             gcs.mav.mission_request_list_encode(1, 1, t)))
        assert count.count == 0
        gcs.send(gcs.mav.mission_ack_encode(1, 1, M.MAV_MISSION_ACCEPTED, mission_type))
    home = gcs.request_message(M.MAVLINK_MSG_ID_HOME_POSITION, "HOME_POSITION")
    assert home.altitude / 1000 / 0.3048 == pytest.approx(25000, abs=1500)


def test_mavproxy_ftp_parameter_download_gets_an_immediate_nak(serve):
    """MAVProxy opens @PARAM/param.pck by MAVLink FTP before PARAM_REQUEST_LIST."""
    from harness.mavlink import ftp

    mav = M.MAVLink(None, 255, 230)
    name = b"@PARAM/param.pck?withdefaults=1"
    payload = struct.pack("<HBBBBBBI", 0, 0, ftp.OP_OPEN_FILE_RO, len(name), 0, 0, 0, 0) + name
    request = mav.file_transfer_protocol_encode(0, 1, 1, list(payload) + [0] * (251 - len(payload)))
    msgs = _raw_messages(serve.port, [bytes(request.pack(mav))],
                         lambda got: any(m.get_type() == "FILE_TRANSFER_PROTOCOL" for m in got))
    reply = next(m for m in msgs if m.get_type() == "FILE_TRANSFER_PROTOCOL")
    # immediate: the answer to the request, before any parameter (MAVProxy waits otherwise)
    first = next(m for m in msgs if m.get_type() in ("FILE_TRANSFER_PROTOCOL", "PARAM_VALUE"))
    assert first is reply
    assert (reply.target_system, reply.target_component) == (255, 230)
    seq, _session, opcode, size, req_opcode = struct.unpack("<HBBBB", bytes(reply.payload[:6]))
    assert (seq, opcode, size, req_opcode, reply.payload[12]) == (
        1, ftp.OP_NAK, 1, ftp.OP_OPEN_FILE_RO, ftp.ERR_FILE_NOT_FOUND)
    # and the parameters come anyway, by the parameter protocol, unasked
    def every_parameter(got: list) -> bool:
        values = [m for m in got if m.get_type() == "PARAM_VALUE"]
        return bool(values) and len({m.param_index for m in values}) == values[0].param_count

    assert every_parameter(_raw_messages(serve.port, [bytes(request.pack(mav))],
                                         every_parameter))


@pytest.mark.slow  # a live session of several seconds
def test_flight_modes_are_set_as_mavproxy_and_px4_clients_send_them(gcs):
    def heartbeat_mode(mode: str) -> None:
        gcs.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 1
                 and m.custom_mode == modes.CUSTOM_MODE[mode], DEADLINE_S)

    try:
        heartbeat_mode(modes.PILOTED)
        base = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        # MAVProxy "mode AUTO" then "mode MANUAL" (ArduPlane numbers)
        assert gcs.command(M.MAV_CMD_DO_SET_MODE, base, 10) == M.MAV_RESULT_ACCEPTED
        heartbeat_mode(modes.CARD)
        assert gcs.command(M.MAV_CMD_DO_SET_MODE, base, 10) == M.MAV_RESULT_ACCEPTED  # already
        assert gcs.command(M.MAV_CMD_DO_SET_MODE, base, 0) == M.MAV_RESULT_ACCEPTED
        heartbeat_mode(modes.PILOTED)
        # a PX4-style client: main mode AUTO, sub mode MISSION
        assert gcs.command(M.MAV_CMD_DO_SET_MODE, base, 4, 4) == M.MAV_RESULT_ACCEPTED
        heartbeat_mode(modes.CARD)
        # the SET_MODE message, with the HEARTBEAT's own value, acknowledged as DO_SET_MODE
        ack = gcs.wait(lambda m: m.get_type() == "COMMAND_ACK"
                       and m.command == M.MAV_CMD_DO_SET_MODE, DEADLINE_S,
                       resend=lambda: gcs.send(gcs.mav.set_mode_encode(
                           1, base, modes.CUSTOM_MODE[modes.PILOTED])))
        assert ack.result == M.MAV_RESULT_ACCEPTED
        heartbeat_mode(modes.PILOTED)
        # modes this vehicle does not have
        for custom, sub in ((6, 0), (11, 0), (4, 3)):   # FBWB, RTL, PX4 AUTO.LOITER
            assert gcs.command(M.MAV_CMD_DO_SET_MODE, base, custom, sub) == M.MAV_RESULT_DENIED
        texts = gcs.rec.texts()
        assert any(t.endswith(" start") for t in texts)
        assert any("end: ABORTED (stopped" in t for t in texts)
    finally:
        gcs.command(M.MAV_CMD_DO_SET_MODE, M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 0)
        gcs.command(commands.CMD_LOAD_CARD, 0)


def test_missions_are_empty_and_uploads_are_refused(gcs):
    def ack_for(send) -> int:
        return gcs.wait(lambda m: m.get_type() == "MISSION_ACK" and m.get_srcSystem() == 1,
                        DEADLINE_S, resend=send).type

    assert ack_for(lambda: gcs.send(gcs.mav.mission_count_encode(1, 1, 2, 0))) == \
        M.MAV_MISSION_NO_SPACE
    assert ack_for(lambda: gcs.send(gcs.mav.mission_count_encode(1, 1, 0, 0))) == \
        M.MAV_MISSION_ACCEPTED
    assert ack_for(lambda: gcs.send(gcs.mav.mission_request_int_encode(1, 1, 0, 0))) == \
        M.MAV_MISSION_INVALID_SEQUENCE
    assert ack_for(lambda: gcs.send(gcs.mav.mission_clear_all_encode(1, 1, 0))) == \
        M.MAV_MISSION_ACCEPTED


def test_a_mistyped_parameter_set_changes_nothing_and_says_so(gcs):
    """The issue's probe: a PARAM_SET typed INT32 carrying the bytes of 100000000 on the
    REAL32 gain CTL_KP_ROLL (2.3e-35 read as a float) is refused, and so is every set typed
    otherwise than declared, or C-cast where the encoding is bytewise."""
    def bytewise(value: int) -> float:
        return struct.unpack("<f", struct.pack("<i", value))[0]

    def echoes(name: str, since: float) -> list:
        return [m for m in gcs.rec.of("PARAM_VALUE", since) if m.param_id == name]

    kp = gcs.param_get("CTL_KP_ROLL")
    assert kp[1] == REAL32
    since = time.monotonic()
    gcs.send(gcs.mav.param_set_encode(1, 1, b"CTL_KP_ROLL", bytewise(100_000_000), INT32))
    echo = until(gcs, lambda: echoes("CTL_KP_ROLL", since))[0]
    assert (echo.param_value, echo.param_type) == (kp[0], REAL32)     # unchanged
    error = until(gcs, lambda: [m for m in gcs.rec.of("PARAM_ERROR", since)
                                if m.param_id == "CTL_KP_ROLL"])[0]
    assert error.error == 7                                           # TYPE_MISMATCH
    text = until(gcs, lambda: [t for t in gcs.rec.texts(since) if "CTL_KP_ROLL" in t])[0]
    assert "REAL32" in text and "refused" in text
    # the order MAVSDK needs: PARAM_ERROR, then the PARAM_VALUE in force
    order = [m.get_type() for _t, m in gcs.rec.msgs if _t >= since
             and m.get_type() in ("PARAM_ERROR", "PARAM_VALUE") and m.param_id == "CTL_KP_ROLL"]
    assert order[:2] == ["PARAM_ERROR", "PARAM_VALUE"]
    assert gcs.param_get("CTL_KP_ROLL") == kp
    try:
        gcs.send(gcs.mav.param_set_encode(1, 1, b"SIM_FAIL_SRV5", bytewise(3), INT32))
        echo = until(gcs, lambda: echoes("SIM_FAIL_SRV5", since))[0]
        assert echo.param_type == INT32 and struct.pack("<f", echo.param_value) == \
            struct.pack("<i", 3)                                       # bytewise both ways
        assert gcs.param_set("SIM_FAIL_SRV5", 0.0, REAL32) == 3.0      # a REAL32 set: refused
        assert gcs.param_set("RBF_MAX_NODES", 1e8, INT32) == 40.0      # out of range
        assert gcs.param_set("CTL_KP_ROLL", math.inf) == kp[0]         # not finite
        gcs.send(gcs.mav.param_set_encode(1, 1, b"RBF_MAX_NODES", 60.0, INT32))  # C-cast
        assert gcs.param_get("RBF_MAX_NODES") == (40.0, INT32)         # read bytewise: refused
        texts = until(gcs, lambda: len(t := [x for x in gcs.rec.texts(since)
                                             if "refused" in x]) >= 5 and t)
        assert any("SIM_FAIL_SRV5 is INT32" in t for t in texts)
        assert any("RBF_MAX_NODES" in t and "outside" in t for t in texts)
        errors = [(m.param_id, m.error) for m in gcs.rec.of("PARAM_ERROR", since)]
        assert ("SIM_FAIL_SRV5", 7) in errors
        assert ("RBF_MAX_NODES", M.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE) in errors
    finally:
        gcs.command(commands.CMD_LOAD_CARD, 0)


def test_refusals_of_unknown_and_read_only_parameters_say_why(gcs):
    def errors(since: float) -> list:
        return [(m.param_id, m.error) for m in gcs.rec.of("PARAM_ERROR", since)]

    since = time.monotonic()
    assert gcs.param_set("SIM_LOE_SRV1", 7.0) == 0.0                # out of range
    assert gcs.param_set("TRIM_STAB_DEG", 1.0) != 1.0               # read-only
    gcs.send(gcs.mav.param_set_encode(1, 1, b"NO_SUCH_PARAM", 1.0, REAL32))
    gcs.send(gcs.mav.param_request_read_encode(1, 1, b"NOR_THIS_ONE", -1))
    got = until(gcs, lambda: len(errors(since)) >= 4 and errors(since))
    assert ("SIM_LOE_SRV1", M.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE) in got
    assert ("TRIM_STAB_DEG", M.MAV_PARAM_ERROR_READ_ONLY) in got
    assert ("NO_SUCH_PARAM", M.MAV_PARAM_ERROR_DOES_NOT_EXIST) in got
    assert ("NOR_THIS_ONE", M.MAV_PARAM_ERROR_DOES_NOT_EXIST) in got
    assert all(m.target_system == 255 for m in gcs.rec.of("PARAM_ERROR", since))


def test_every_parameter_change_is_announced(gcs):
    since = time.monotonic()
    try:
        assert gcs.command(M.MAV_CMD_INJECT_FAILURE, M.FAILURE_UNIT_SYSTEM_SERVO,
                           M.FAILURE_TYPE_STUCK, 7) == M.MAV_RESULT_ACCEPTED
        announced = seen_or_wait(gcs, lambda m: m.get_type() == "PARAM_VALUE"
                                 and m.param_id == "SIM_FAIL_SRV7", since)
        assert decode_value(announced.param_type, announced.param_value) == 3.0  # unasked
        assert gcs.param_set("CTL_KP_ROLL", 4.5) == 4.5
        loaded = time.monotonic()
        assert gcs.command(commands.CMD_LOAD_CARD, 0) == M.MAV_RESULT_ACCEPTED  # card's again

        def announced_since_load() -> dict[str, float]:
            return {m.param_id: decode_value(m.param_type, m.param_value)
                    for m in gcs.rec.of("PARAM_VALUE", loaded)}

        values = until(gcs, lambda: {"CTL_KP_ROLL", "SIM_FAIL_SRV7"}
                       <= set(announced_since_load()) and announced_since_load())
        assert values["CTL_KP_ROLL"] != 4.5 and values["SIM_FAIL_SRV7"] == 0.0
    finally:
        gcs.command(M.MAV_CMD_INJECT_FAILURE, M.FAILURE_UNIT_SYSTEM_SERVO, M.FAILURE_TYPE_OK, 0)
    assert len([m for m in gcs.rec.of("PARAM_VALUE", since)]) < 20   # only what changed


def test_health_sensors_battery_and_landed_state_read_as_ground_stations_expect(gcs):
    from harness.mavlink.telemetry import SENSORS_PRESENT

    since = time.monotonic()
    until(gcs, lambda: all(gcs.rec.of(kind, since) for kind in (
        "SYS_STATUS", "EXTENDED_SYS_STATE", "HIGHRES_IMU", "ATTITUDE")))
    status = gcs.rec.of("SYS_STATUS", since)[-1]
    for bit in (M.MAV_SYS_STATUS_SENSOR_3D_GYRO, M.MAV_SYS_STATUS_SENSOR_3D_ACCEL,
                M.MAV_SYS_STATUS_SENSOR_3D_MAG, M.MAV_SYS_STATUS_SENSOR_GPS):
        assert status.onboard_control_sensors_present & bit
        assert status.onboard_control_sensors_health & bit
    assert status.onboard_control_sensors_present == SENSORS_PRESENT
    assert status.onboard_control_sensors_enabled == SENSORS_PRESENT
    # no fence, so no breach; no battery, as autopilots without a monitor say it
    assert not status.onboard_control_sensors_present & M.MAV_SYS_STATUS_GEOFENCE
    assert status.onboard_control_sensors_health & M.MAV_SYS_STATUS_GEOFENCE
    assert not status.onboard_control_sensors_present & M.MAV_SYS_STATUS_SENSOR_BATTERY
    assert (status.voltage_battery, status.current_battery, status.battery_remaining) == \
        (0, -1, -1)
    assert not gcs.rec.of("BATTERY_STATUS", since)
    ext = gcs.rec.of("EXTENDED_SYS_STATE", since)[-1]
    assert ext.landed_state == M.MAV_LANDED_STATE_IN_AIR
    # the magnetometer points where the aircraft points
    imu = gcs.rec.of("HIGHRES_IMU", since)[-1]
    att = min(gcs.rec.of("ATTITUDE", since),
              key=lambda m: abs(m.time_boot_ms * 1000 - imu.time_usec))
    assert -math.pi <= att.yaw <= math.pi                   # ATTITUDE's range
    heading_error = math.remainder(math.atan2(-imu.ymag, imu.xmag) - att.yaw, math.tau)
    assert math.degrees(heading_error) == pytest.approx(0.0, abs=0.5)
    assert imu.fields_updated & 0b111_000_000
    assert 300 < imu.abs_pressure < 400                      # hPa at 25,000 ft
    assert 200 < imu.diff_pressure < 300                     # impact pressure at Mach 0.9


def test_streams_agree_on_when_a_sample_was_taken(gcs):
    """ATTITUDE and HIGHRES_IMU stamped T describe the frame that started at T (the gyro
    reads the rate of one JSBSim step earlier), not the frame after it."""
    for msg_id in (M.MAVLINK_MSG_ID_ATTITUDE, M.MAVLINK_MSG_ID_HIGHRES_IMU):
        assert gcs.set_message_rate(msg_id, 100) == M.MAV_RESULT_ACCEPTED
    try:
        for name in ("SIM_GYR_NOISE_P", "SIM_GYR_BIAS_P"):
            assert gcs.param_set(name, 0.0) == 0.0
        since = time.monotonic()
        t0_ms = until(gcs, lambda: gcs.rec.of("ATTITUDE", since))[0].time_boot_ms
        # a roll one way for 0.7 s of simulated time, then the other way until 1.5 s
        until(gcs, lambda: boot_ms(gcs.rec) >= t0_ms + 700,
              each=lambda: gcs.manual_control(0.4, 0.0, 0.0))
        until(gcs, lambda: boot_ms(gcs.rec) >= t0_ms + 1500,
              each=lambda: gcs.manual_control(-0.4, 0.0, 0.0))
        att = {m.time_boot_ms: m.rollspeed for m in gcs.rec.of("ATTITUDE", since)}
        imu = {m.time_usec // 1000: m.xgyro for m in gcs.rec.of("HIGHRES_IMU", since)}
        same, next_frame = [], []
        for t, gyro in imu.items():
            if t in att and t + 10 in att and abs(att[t + 10] - att[t]) > 1e-4:
                same.append(abs(gyro - att[t]))
                next_frame.append(abs(gyro - att[t + 10]))
        assert len(same) > 50
        assert max(next_frame) > 0.0                          # not the next frame's rate
        assert sum(same) < 0.5 * sum(next_frame)              # a step behind its own frame
    finally:
        for msg_id in (M.MAVLINK_MSG_ID_ATTITUDE, M.MAVLINK_MSG_ID_HIGHRES_IMU):
            gcs.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, msg_id, 0)
        gcs.command(commands.CMD_RESET)
