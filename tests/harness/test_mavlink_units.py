"""MAVLink bridge pieces that need no aircraft: links, signing, tlog, encodings, names."""

from __future__ import annotations

import math
import socket
import struct
import subprocess
import sys
from pathlib import Path

import pytest
from pymavlink.dialects.v20 import common as M

from harness.mavlink import commands, telemetry
from harness.mavlink.links import (
    Radio,
    Tlog,
    UdpLink,
    load_signing_key,
    new_parser,
    parse_endpoint,
    signing_timestamp_now,
)
from harness.mavlink.params import (
    INT32,
    MAX_NAME,
    REAL32,
    decode_value,
    encode_value,
    law_param_names,
)


def test_parse_endpoint_accepts_both_kinds_and_rejects_junk():
    ep = parse_endpoint("udpout:127.0.0.1:14550")
    assert (ep.mode, ep.host, ep.port) == ("udpout", "127.0.0.1", 14550)
    assert parse_endpoint("udpin:127.0.0.1:0").port == 0
    for bad in ("tcp:127.0.0.1:5760", "udpout:127.0.0.1", "udpin:127.0.0.1:x",
                "udpout:127.0.0.1:0", "udpin::14550", "udpin:127.0.0.1:70000"):
        with pytest.raises(ValueError):
            parse_endpoint(bad)


def test_signing_key_file_formats(tmp_path: Path):
    raw = bytes(range(32))
    (tmp_path / "raw").write_bytes(raw)
    (tmp_path / "hex").write_text(raw.hex() + "\n")
    (tmp_path / "pass").write_text("correct horse\n")
    (tmp_path / "empty").write_text("  \n")
    assert load_signing_key(tmp_path / "raw") == raw
    assert load_signing_key(tmp_path / "hex") == raw
    import hashlib

    assert load_signing_key(tmp_path / "pass") == hashlib.sha256(b"correct horse").digest()
    with pytest.raises(ValueError):
        load_signing_key(tmp_path / "empty")


def test_int32_parameters_travel_bytewise_and_real32_as_is():
    for value in (0, 1, 6, 40, 500, -3, 100_000_000):
        field = encode_value(INT32, value)
        assert decode_value(M.MAV_PARAM_TYPE_INT32, field) == value
        assert struct.pack("<f", field) == struct.pack("<i", value)
    assert decode_value(M.MAV_PARAM_TYPE_REAL32, encode_value(REAL32, -10.5)) == -10.5
    for not_an_int32 in (2.5, math.nan, 2.0**31):
        with pytest.raises(ValueError):
            encode_value(INT32, not_an_int32)


@pytest.mark.parametrize("law", ["paper", "indi"])
def test_every_declared_law_parameter_has_a_short_unique_name(law):
    from harness.core.cards import parse_card
    from harness.core.laws import build_law

    declared = build_law(parse_card({"name": "c", "duration_s": 1,
                                     "controller": {"law": law}})).parameters()
    names = law_param_names(declared)
    assert all(len(n) <= MAX_NAME for n in names)
    assert len(set(names)) == len(names)
    # every element of every declared parameter is reachable, nothing else
    reached = {(p, i) for p, i in names.values()}
    expected = {(p.name, None if p.size == 1 else i) for p in declared for i in range(p.size)}
    assert reached == expected


def test_the_paper_law_keeps_its_ground_station_names():
    from adaptive.paper_law import PARAMETERS

    names = law_param_names(PARAMETERS)
    assert names["CTL_MODE"] == ("mode", None)
    assert names["CTL_KP_ROLL"] == ("kp_1ps", 0) and names["RBF_MAX_NODES"] == ("max_nodes", None)
    assert names["FIX_GRID_Q"] == ("fixed_grid_shape", 1)


def test_named_value_names_fit_ten_characters():
    assert all(len(name) <= 10 for name, _col, _scale in telemetry.NAMED_FLOATS)
    assert len({n for n, _c, _s in telemetry.NAMED_FLOATS}) == len(telemetry.NAMED_FLOATS)
    parts = telemetry.TELEM_PARTS
    assert all(len(part) <= 58 for part in parts)
    assert tuple(c for part in parts for c in part) == telemetry.TELEM_ARRAY_COLUMNS


def test_pwm_mapping_is_ten_microseconds_per_degree_and_clamped():
    assert telemetry.pwm_from_rad(0.0) == 1500
    assert telemetry.pwm_from_rad(math.radians(10.0)) == 1600
    assert telemetry.pwm_from_rad(math.radians(-29.0)) == 1210
    assert telemetry.pwm_from_rad(math.radians(80.0)) == 2000
    assert telemetry.pwm_from_rad(math.nan) == 0


