"""Telemetry: which messages the vehicle streams, at what rate, built from the tree.

Every message is built from one :class:`~harness.mavlink.vehicle.Snapshot`: the state at
the start of a control frame (truth, sensor outputs, position) with the controller's output
of that frame, as the loop records it. Every time field (``time_boot_ms``, ``time_usec``)
is the simulated boot time of that sample, so all streams agree on when a sample was taken
(HIGHRES_IMU and ATTITUDE stamped T describe the same instant). Streams are scheduled in
*simulation* time, in whole microseconds, so a rate set by a ground station is exact in
simulated seconds (at ``--speed 1`` that is wall-clock time; at ``--speed X`` messages
arrive X times as often). A rate faster than the control frame rate (100 Hz by default) is
clamped to one message per frame. HEARTBEAT is the exception: 1 Hz of wall-clock time, as
link monitors expect.

Streams and their default rates (Hz); REQUEST_DATA_STREAM groups in brackets:

=====================  =======  =====================================================
message                default  group (MAV_DATA_STREAM_*)
=====================  =======  =====================================================
SYS_STATUS             1        EXTENDED_STATUS
GPS_RAW_INT            2        EXTENDED_STATUS
ATTITUDE               10       EXTRA1
ATTITUDE_QUATERNION    10       EXTRA1
VFR_HUD                4        EXTRA2
GLOBAL_POSITION_INT    5        POSITION
HOME_POSITION          0.2      POSITION
HIGHRES_IMU            5        RAW_SENSORS
SERVO_OUTPUT_RAW       5        RC_CHANNELS
NAMED_VALUE_FLOAT      5        RAW_CONTROLLER (the whole set of names below each time)
NAMED_VALUE_INT        1        RAW_CONTROLLER (link counters)
SYSTEM_TIME            1        EXTENDED_STATUS
EXTENDED_SYS_STATE     1        EXTENDED_STATUS (in the air, not a VTOL)
DEBUG_FLOAT_ARRAY      off      none: only MAV_CMD_SET_MESSAGE_INTERVAL turns it on
=====================  =======  =====================================================

Units and mappings:

- ATTITUDE rates are the body rates (truth); HIGHRES_IMU gyros are the *sensor* outputs, so
  a gyro fault shows there. HIGHRES_IMU accelerations are the body-axis accelerations of
  JSBSim (x, y) and ``-Nz * g`` (z), in m/s^2; its magnetometer is a centred axial dipole
  field (:data:`DIPOLE_EQUATOR_GAUSS` at the equator, no declination; a modelling choice)
  turned into body axes with the true attitude, so a heading computed from it is the true
  heading; ``abs_pressure`` is JSBSim's static pressure and ``diff_pressure`` the pitot
  impact pressure of the flight Mach number (isentropic, subsonic), in hPa.
- SYS_STATUS: present and enabled are the sensors and controllers this vehicle has and
  streams (3D gyro, accelerometer and magnetometer, absolute and differential pressure,
  GPS, angular-rate control, AHRS). Health follows the message's definition (1: no error)
  for every bit: a present sensor reads 0 only while it is in error (a gyro failure clears
  3D_GYRO), and an absent subsystem is not in error (so no ground station reports a "fence
  breach" on a vehicle without a fence). No battery: ``voltage_battery`` 0,
  ``current_battery`` -1, ``battery_remaining`` -1 and no BATTERY_STATUS, as autopilots
  without a battery monitor report it (MAVSDK then reads 0 V, not 65.535 V).
- EXTENDED_SYS_STATE: ``landed_state`` IN_AIR, ``vtol_state`` UNDEFINED.
- SERVO_OUTPUT_RAW, port 0: servo ``i`` is surface ``SURFACES[i-1]`` (1 left aileron ...
  8 right canard), ``pwm = 1500 + 10 * position_deg`` microseconds, clamped to 1000..2000
  (10 us per degree, positive = trailing edge down; rudder positive = trailing edge left).
- NAMED_VALUE_FLOAT names (at most 10 characters, units in the name): ``p_cmd_dps``,
  ``p_ref_dps``, ``p_err_dps`` (measured - reference), ``p_net_dps2`` (network output),
  ``p_hdg_dps2`` (hedge), ``p_nodes`` (node count), the same with ``q_`` and ``r_``, and
  ``alloc_sat`` (1 when allocation saturated in the frame).
- NAMED_VALUE_INT ``rx_dropped`` (malformed packets dropped), ``rx_refused`` (packets
  refused by the signing policy) and ``overruns`` (times the vehicle fell more than a
  moment behind wall-clock time and skipped ahead); SYS_STATUS ``errors_comm`` is the sum of
  the first two, ``errors_count1`` the dropped and ``errors_count2`` the refused count.
- DEBUG_FLOAT_ARRAY, name ``TELEM``: one row of the loop's telemetry columns
  (:data:`harness.mavlink.vehicle.TELEMETRY_COLUMNS` without ``time_s``) as float32 in
  :data:`TELEM_PARTS` messages of at most 58 values, ``array_id`` :data:`TELEM_ARRAY_ID` + part
  index, ``time_usec`` = the loop's ``time_s`` in microseconds. ``harness fly`` joins the
  parts of each frame and evaluates the card's criteria on the rows.
"""

