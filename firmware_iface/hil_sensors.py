"""Sensor samples on the HIL wire (docs/hil-interface.md, "Sensor mode"): encoders for the simulator,
decoders for the autopilot. Standard common-dialect MAVLink 2 only:

    AhrsSample   ATTITUDE           time_boot_ms = t_us / 1000 (samples are on the 10 ms grid), angles, rates
    DepthSample  SCALED_PRESSURE    press_abs = 1013.25 hPa + rho g depth (rho 1025 kg/m^3, g 9.80665)
    DvlSample    ODOMETRY           velocity only, child_frame_id BODY_FRD; frame_id LOCAL_FRD = bottom track
                                    (over the fixed seabed), BODY_FRD = water track; one message per track,
                                    velocity_covariance[0] = sigma^2; quality 100
    FixSample    GPS_INPUT          time_usec = the measurement time; gps_id 0 USBL, 1 GPS; lat/lon degE7
                                    about the contract's home; horiz_accuracy = the fix's 1-sigma per axis
    boundary     ODOMETRY           frame_id LOCAL_NED, every value NaN, quality 0, reset_counter = session:
                                    "every sample up to t_k has been sent; answer t_k"

No I/O, no clock. Decoders return (record, None) or (None, reason), never raising on what a peer sends.
"""
from __future__ import annotations

import math

from pymavlink.dialects.v20 import common as mavlink

from autopilot.geo import geodetic_to_ned, ned_to_geodetic
from autopilot.nav.samples import (
    FIX_GPS,
    FIX_USBL,
    AhrsSample,
    DepthSample,
    DvlSample,
    FixSample,
)
from firmware_iface.hil_contract import DEFAULT_HOME, Home
from firmware_iface.hil_decoding import checked_time_usec
from firmware_iface.hil_state import _origin

SURFACE_PRESSURE_HPA = 1013.25
SEAWATER_RHO_G_HPA_PER_M = 1025.0 * 9.80665 / 100.0
NAN = float("nan")
NAN_COV = [NAN] * 21
BOUNDARY_QUALITY = 0
DVL_QUALITY = 100
_NAN4 = [NAN] * 4


class SensorDecodeCounters:
    """Refusals by reason, and decoded samples by kind."""

    def __init__(self) -> None:
        self.refused: dict[str, int] = {}
        self.decoded: dict[str, int] = {}

    def count(self, kind: str, reason: str | None) -> None:
        table = self.decoded if reason is None else self.refused
        key = kind if reason is None else f"{kind}: {reason}"
        table[key] = table.get(key, 0) + 1


# ---- simulator side -------------------------------------------------------------------------------

def sensor_messages(sample, home: Home = DEFAULT_HOME) -> tuple:
    """The messages of one sensor sample (a DVL ping without bottom lock sends the water track only)."""
    kind = type(sample)
    if kind is AhrsSample:
        return (mavlink.MAVLink_attitude_message(
            time_boot_ms=sample.t_us // 1000, roll=sample.roll_rad, pitch=sample.pitch_rad, yaw=sample.heading_rad,
            rollspeed=sample.p_rad_s, pitchspeed=sample.q_rad_s, yawspeed=sample.r_rad_s),)
    if kind is DepthSample:
        return (mavlink.MAVLink_scaled_pressure_message(
            time_boot_ms=sample.t_us // 1000,
            press_abs=SURFACE_PRESSURE_HPA + SEAWATER_RHO_G_HPA_PER_M * sample.depth_m, press_diff=0.0,
            temperature=1500, temperature_press_diff=0),)
    if kind is DvlSample:
        out = []
        if sample.bottom_valid:
            out.append(_dvl(sample.t_us, mavlink.MAV_FRAME_LOCAL_FRD, sample.bt_u_m_s, sample.bt_v_m_s,
                            sample.bt_w_m_s))
        if sample.water_valid:
            out.append(_dvl(sample.t_us, mavlink.MAV_FRAME_BODY_FRD, sample.wt_u_m_s, sample.wt_v_m_s,
                            sample.wt_w_m_s))
        return tuple(out)
    if kind is FixSample:
        lat, lon, _ = ned_to_geodetic(_origin(home), sample.north_m, sample.east_m, 0.0)
        return (mavlink.MAVLink_gps_input_message(
            time_usec=checked_time_usec(sample.t_us), gps_id=sample.source,
            ignore_flags=(mavlink.GPS_INPUT_IGNORE_FLAG_ALT | mavlink.GPS_INPUT_IGNORE_FLAG_VEL_HORIZ
                          | mavlink.GPS_INPUT_IGNORE_FLAG_VEL_VERT | mavlink.GPS_INPUT_IGNORE_FLAG_SPEED_ACCURACY
                          | mavlink.GPS_INPUT_IGNORE_FLAG_VERTICAL_ACCURACY | mavlink.GPS_INPUT_IGNORE_FLAG_HDOP
                          | mavlink.GPS_INPUT_IGNORE_FLAG_VDOP),
            time_week_ms=0, time_week=0, fix_type=3, lat=round(lat * 1e7), lon=round(lon * 1e7),
            alt=0.0, hdop=0.0, vdop=0.0, vn=0.0, ve=0.0, vd=0.0, speed_accuracy=0.0,
            horiz_accuracy=sample.sigma_m, vert_accuracy=0.0, satellites_visible=0, yaw=0),)
    raise TypeError(f"not a sensor sample: {kind.__name__}")