def test_quaternion_of_pure_yaw_and_roll():
    w, x, y, z = telemetry.quaternion_from_euler(0.0, 0.0, math.pi / 2)
    assert (w, x, y, z) == pytest.approx((math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)))
    w, x, y, z = telemetry.quaternion_from_euler(math.pi / 2, 0.0, 0.0)
    assert (w, x, y, z) == pytest.approx((math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0))


def test_scheduler_keeps_exact_average_rates_in_simulation_time():
    sched = telemetry.StreamScheduler(frame_us=10_000)
    sched.set_interval(M.MAVLINK_MSG_ID_ATTITUDE, 20_000, 0)        # 50 Hz
    sched.set_interval(M.MAVLINK_MSG_ID_VFR_HUD, 33_333, 0)         # 30 Hz
    sched.set_interval(M.MAVLINK_MSG_ID_HIGHRES_IMU, 1_000, 0)      # clamped to 100 Hz
    sched.set_interval(M.MAVLINK_MSG_ID_SYS_STATUS, None, 0)        # off
    counts: dict[int, int] = {}
    for frame in range(1, 1101):  # 11 s; count the last 10 s
        for msg_id in sched.due(frame * 10_000):
            if frame > 100:
                counts[msg_id] = counts.get(msg_id, 0) + 1
    assert counts[M.MAVLINK_MSG_ID_ATTITUDE] == 500
    assert abs(counts[M.MAVLINK_MSG_ID_VFR_HUD] - 300) <= 1
    assert counts[M.MAVLINK_MSG_ID_HIGHRES_IMU] == 1000
    assert M.MAVLINK_MSG_ID_SYS_STATUS not in counts


def test_every_documented_command_has_a_handler():
    doc = commands.__doc__ or ""
    for cmd in commands.HANDLERS:
        name = next(k for k, v in vars(M).items() if k.startswith("MAV_CMD_") and v == cmd)
        assert name in doc, f"{name} handled but not documented"


def _pair() -> tuple[UdpLink, socket.socket]:
    link = UdpLink(parse_endpoint("udpin:127.0.0.1:0"), new_parser())
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sender.bind(("127.0.0.1", 0))
    return link, sender


def _wait_readable(link: UdpLink) -> None:
    import select

    select.select([link.fileno()], [], [], 1.0)


def test_link_drops_and_counts_garbage_truncation_and_bad_crc():
    link, sender = _pair()
    mav = M.MAVLink(None, 255, 190)
    good = M.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(mav)
    bad_crc = bytearray(good)
    bad_crc[-1] ^= 0xFF
    try:
        for packet in (b"\x00garbage\x01\x02", good[:7], bytes(bad_crc), good):
            sender.sendto(packet, ("127.0.0.1", link.local_port))
        msgs = []
        for _ in range(20):
            _wait_readable(link)
            msgs += link.receive()
            if link.stats.datagrams >= 4:
                break
        assert [m.get_type() for m in msgs] == ["HEARTBEAT"]
        assert link.stats.dropped >= 3
        assert link.peers, "a udpin link answers the peers it hears"
    finally:
        link.close()
        sender.close()


def test_signed_link_refuses_unsigned_and_wrongly_signed_commands():
    key = bytes(range(32))
    link = UdpLink(parse_endpoint("udpin:127.0.0.1:0"),
                   new_parser(key, allow_unsigned=lambda i: i == M.MAVLINK_MSG_ID_HEARTBEAT))
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        plain = M.MAVLink(None, 255, 190)
        wrong = M.MAVLink(None, 255, 190)
        wrong.signing.secret_key = bytes(32)
        wrong.signing.sign_outgoing = True
        wrong.signing.timestamp = signing_timestamp_now()
        right = M.MAVLink(None, 255, 190)
        right.signing.secret_key = key
        right.signing.sign_outgoing = True
        right.signing.timestamp = signing_timestamp_now() + 1000
        cmd = M.MAVLink_command_long_message(1, 1, M.MAV_CMD_INJECT_FAILURE, 0,
                                             102, 2, 4, 0, 0, 0, 0)
        hb = M.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3)
        packets = [cmd.pack(plain), cmd.pack(wrong), hb.pack(plain), cmd.pack(right)]
        for packet in packets:
            sender.sendto(packet, ("127.0.0.1", link.local_port))
        msgs = []
        for _ in range(20):
            _wait_readable(link)
            msgs += link.receive()
            if link.stats.datagrams >= 4:
                break
        kinds = [m.get_type() for m in msgs]
        assert kinds == ["HEARTBEAT", "COMMAND_LONG"]
        assert link.stats.refused == 2
    finally:
        link.close()
        sender.close()