from __future__ import annotations

import math
import struct
import time
from collections.abc import Iterable
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink2

from harness.properties import AXES, GYROS, SURFACES

from .vehicle import TELEMETRY_COLUMNS, Snapshot

#: ``array_id`` of the DEBUG_FLOAT_ARRAY telemetry row (changes when the layout changes).
TELEM_ARRAY_ID = 1
#: DEBUG_FLOAT_ARRAY name of the telemetry row.
TELEM_ARRAY_NAME = "TELEM"
#: Columns carried in the DEBUG_FLOAT_ARRAY, in order (``time_s`` travels in ``time_usec``).
TELEM_ARRAY_COLUMNS: tuple[str, ...] = tuple(c for c in TELEMETRY_COLUMNS if c != "time_s")
#: Values one DEBUG_FLOAT_ARRAY carries (the message's data field).
_ARRAY_SIZE = 58
#: The columns of each part of a row, part k in the array with ``array_id`` TELEM_ARRAY_ID + k.
TELEM_PARTS: tuple[tuple[str, ...], ...] = tuple(
    TELEM_ARRAY_COLUMNS[i : i + _ARRAY_SIZE] for i in range(0, len(TELEM_ARRAY_COLUMNS),
                                                              _ARRAY_SIZE)
)  # fmt: skip

FT_TO_M = 0.3048
KT_TO_MPS = 0.514444
G0_MPS2 = 9.80665
PSF_TO_HPA = 0.478802589
#: Surface field of the centred axial dipole at the equator, gauss (about 3.1e-5 T).
DIPOLE_EQUATOR_GAUSS = 0.31
RAD_TO_DEG = 180.0 / math.pi
PWM_CENTER_US = 1500
PWM_US_PER_DEG = 10.0


M = mavlink2
#: msg id -> (default rate Hz, or 0 for off)
DEFAULT_RATES_HZ: dict[int, float] = {
    M.MAVLINK_MSG_ID_SYS_STATUS: 1.0,
    M.MAVLINK_MSG_ID_GPS_RAW_INT: 2.0,
    M.MAVLINK_MSG_ID_ATTITUDE: 10.0,
    M.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: 10.0,
    M.MAVLINK_MSG_ID_VFR_HUD: 4.0,
    M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 5.0,
    M.MAVLINK_MSG_ID_HOME_POSITION: 0.2,
    M.MAVLINK_MSG_ID_HIGHRES_IMU: 5.0,
    M.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW: 5.0,
    M.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT: 5.0,
    M.MAVLINK_MSG_ID_NAMED_VALUE_INT: 1.0,
    M.MAVLINK_MSG_ID_SYSTEM_TIME: 1.0,
    M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 1.0,
    M.MAVLINK_MSG_ID_DEBUG_FLOAT_ARRAY: 0.0,
}