def _dvl(t_us: int, frame: int, u: float, v: float, w: float):
    return mavlink.MAVLink_odometry_message(
        time_usec=checked_time_usec(t_us), frame_id=frame, child_frame_id=mavlink.MAV_FRAME_BODY_FRD,
        x=NAN, y=NAN, z=NAN, q=_NAN4, vx=u, vy=v, vz=w, rollspeed=NAN, pitchspeed=NAN, yawspeed=NAN,
        pose_covariance=NAN_COV, velocity_covariance=NAN_COV, reset_counter=0,
        estimator_type=mavlink.MAV_ESTIMATOR_TYPE_UNKNOWN, quality=DVL_QUALITY)


def boundary_message(t_us: int, session: int):
    """The frame boundary of sensor mode: every sample up to t_us has been sent."""
    return mavlink.MAVLink_odometry_message(
        time_usec=checked_time_usec(t_us), frame_id=mavlink.MAV_FRAME_LOCAL_NED,
        child_frame_id=mavlink.MAV_FRAME_BODY_FRD, x=NAN, y=NAN, z=NAN, q=_NAN4, vx=NAN, vy=NAN, vz=NAN,
        rollspeed=NAN, pitchspeed=NAN, yawspeed=NAN, pose_covariance=NAN_COV, velocity_covariance=NAN_COV,
        reset_counter=session, estimator_type=mavlink.MAV_ESTIMATOR_TYPE_UNKNOWN, quality=BOUNDARY_QUALITY)


# ---- autopilot side -------------------------------------------------------------------------------

def is_boundary(msg) -> bool:
    """An ODOMETRY that is sensor mode's boundary marker (not a navigation solution)."""
    return (msg.get_type() == "ODOMETRY" and msg.frame_id == mavlink.MAV_FRAME_LOCAL_NED
            and msg.quality == BOUNDARY_QUALITY and math.isnan(msg.x))


def is_dvl(msg) -> bool:
    return msg.get_type() == "ODOMETRY" and msg.frame_id in (mavlink.MAV_FRAME_LOCAL_FRD, mavlink.MAV_FRAME_BODY_FRD)


def _finite(*values) -> bool:
    return all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)