def test_tlog_is_readable_by_mavlogdump(tmp_path: Path):
    path = tmp_path / "out.tlog"
    radio = Radio([parse_endpoint("udpout:127.0.0.1:9")], system_id=1, component_id=1,
                  tlog=Tlog(path))
    try:
        radio.mav.send(radio.mav.heartbeat_encode(1, 0, 0, 0, 4))
        radio.mav.send(radio.mav.attitude_encode(10, 0.1, 0.2, 0.3, 0.0, 0.0, 0.0))
        radio.mav.send(radio.mav.statustext_encode(6, b"card nominal start"))
    finally:
        radio.close()
    dump = Path(sys.executable).parent / "mavlogdump.py"
    out = subprocess.run([sys.executable, str(dump), str(path)], capture_output=True,
                         text=True, timeout=60, check=True).stdout
    assert "HEARTBEAT" in out and "ATTITUDE" in out and "card nominal start" in out


# --- parameter encodings ------------------------------------------------------------------
@pytest.mark.parametrize("value", [0, 1, 3, 6, 40, 500, 123456, -1, -3, -60])
def test_an_int32_field_is_read_bytewise_only(value):
    bytewise = struct.unpack("<f", struct.pack("<i", value))[0]   # MAVSDK, QGroundControl
    assert decode_value(M.MAV_PARAM_TYPE_INT32, bytewise) == value
    if value not in (0,):  # a C-cast float is another integer, which the range then refuses
        assert decode_value(M.MAV_PARAM_TYPE_INT32, float(value)) != value
    assert decode_value(M.MAV_PARAM_TYPE_REAL32, float(value)) == value


def test_wire_values_are_float32():
    from harness.mavlink.params import wire_value

    assert wire_value(0.1) == struct.unpack("<f", struct.pack("<f", 0.1))[0]
    assert wire_value(math.nan) == 0.0 and wire_value(math.inf) == 0.0


# --- modes --------------------------------------------------------------------------------
def test_modes_are_understood_in_the_numberings_clients_send():
    from harness.mavlink import modes

    assert modes.requested(0) == modes.PILOTED                      # MAVProxy "mode MANUAL"
    assert modes.requested(10) == modes.CARD                        # MAVProxy "mode AUTO"
    assert modes.requested(1, 0) == modes.PILOTED                   # PX4 MANUAL
    assert modes.requested(5, 0) == modes.PILOTED                   # PX4 ACRO
    assert modes.requested(4, 4) == modes.CARD                      # PX4 AUTO.MISSION
    for mode, value in modes.CUSTOM_MODE.items():                   # the HEARTBEAT's own
        assert modes.requested(value) == mode
    for other in (2, 3, 6, 11, 12, 15, (4 << 16) | (3 << 24), 3 << 16):
        assert modes.requested(other) is None                       # no such mode here
    assert modes.requested(4, 3) is None                            # PX4 AUTO.LOITER


# --- FTP ----------------------------------------------------------------------------------
def test_ftp_requests_get_an_immediate_nak():
    from harness.mavlink import ftp

    name = b"@PARAM/param.pck?withdefaults=1"                       # what MAVProxy asks for
    request = list(struct.pack("<HBBBBBBI", 41, 0, ftp.OP_OPEN_FILE_RO, len(name), 0, 0, 0, 0)
                   + name)
    reply = ftp.reply_payload(request)
    assert reply is not None and len(reply) == ftp.PAYLOAD_BYTES
    seq, session, opcode, size, req_opcode, _burst, _pad, offset = struct.unpack(
        "<HBBBBBBI", bytes(reply[:12]))
    assert (seq, opcode, size, req_opcode, reply[12]) == (
        42, ftp.OP_NAK, 1, ftp.OP_OPEN_FILE_RO, ftp.ERR_FILE_NOT_FOUND)
    burst = ftp.reply_payload(list(struct.pack("<HBBBBBBI", 65535, 3, ftp.OP_BURST_READ_FILE,
                                               0, 0, 0, 0, 0)))
    assert burst[:5] == list(struct.pack("<HBB", 0, 3, ftp.OP_NAK)) + [1]
    assert burst[12] == ftp.ERR_INVALID_SESSION
    reset = ftp.reply_payload(list(struct.pack("<HBBBBBBI", 7, 0, ftp.OP_RESET_SESSIONS,
                                               0, 0, 0, 0, 0)))
    assert reset[3] == ftp.OP_ACK
    assert ftp.asks_for_parameters(request)
    assert not ftp.asks_for_parameters(list(struct.pack("<HBBBBBBI", 1, 0, ftp.OP_OPEN_FILE_RO,
                                                        4, 0, 0, 0, 0) + b"/APM"))
    assert ftp.reply_payload([1, 2, 3]) is None                     # not a request
    assert ftp.reply_payload(reply) is None                         # a NAK is not answered