#: REQUEST_DATA_STREAM groups (MAV_DATA_STREAM_*) -> message ids.
DATA_STREAM_GROUPS: dict[int, tuple[int, ...]] = {
    M.MAV_DATA_STREAM_RAW_SENSORS: (M.MAVLINK_MSG_ID_HIGHRES_IMU,),
    M.MAV_DATA_STREAM_EXTENDED_STATUS: (
        M.MAVLINK_MSG_ID_SYS_STATUS,
        M.MAVLINK_MSG_ID_GPS_RAW_INT,
        M.MAVLINK_MSG_ID_SYSTEM_TIME,
        M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE,
    ),
    M.MAV_DATA_STREAM_RC_CHANNELS: (M.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW,),
    M.MAV_DATA_STREAM_RAW_CONTROLLER: (
        M.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT,
        M.MAVLINK_MSG_ID_NAMED_VALUE_INT,
    ),
    M.MAV_DATA_STREAM_POSITION: (
        M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT,
        M.MAVLINK_MSG_ID_HOME_POSITION,
    ),
    M.MAV_DATA_STREAM_EXTRA1: (
        M.MAVLINK_MSG_ID_ATTITUDE,
        M.MAVLINK_MSG_ID_ATTITUDE_QUATERNION,
    ),
    M.MAV_DATA_STREAM_EXTRA2: (M.MAVLINK_MSG_ID_VFR_HUD,),
}
DATA_STREAM_GROUPS[M.MAV_DATA_STREAM_ALL] = tuple(
    sorted({i for ids in DATA_STREAM_GROUPS.values() for i in ids})
)


def _interval_us(rate_hz: float) -> int | None:
    return None if rate_hz <= 0.0 else max(1, round(1e6 / rate_hz))


@dataclass
class _Stream:
    interval_us: int | None
    next_due_us: int = 0


class StreamScheduler:
    """Per-message intervals in simulation microseconds.

    Parameters
    ----------
    frame_us : int
        Length of one control frame; no stream runs faster than one message per frame.
    """

    def __init__(self, frame_us: int) -> None:
        self.frame_us = max(1, int(frame_us))
        self._streams: dict[int, _Stream] = {
            msg_id: _Stream(_interval_us(rate)) for msg_id, rate in DEFAULT_RATES_HZ.items()
        }

    def supports(self, msg_id: int) -> bool:
        """Whether ``msg_id`` is a streamed message.

        Parameters
        ----------
        msg_id : int
            MAVLink message id.

        Returns
        -------
        bool
        """
        return msg_id in self._streams

    def set_interval(self, msg_id: int, interval_us: int | None, now_us: int) -> None:
        """Set one stream's interval (None: off; below one frame: one per frame).

        Parameters
        ----------
        msg_id : int
            A streamed message id.
        interval_us : int or None
            Interval, us.
        now_us : int
            Vehicle time, us; the stream is next due then.

        Raises
        ------
        KeyError
            When ``msg_id`` is not streamed.
        """
        stream = self._streams[msg_id]
        stream.interval_us = None if interval_us is None else max(self.frame_us, interval_us)
        stream.next_due_us = now_us

    def set_default(self, msg_id: int, now_us: int) -> None:
        """Return one stream to its default rate.

        Parameters
        ----------
        msg_id : int
            A streamed message id.
        now_us : int
            Vehicle time, us.
        """
        self.set_interval(msg_id, _interval_us(DEFAULT_RATES_HZ[msg_id]), now_us)

    def interval_us(self, msg_id: int) -> int | None:
        """Current interval of one stream (None when off).

        Parameters
        ----------
        msg_id : int
            A streamed message id.

        Returns
        -------
        int or None
            Interval, us.
        """
        return self._streams[msg_id].interval_us

    def due(self, now_us: int) -> list[int]:
        """Message ids due at ``now_us``; advances their schedules.

        Parameters
        ----------
        now_us : int
            Vehicle time, us.

        Returns
        -------
        list of int
        """
        out = []
        for msg_id, stream in self._streams.items():
            if stream.interval_us is None or now_us < stream.next_due_us:
                continue
            out.append(msg_id)
            stream.next_due_us += stream.interval_us
            if stream.next_due_us <= now_us:  # fell behind (e.g. after a reset): resync
                stream.next_due_us = now_us + stream.interval_us
        return out



def pwm_from_rad(pos_rad: float) -> int:
    """SERVO_OUTPUT_RAW value of a surface position: 1500 + 10 us/deg, within 1000..2000.

    Parameters
    ----------
    pos_rad : float
        Surface position, rad.

    Returns
    -------
    int
        Pulse width, us; 0 when the position is not finite.
    """
    if not math.isfinite(pos_rad):
        return 0
    pwm = PWM_CENTER_US + round(PWM_US_PER_DEG * pos_rad * RAD_TO_DEG)
    return int(min(2000, max(1000, pwm)))