def decode_sensor(msg, home: Home = DEFAULT_HOME):
    """ATTITUDE / SCALED_PRESSURE / DVL ODOMETRY / GPS_INPUT -> (sample, None) or (None, reason).
    A DVL ODOMETRY gives a DvlSample with one track valid; the filter takes each on its own."""
    try:
        kind = msg.get_type()
        if kind == "ATTITUDE":
            values = (msg.roll, msg.pitch, msg.yaw, msg.rollspeed, msg.pitchspeed, msg.yawspeed)
            if not _finite(*values):
                return None, "non-finite attitude"
            return AhrsSample(int(msg.time_boot_ms) * 1000, *map(float, values)), None
        if kind == "SCALED_PRESSURE":
            if not _finite(msg.press_abs):
                return None, "non-finite pressure"
            depth = (float(msg.press_abs) - SURFACE_PRESSURE_HPA) / SEAWATER_RHO_G_HPA_PER_M
            if not -10.0 <= depth <= 11_000.0:
                return None, "depth out of range"
            return DepthSample(int(msg.time_boot_ms) * 1000, depth), None
        if kind == "ODOMETRY" and is_dvl(msg):
            if not _finite(msg.vx, msg.vy, msg.vz):
                return None, "non-finite DVL velocity"
            if max(abs(msg.vx), abs(msg.vy), abs(msg.vz)) > 20.0:
                return None, "DVL velocity out of range"
            t = checked_time_usec(msg.time_usec)
            v = (float(msg.vx), float(msg.vy), float(msg.vz))
            if msg.frame_id == mavlink.MAV_FRAME_LOCAL_FRD:
                return DvlSample(t, True, *v, False, 0.0, 0.0, 0.0), None
            return DvlSample(t, False, 0.0, 0.0, 0.0, True, *v), None
        if kind == "GPS_INPUT":
            if msg.gps_id not in (FIX_USBL, FIX_GPS):
                return None, "unknown fix source"
            sigma = msg.horiz_accuracy
            if not (_finite(sigma) and 0.0 < sigma < 1000.0):
                return None, "fix without a usable accuracy"
            north, east, _ = geodetic_to_ned(_origin(home), msg.lat * 1e-7, msg.lon * 1e-7, home.alt_m)
            if not (_finite(north, east) and abs(north) < 1e6 and abs(east) < 1e6):
                return None, "fix out of range"
            return FixSample(checked_time_usec(msg.time_usec), north, east, float(sigma), int(msg.gps_id)), None
    except (AttributeError, TypeError, ValueError, OverflowError) as exc:
        return None, f"malformed {type(exc).__name__}"
    return None, "not a sensor message"


def merge_dvl(samples: list) -> list:
    """Join a bottom-track and a water-track DvlSample of the same time stamp (as the simulator sends them,
    bottom first) into one ping; others pass unchanged."""
    out = []
    for s in samples:
        prev = out[-1] if out else None
        if type(s) is DvlSample and type(prev) is DvlSample and prev.t_us == s.t_us \
                and prev.bottom_valid and not prev.water_valid and s.water_valid:
            out[-1] = DvlSample(s.t_us, True, prev.bt_u_m_s, prev.bt_v_m_s, prev.bt_w_m_s, True,
                                s.wt_u_m_s, s.wt_v_m_s, s.wt_w_m_s)
        else:
            out.append(s)
    return out


def sensor_streams(*, ahrs_hz: float, dvl_hz: float, depth_hz: float, fix_hz: float, bottom_track: bool = True,
                   frame_hz: float = 2.0, signed: bool = False) -> tuple:
    """Sensor mode's simulator-to-autopilot streams for firmware_iface.bandwidth.budget (frame sizes from
    really encoding each message with non-zero content)."""
    from firmware_iface.bandwidth import SIM_TO_AUTOPILOT, Stream, frame_bytes

    ahrs = sensor_messages(AhrsSample(123_456_780_000, 0.01, -0.07, 1.2, 0.001, -0.002, 0.03))[0]
    depth = sensor_messages(DepthSample(123_456_780_000, 31.0))[0]
    dvl = sensor_messages(DvlSample(123_456_780_000, True, 1.5, 0.04, 0.01, True, 1.2, 0.03, 0.02))
    fix = sensor_messages(FixSample(123_456_780_000, 301.25, -12.5, 2.0, FIX_USBL))[0]
    rows = [("ATTITUDE", ahrs, ahrs_hz), ("SCALED_PRESSURE", depth, depth_hz),
            ("ODOMETRY (DVL water track)", dvl[1], dvl_hz), ("GPS_INPUT", fix, fix_hz),
            ("ODOMETRY (boundary)", boundary_message(123_456_780_000, 7), frame_hz)]
    if bottom_track:
        rows.append(("ODOMETRY (DVL bottom track)", dvl[0], dvl_hz))
    return tuple(Stream(name, SIM_TO_AUTOPILOT, frame_bytes(msg, signed=signed), float(rate))
                 for name, msg, rate in rows)