# --- PROTOCOL_VERSION ---------------------------------------------------------------------
def test_protocol_version_is_a_valid_mavlink2_packet():
    from pymavlink.generator.mavcrc import x25crc

    mav = M.MAVLink(None, 1, 1)
    packet = telemetry.ProtocolVersion().pack(mav)
    assert packet[0] == 0xFD
    length = packet[1]
    msg_id = packet[7] | packet[8] << 8 | packet[9] << 16
    assert msg_id == 300
    payload = packet[10 : 10 + length] + bytes(22 - length)        # trailing zeros trimmed
    assert struct.unpack("<HHH", payload[:6]) == (200, 200, 200)
    crc = x25crc(packet[1 : 10 + length])
    crc.accumulate(bytes([217]))                                    # PROTOCOL_VERSION's extra
    assert struct.unpack("<H", packet[10 + length : 12 + length])[0] == crc.crc


# --- sensors ------------------------------------------------------------------------------
def test_magnetometer_gives_the_true_heading_and_pitot_the_impact_pressure():
    for psi_deg in (0.0, 30.0, 135.0, -100.0):
        psi = math.radians(psi_deg)
        bx, by, _bz = telemetry.ned_to_body(telemetry.dipole_field_gauss(35.0), 0.0, 0.0, psi)
        heading = math.degrees(math.atan2(-by, bx))
        assert heading == pytest.approx(psi_deg, abs=1e-9)
    # ATTITUDE.yaw is -pi..+pi (pymavlink's message), JSBSim's psi 0..2 pi
    assert telemetry.yaw_within_pi(math.tau - 1e-6) == pytest.approx(-1e-6)
    assert telemetry.yaw_within_pi(math.radians(270.0)) == pytest.approx(math.radians(-90.0))
    assert telemetry.yaw_within_pi(0.5) == 0.5
    assert math.isnan(telemetry.yaw_within_pi(math.nan))
    # at Mach 0.9 the impact pressure is 0.69 of the static pressure (isentropic)
    assert telemetry.impact_pressure_psf(1000.0, 0.9) == pytest.approx(
        1000.0 * ((1 + 0.2 * 0.81) ** 3.5 - 1))
    assert telemetry.impact_pressure_psf(1000.0, 0.0) == 0.0


# --- signing: one replay window, timestamps only from verified packets -----------------------
def _signer(key: bytes, timestamp: int, system: int = 255, component: int = 190) -> M.MAVLink:
    mav = M.MAVLink(None, system, component)
    mav.signing.secret_key = key
    mav.signing.sign_outgoing = True
    mav.signing.timestamp = timestamp
    return mav


def _radio_with_two_links(key: bytes) -> Radio:
    return Radio([parse_endpoint("udpin:127.0.0.1:0"), parse_endpoint("udpin:127.0.0.1:0")],
                 system_id=1, component_id=1, key=key,
                 allow_unsigned=lambda i: i == M.MAVLINK_MSG_ID_HEARTBEAT)


def _deliver(radio: Radio, sender: socket.socket, link: UdpLink, packet: bytes) -> list:
    before = link.stats.datagrams
    sender.sendto(packet, ("127.0.0.1", link.local_port))
    got = []
    for _ in range(50):
        _wait_readable(link)
        got += radio.receive()
        if link.stats.datagrams > before:
            return got
    raise AssertionError("datagram not received")


def test_a_signed_packet_replayed_on_another_link_is_refused():
    key = bytes(range(32))
    radio = _radio_with_two_links(key)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        a, b = radio.links
        gcs = _signer(key, signing_timestamp_now())
        cmd = M.MAVLink_command_long_message(1, 1, M.MAV_CMD_INJECT_FAILURE, 0,
                                             101, 2, 4, 0, 0, 0, 0)
        captured = bytes(cmd.pack(gcs))
        assert [m.get_type() for _l, m in _deliver(radio, sender, a, captured)] == [
            "COMMAND_LONG"]
        assert _deliver(radio, sender, b, captured) == []           # the replay
        assert _deliver(radio, sender, a, captured) == []           # and on the same link
        assert a.stats.refused + b.stats.refused == 2
        fresh = bytes(cmd.pack(gcs))                                # a newer timestamp: fine
        assert len(_deliver(radio, sender, b, fresh)) == 1
    finally:
        sender.close()
        radio.close()