def quaternion_from_euler(
    phi: float, theta: float, psi: float
) -> tuple[float, float, float, float]:
    """Quaternion (w, x, y, z) of a 3-2-1 (yaw, pitch, roll) rotation.

    Parameters
    ----------
    phi, theta, psi : float
        Roll, pitch and yaw Euler angles, rad.

    Returns
    -------
    tuple of float
        ``(w, x, y, z)``.
    """
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def yaw_within_pi(psi_rad: float) -> float:
    """Yaw in [-pi, pi], the range of ATTITUDE's yaw (pymavlink's
    ``MAVLink_attitude_message``: "Yaw angle (-pi..+pi)"); JSBSim's ``attitude/psi-rad``
    runs from 0 to 2 pi.

    Parameters
    ----------
    psi_rad : float
        Heading, rad, any turn.

    Returns
    -------
    float
        The same direction, rad, in [-pi, pi]; NaN stays NaN.
    """
    return math.remainder(psi_rad, math.tau)


def _finite(x: float, default: float = 0.0) -> float:
    return x if math.isfinite(x) else default


def _int_clamped(x: float, lo: int, hi: int) -> int:
    if not math.isfinite(x):
        return 0
    return int(min(hi, max(lo, round(x))))


#: NAMED_VALUE_FLOAT names -> (snapshot column, scale)
NAMED_FLOATS: tuple[tuple[str, str, float], ...] = tuple(
    entry
    for rate, axis in zip(GYROS, AXES, strict=True)
    for entry in (
        (f"{rate}_cmd_dps", f"{rate}_cmd_radps", RAD_TO_DEG),
        (f"{rate}_ref_dps", f"{rate}_ref_radps", RAD_TO_DEG),
        (f"{rate}_err_dps", f"{rate}_err_radps", RAD_TO_DEG),
        (f"{rate}_net_dps2", f"{axis}_net_out_radps2", RAD_TO_DEG),
        (f"{rate}_hdg_dps2", f"{axis}_hedge_radps2", RAD_TO_DEG),
        (f"{rate}_nodes", f"{axis}_node_count", 1.0),
    )
) + (("alloc_sat", "alloc_saturated", 1.0),)


@dataclass
class LinkHealth:
    """What SYS_STATUS and NAMED_VALUE_INT report about the links."""

    dropped: int = 0
    refused: int = 0
    received: int = 0
    load_permille: int = 0
    gyro_healthy: bool = True
    overruns: int = 0


#: SYS_STATUS sensors and controllers present and enabled.
SENSORS_PRESENT = (
    M.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | M.MAV_SYS_STATUS_SENSOR_3D_ACCEL
    | M.MAV_SYS_STATUS_SENSOR_3D_MAG
    | M.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    | M.MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE
    | M.MAV_SYS_STATUS_SENSOR_GPS
    | M.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
    | M.MAV_SYS_STATUS_AHRS
)
#: Every SYS_STATUS sensor bit (health 1 = not in error), without the extension flag.
_HEALTH_ALL = 0
for _bit in M.enums["MAV_SYS_STATUS_SENSOR"]:
    if _bit < M.MAV_SYS_STATUS_EXTENSION_USED:
        _HEALTH_ALL |= _bit
#: HIGHRES_IMU fields_updated: acc, gyro, mag (x, y, z), abs and diff pressure, pressure alt.
_IMU_FIELDS = 0b1111_1111_1111


def dipole_field_gauss(lat_deg: float) -> tuple[float, float, float]:
    """Earth's field (north, east, down) of a centred axial dipole at a latitude, gauss.

    Parameters
    ----------
    lat_deg : float
        Geodetic latitude (used as the magnetic latitude), deg.

    Returns
    -------
    tuple of float
        ``B0 cos(lat)``, 0, ``2 B0 sin(lat)`` (down positive in the north).
    """
    lat = math.radians(lat_deg)
    return (DIPOLE_EQUATOR_GAUSS * math.cos(lat), 0.0, 2.0 * DIPOLE_EQUATOR_GAUSS * math.sin(lat))