def test_a_forged_far_future_timestamp_does_not_lock_a_ground_station_out():
    key = bytes(range(32))
    radio = _radio_with_two_links(key)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        link = radio.links[0]
        now = signing_timestamp_now()
        forger = _signer(bytes(32), now + 10**12)                   # wrong key, its ids
        cmd = M.MAVLink_command_long_message(1, 1, M.MAV_CMD_INJECT_FAILURE, 0,
                                             101, 2, 4, 0, 0, 0, 0)
        assert _deliver(radio, sender, link, bytes(cmd.pack(forger))) == []
        assert link.stats.refused == 1
        honest = _signer(key, now)
        assert len(_deliver(radio, sender, link, bytes(cmd.pack(honest)))) == 1
        # and a verified packet's timestamp is what the window keeps
        assert max(radio.signing.stream_timestamps.values()) < now + 10**6
    finally:
        sender.close()
        radio.close()


def test_a_new_signing_stream_may_not_start_far_in_the_past():
    key = bytes(range(32))
    radio = _radio_with_two_links(key)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        stale = _signer(key, signing_timestamp_now() - 2 * 6_000_000)   # two minutes old
        cmd = M.MAVLink_command_long_message(1, 1, 40000, 0, 0, 0, 0, 0, 0, 0, 0)
        assert _deliver(radio, sender, radio.links[0], bytes(cmd.pack(stale))) == []
    finally:
        sender.close()
        radio.close()


# --- fair input -----------------------------------------------------------------------------
def test_input_is_read_in_turns_and_stops_at_the_deadline():
    import time

    radio = Radio([parse_endpoint("udpin:127.0.0.1:0"), parse_endpoint("udpin:127.0.0.1:0")],
                  system_id=1, component_id=1)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        flooded, quiet = radio.links
        mav = M.MAVLink(None, 255, 190)
        hb = bytes(M.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(mav))
        for _ in range(200):
            sender.sendto(b"\x00garbage" * 10, ("127.0.0.1", flooded.local_port))
        sender.sendto(hb, ("127.0.0.1", quiet.local_port))
        sender.sendto(b"x" * 5000, ("127.0.0.1", quiet.local_port))     # oversized
        for link in radio.links:  # loopback delivers a datagram before sendto returns
            _wait_readable(link)
        got: list = []
        # a deadline already passed still parses one datagram, then stops
        assert radio.receive_until(0.0, lambda link, m: got.append((link, m))) is False
        parsed = [s.parsed for link in radio.links for s in link.peer_stats.values()]
        assert sum(parsed) == 1        # garbage is dropped unparsed: the quiet link's turn
        # the quiet link gets its turn at once, however long the flood
        assert [(link is quiet, m.get_type()) for link, m in got] == [(True, "HEARTBEAT")]
        assert radio.receive_until(time.monotonic() + 5.0, lambda link, m: None) is True
        assert flooded.stats.datagrams == 200 and flooded.stats.dropped >= 200
        assert quiet.stats.reasons.get("oversized datagram") == 1
        assert flooded.peers == [] and len(quiet.peers) == 1        # garbage is no peer
    finally:
        sender.close()
        radio.close()


def test_flightgear_addresses():
    from harness.mavlink.flightgear import parse_flightgear

    assert parse_flightgear("udp:127.0.0.1:5500") == ("127.0.0.1", 5500)
    for bad in ("tcp:127.0.0.1:5500", "udp:127.0.0.1", "udp::5500", "udp:h:0", "udp:h:x"):
        with pytest.raises(ValueError):
            parse_flightgear(bad)


def test_a_recorder_keeping_its_last_rows_holds_bounded_memory_and_finishes_each_row_once():
    from harness.core.record import Recorder

    finished: list[float] = []

    def finish(rows, first: int) -> None:
        assert rows[:, 0].tolist() == list(range(first, first + len(rows)))  # its indices
        assert not rows[:, 1].any()                          # a derived column: zeros till now
        finished.extend(rows[:, 0].tolist())
        rows[:, 1] = rows[:, 0] * 2

    rec = Recorder(["k", "twice_k"], 100_000, finish=finish, derived={"twice_k"})
    rec.keep_last(3)
    for k in range(1000):
        rec.append(float(k))
        assert rec.last_row().tolist() == [k, 2 * k]
    assert rec.count == 1000
    kept = rec.arrays()
    assert 3 <= len(kept["k"]) <= 6 and kept["k"][-1] == 999
    assert (kept["twice_k"] == 2 * kept["k"]).all()
    assert finished == [float(k) for k in range(1000)]        # each row through finish once
    assert rec._rows.nbytes <= 6 * 2 * 8                       # the buffer stays small