def ned_to_body(vec: tuple[float, float, float], phi: float, theta: float,
                psi: float) -> tuple[float, float, float]:
    """A vector in north-east-down axes expressed in body axes (3-2-1 Euler angles).

    Parameters
    ----------
    vec : tuple of float
        North, east, down components.
    phi, theta, psi : float
        Roll, pitch and yaw, rad.

    Returns
    -------
    tuple of float
        Body x, y, z components.
    """
    n, e, d = vec
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    x = ct * cp * n + ct * sp * e - st * d
    y = (sf * st * cp - cf * sp) * n + (sf * st * sp + cf * cp) * e + sf * ct * d
    z = (cf * st * cp + sf * sp) * n + (cf * st * sp - sf * cp) * e + cf * ct * d
    return x, y, z


def impact_pressure_psf(static_psf: float, mach: float) -> float:
    """Pitot impact pressure of subsonic flight: ``p ((1 + 0.2 M^2)^3.5 - 1)``.

    Parameters
    ----------
    static_psf : float
        Static pressure, lbf/ft^2.
    mach : float
        Mach number (the subsonic isentropic relation is used up to Mach 1).

    Returns
    -------
    float
        Impact pressure, lbf/ft^2.
    """
    m = min(max(mach, 0.0), 1.0)
    return static_psf * ((1.0 + 0.2 * m * m) ** 3.5 - 1.0)


def build(
    msg_id: int, mav: mavlink2.MAVLink, snap: Snapshot, health: LinkHealth
) -> Iterable[mavlink2.MAVLink_message]:
    """Messages of one stream for one snapshot (NAMED_VALUE_* give several).

    Parameters
    ----------
    msg_id : int
        MAVLink message id of the stream.
    mav : MAVLink
        The encoder.
    snap : Snapshot
        The vehicle state (values in the units their names carry).
    health : LinkHealth
        Link counters, load and gyro health (SYS_STATUS and the link NAMED_VALUE_INTs).

    Yields
    ------
    MAVLink_message
    """
    v = snap.values
    boot_ms = snap.boot_us // 1000
    if msg_id == M.MAVLINK_MSG_ID_ATTITUDE:
        yield mav.attitude_encode(
            boot_ms, v["phi_rad"], v["theta_rad"], yaw_within_pi(v["psi_rad"]),
            v["p_radps"], v["q_radps"], v["r_radps"],
        )
    elif msg_id == M.MAVLINK_MSG_ID_ATTITUDE_QUATERNION:
        q = quaternion_from_euler(v["phi_rad"], v["theta_rad"], v["psi_rad"])
        yield mav.attitude_quaternion_encode(
            boot_ms, *q, v["p_radps"], v["q_radps"], v["r_radps"], [0.0, 0.0, 0.0, 0.0]
        )
    elif msg_id == M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
        yield mav.global_position_int_encode(
            boot_ms,
            _int_clamped(v["lat_deg"] * 1e7, -900_000_000, 900_000_000),
            _int_clamped(v["lon_deg"] * 1e7, -1_800_000_000, 1_800_000_000),
            _int_clamped(v["alt_ft"] * FT_TO_M * 1000, -(2**31), 2**31 - 1),
            _int_clamped((v["alt_ft"] - snap.home_alt_ft) * FT_TO_M * 1000, -(2**31), 2**31 - 1),
            _int_clamped(v["v_north_fps"] * FT_TO_M * 100, -32768, 32767),
            _int_clamped(v["v_east_fps"] * FT_TO_M * 100, -32768, 32767),
            _int_clamped(v["v_down_fps"] * FT_TO_M * 100, -32768, 32767),
            _int_clamped((v["psi_rad"] * RAD_TO_DEG % 360.0) * 100, 0, 35999),
        )
    elif msg_id == M.MAVLINK_MSG_ID_GPS_RAW_INT:
        ground_mps = math.hypot(v["v_north_fps"], v["v_east_fps"]) * FT_TO_M
        cog = math.degrees(math.atan2(v["v_east_fps"], v["v_north_fps"])) % 360.0
        yield mav.gps_raw_int_encode(
            snap.boot_us,
            M.GPS_FIX_TYPE_3D_FIX,
            _int_clamped(v["lat_deg"] * 1e7, -900_000_000, 900_000_000),
            _int_clamped(v["lon_deg"] * 1e7, -1_800_000_000, 1_800_000_000),
            _int_clamped(v["alt_ft"] * FT_TO_M * 1000, -(2**31), 2**31 - 1),
            100, 100,
            _int_clamped(ground_mps * 100, 0, 65534),
            _int_clamped(_finite(cog) * 100, 0, 35999),
            12,
        )
    elif msg_id == M.MAVLINK_MSG_ID_VFR_HUD:
        ground_mps = math.hypot(v["v_north_fps"], v["v_east_fps"]) * FT_TO_M
        yield mav.vfr_hud_encode(
            _finite(v["vcas_kts"]) * KT_TO_MPS,
            _finite(ground_mps),
            _int_clamped(v["psi_rad"] * RAD_TO_DEG % 360.0, 0, 359),
            _int_clamped(v["throttle_norm"] * 100, 0, 100),
            _finite(v["alt_ft"]) * FT_TO_M,
            _finite(v["hdot_fps"]) * FT_TO_M,
        )
    elif msg_id == M.MAVLINK_MSG_ID_HOME_POSITION:
        yield mav.home_position_encode(
            _int_clamped(snap.home_lat_deg * 1e7, -900_000_000, 900_000_000),
            _int_clamped(snap.home_lon_deg * 1e7, -1_800_000_000, 1_800_000_000),
            _int_clamped(snap.home_alt_ft * FT_TO_M * 1000, -(2**31), 2**31 - 1),
            0.0, 0.0, 0.0, [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0, snap.boot_us,
        )
    elif msg_id == M.MAVLINK_MSG_ID_HIGHRES_IMU:
        mag = ned_to_body(dipole_field_gauss(_finite(v["lat_deg"])), _finite(v["phi_rad"]),
                          _finite(v["theta_rad"]), _finite(v["psi_rad"]))
        static_psf = _finite(v["static_psf"])
        yield mav.highres_imu_encode(
            snap.boot_us,
            _finite(v["ax_fps2"]) * FT_TO_M,
            _finite(v["ay_fps2"]) * FT_TO_M,
            -_finite(v["nz_g"]) * G0_MPS2,
            _finite(v["gyro_p_radps"]),
            _finite(v["gyro_q_radps"]),
            _finite(v["gyro_r_radps"]),
            *mag,
            static_psf * PSF_TO_HPA,
            impact_pressure_psf(static_psf, _finite(v["mach"])) * PSF_TO_HPA,
            _finite(v["alt_ft"]) * FT_TO_M,
            0.0,
            _IMU_FIELDS,
        )
    elif msg_id == M.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW:
        pwm = [pwm_from_rad(v[f"{s}_pos_rad"]) for s in SURFACES]
        yield mav.servo_output_raw_encode(snap.boot_us % (2**32), 0, *pwm)
    elif msg_id == M.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT:
        for name, column, scale in NAMED_FLOATS:
            if column in v:  # a law that does not record an internal sends no value for it
                yield mav.named_value_float_encode(boot_ms, name.encode(), v[column] * scale)
    elif msg_id == M.MAVLINK_MSG_ID_NAMED_VALUE_INT:
        yield mav.named_value_int_encode(boot_ms, b"rx_dropped", min(health.dropped, 2**31 - 1))
        yield mav.named_value_int_encode(boot_ms, b"rx_refused", min(health.refused, 2**31 - 1))
        yield mav.named_value_int_encode(boot_ms, b"overruns", min(health.overruns, 2**31 - 1))
    elif msg_id == M.MAVLINK_MSG_ID_SYS_STATUS:
        healthy = _HEALTH_ALL
        if not health.gyro_healthy:
            healthy &= ~M.MAV_SYS_STATUS_SENSOR_3D_GYRO
        errors = health.dropped + health.refused
        total = max(1, health.received + errors)
        yield mav.sys_status_encode(
            SENSORS_PRESENT, SENSORS_PRESENT, healthy, min(1000, health.load_permille),
            0, -1, -1,  # no battery
            min(10000, round(10000 * errors / total)),
            min(errors, 65535), min(health.dropped, 65535), min(health.refused, 65535), 0, 0,
        )
    elif msg_id == M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE:
        yield mav.extended_sys_state_encode(M.MAV_VTOL_STATE_UNDEFINED,
                                            M.MAV_LANDED_STATE_IN_AIR)
    elif msg_id == M.MAVLINK_MSG_ID_SYSTEM_TIME:
        yield system_time(mav, snap.boot_us)
    elif msg_id == M.MAVLINK_MSG_ID_DEBUG_FLOAT_ARRAY:
        time_us = max(0, round(v["time_s"] * 1e6))
        for part, names in enumerate(TELEM_PARTS):
            data = [float(v.get(c, math.nan)) for c in names]  # NaN: not recorded by the law
            data += [0.0] * (_ARRAY_SIZE - len(data))
            yield mav.debug_float_array_encode(
                time_us, TELEM_ARRAY_NAME.encode(), TELEM_ARRAY_ID + part, data
            )


def system_time(mav: mavlink2.MAVLink, boot_us: int) -> mavlink2.MAVLink_message:
    """SYSTEM_TIME: Unix time now and the vehicle's boot time.

    Parameters
    ----------
    mav : MAVLink
        The encoder.
    boot_us : int
        Time since the vehicle's boot, us.

    Returns
    -------
    MAVLink_message
    """
    return mav.system_time_encode(int(time.time() * 1e6), (boot_us // 1000) % (2**32))


#: PROTOCOL_VERSION (id 300, https://mavlink.io/en/guide/mavlink_version.html) is not in
#: pymavlink's dialects: its id, CRC extra and payload length from the MAVLink definition.
PROTOCOL_VERSION_ID = 300
_PROTOCOL_VERSION_CRC_EXTRA = 217


class ProtocolVersion(mavlink2.MAVLink_message):
    """PROTOCOL_VERSION: MAVLink 2 spoken (version, min and max 200), no version hashes.

    Parameters
    ----------
    version, min_version, max_version : int
        MAVLink versions times 100.
    """

    id = PROTOCOL_VERSION_ID
    msgname = "PROTOCOL_VERSION"
    fieldnames = ["version", "min_version", "max_version", "spec_version_hash",
                  "library_version_hash"]

    def __init__(self, version: int = 200, min_version: int = 200,
                 max_version: int = 200) -> None:
        super().__init__(PROTOCOL_VERSION_ID, self.msgname)
        self._fieldnames = self.fieldnames
        self.version = version
        self.min_version = min_version
        self.max_version = max_version
        self.spec_version_hash = [0] * 8
        self.library_version_hash = [0] * 8

    def pack(self, mav: mavlink2.MAVLink, force_mavlink1: bool = False) -> bytes:
        """The message's bytes for the encoder ``mav`` (always MAVLink 2: the message has
        an id above 255, ``force_mavlink1`` is ignored)."""
        payload = struct.pack("<HHH8B8B", self.version, self.min_version, self.max_version,
                              *self.spec_version_hash, *self.library_version_hash)
        return self._pack(mav, _PROTOCOL_VERSION_CRC_EXTRA, payload, force_mavlink1=False)


def telem_row_from_array(msg: mavlink2.MAVLink_message) -> dict[str, float] | None:
    """Decode one part of a ``TELEM`` row into named columns (None if not one).

    Parameters
    ----------
    msg : MAVLink_message
        A received message.

    Returns
    -------
    dict of str to float or None
        ``time_s`` and the values of the part's columns (:data:`TELEM_PARTS`).
    """
    if msg.get_type() != "DEBUG_FLOAT_ARRAY":
        return None
    part = msg.array_id - TELEM_ARRAY_ID
    name = msg.name.decode("ascii", "replace") if isinstance(msg.name, bytes) else msg.name
    if name != TELEM_ARRAY_NAME or not 0 <= part < len(TELEM_PARTS):
        return None
    row = {"time_s": msg.time_usec * 1e-6}
    row.update(zip(TELEM_PARTS[part], (float(x) for x in msg.data), strict=False))
    return row


def join_telem_rows(messages: Iterable[mavlink2.MAVLink_message]) -> list[dict[str, float]]:
    """Whole ``TELEM`` rows from received messages: the parts of each frame joined, frames
    with a part missing left out, in order of arrival.

    Parameters
    ----------
    messages : iterable of MAVLink_message
        Received messages (any types; only the TELEM parts are used).

    Returns
    -------
    list of dict of str to float
        ``time_s`` and every :data:`TELEM_ARRAY_COLUMNS` value, one per frame.
    """
    rows: dict[float, dict[str, float]] = {}
    for msg in messages:
        part = telem_row_from_array(msg)
        if part is not None:
            rows.setdefault(part["time_s"], {}).update(part)
    return [row for row in rows.values() if len(row) == len(TELEM_ARRAY_COLUMNS) + 1]
