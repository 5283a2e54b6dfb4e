"""ODOMETRY and HIL_STATE_QUATERNION: the simulator's state samples, to and from the wire.

ODOMETRY is the control-grade sample (local NED position, attitude quaternion, body velocity
RELATIVE TO THE WATER, body rates, session in reset_counter); HIL_STATE_QUATERNION carries the
same instant in global terms for loggers and ground stations. Pure functions; see
docs/hil-interface.md sections 5, 6 and 12 for fields, frames and quantisation.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from pymavlink.dialects.v20 import common as mavlink

from autopilot.geo import GeoOrigin, geodetic_to_ned, make_origin, ned_to_geodetic
from autopilot.records import NavInput
from firmware_iface.attitude import euler_from_quaternion, gravity_specific_force_body, quaternion_from_euler
from firmware_iface.hil_contract import DEFAULT_HOME, Home
from firmware_iface.hil_decoding import (
    MAX_TIME_USEC,
    DecodeCounters,
    Decoded,
    checked_time_usec,
    count_result,
    never_raises,
)

UNKNOWN_COVARIANCE = (math.nan,) + (0.0,) * 20   # MAVLink: NaN in element 0 = covariance unknown
ODOMETRY_QUALITY_GOOD = 100
ODOMETRY_QUALITY_FAILED = -1


@dataclass(frozen=True, slots=True)
class StateSample:
    """A decoded ODOMETRY: the autopilot's input record plus the simulator session it came from.
    A change of `session` (ODOMETRY.reset_counter), or time going backwards, means a new stream."""

    nav: NavInput
    session: int


@dataclass(frozen=True, slots=True)
class StateLimits:
    """Plausibility bounds of an inbound state sample; a sample outside them is refused."""

    max_horizontal_m: float = 100_000.0   # float32 keeps <= 1 cm resolution out to 131 km
    min_depth_m: float = -20.0
    max_depth_m: float = 6_000.0
    max_speed_m_s: float = 15.0
    max_rate_rad_s: float = 6.0
    quaternion_norm_tolerance: float = 1e-3


DEFAULT_STATE_LIMITS = StateLimits()


def odometry_from_snapshot(snap, session: int) -> mavlink.MAVLink_odometry_message:
    """ODOMETRY for one plant snapshot (duck-typed hil_sim.plant.PlantSnapshot).

    Position: local NED about home (x north, y east, z depth), m. Attitude: body FRD -> NED
    quaternion. Velocity: body FRD, RELATIVE TO THE WATER (u, v, w water), m/s. Rates: body p, q, r,
    rad/s. `session` (0..255) goes in reset_counter. Non-finite values are sent as they are (the
    receiver refuses them), so a fault can be reproduced on the wire.
    """
    t_us = checked_time_usec(snap.t_us)
    if isinstance(session, bool) or not isinstance(session, int) or not 0 <= session <= 255:
        raise ValueError(f"session must be an integer 0..255, got {session!r}")
    return mavlink.MAVLink_odometry_message(
        time_usec=t_us,
        frame_id=mavlink.MAV_FRAME_LOCAL_NED,
        child_frame_id=mavlink.MAV_FRAME_BODY_FRD,
        x=float(snap.north_m), y=float(snap.east_m), z=float(snap.depth_m),
        q=list(quaternion_from_euler(snap.roll_rad, snap.pitch_rad, snap.heading_rad)),
        vx=float(snap.u_water_m_s), vy=float(snap.v_water_m_s), vz=float(snap.w_water_m_s),
        rollspeed=float(snap.p_rad_s), pitchspeed=float(snap.q_rad_s), yawspeed=float(snap.r_rad_s),
        pose_covariance=list(UNKNOWN_COVARIANCE),
        velocity_covariance=list(UNKNOWN_COVARIANCE),
        reset_counter=session,
        estimator_type=mavlink.MAV_ESTIMATOR_TYPE_NAIVE,
        quality=ODOMETRY_QUALITY_GOOD,
    )


@never_raises
def decode_odometry(msg, limits: StateLimits = DEFAULT_STATE_LIMITS) -> Decoded:
    """ODOMETRY -> (StateSample, None), or (None, reason) if the sample cannot be trusted."""
    if getattr(msg, "get_type", lambda: None)() != "ODOMETRY":
        return None, "wrong_message"
    if msg.frame_id != mavlink.MAV_FRAME_LOCAL_NED:
        return None, "frame_id"
    if msg.child_frame_id != mavlink.MAV_FRAME_BODY_FRD:
        return None, "child_frame_id"
    if msg.quality == ODOMETRY_QUALITY_FAILED:
        return None, "quality_failed"
    if msg.time_usec > MAX_TIME_USEC:
        return None, "range.time_usec"
    q = msg.q
    named = (("x", msg.x), ("y", msg.y), ("z", msg.z), ("q[0]", q[0]), ("q[1]", q[1]), ("q[2]", q[2]),
             ("q[3]", q[3]), ("vx", msg.vx), ("vy", msg.vy), ("vz", msg.vz), ("rollspeed", msg.rollspeed),
             ("pitchspeed", msg.pitchspeed), ("yawspeed", msg.yawspeed))
    for name, value in named:
        if not math.isfinite(value):
            return None, f"non_finite.{name}"
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if abs(norm - 1.0) > limits.quaternion_norm_tolerance:
        return None, "quaternion_norm"
    bounds = (("x", msg.x, -limits.max_horizontal_m, limits.max_horizontal_m),
              ("y", msg.y, -limits.max_horizontal_m, limits.max_horizontal_m),
              ("z", msg.z, limits.min_depth_m, limits.max_depth_m),
              ("vx", msg.vx, -limits.max_speed_m_s, limits.max_speed_m_s),
              ("vy", msg.vy, -limits.max_speed_m_s, limits.max_speed_m_s),
              ("vz", msg.vz, -limits.max_speed_m_s, limits.max_speed_m_s),
              ("rollspeed", msg.rollspeed, -limits.max_rate_rad_s, limits.max_rate_rad_s),
              ("pitchspeed", msg.pitchspeed, -limits.max_rate_rad_s, limits.max_rate_rad_s),
              ("yawspeed", msg.yawspeed, -limits.max_rate_rad_s, limits.max_rate_rad_s))
    for name, value, low, high in bounds:
        if not low <= value <= high:
            return None, f"range.{name}"
    roll, pitch, heading = euler_from_quaternion(q[0], q[1], q[2], q[3])
    nav = NavInput(
        t_us=int(msg.time_usec),
        north_m=msg.x, east_m=msg.y, depth_m=msg.z,
        roll_rad=roll, pitch_rad=pitch, heading_rad=heading,
        u_m_s=msg.vx, v_m_s=msg.vy, w_m_s=msg.vz,
        p_rad_s=msg.rollspeed, q_rad_s=msg.pitchspeed, r_rad_s=msg.yawspeed,
    )
    return StateSample(nav=nav, session=int(msg.reset_counter)), None


@dataclass(frozen=True, slots=True)
class GlobalState:
    """A decoded HIL_STATE_QUATERNION, back in the local frame (for loggers, tests, ground tools)."""

    t_us: int
    north_m: float
    east_m: float
    depth_m: float
    roll_rad: float
    pitch_rad: float
    heading_rad: float
    p_rad_s: float
    q_rad_s: float
    r_rad_s: float
    vn_m_s: float
    ve_m_s: float
    vd_m_s: float
    water_speed_m_s: float


def _clip_int(value: float, low: int, high: int) -> int:
    """Round to nearest and saturate at the wire type's range; NaN has no integer and sends 0."""
    if math.isnan(value):
        return 0
    if math.isinf(value):
        return high if value > 0 else low
    return int(max(low, min(high, round(value))))


@lru_cache(maxsize=8)
def _origin(home: Home) -> GeoOrigin:
    return make_origin(home.lat_deg, home.lon_deg, home.alt_m)


def hil_state_quaternion_from_snapshot(snap, home: Home = DEFAULT_HOME) -> mavlink.MAVLink_hil_state_quaternion_message:
    """HIL_STATE_QUATERNION for one snapshot: geodetic position about `home`, GROUND velocity NED,
    true_airspeed = ind_airspeed = speed through the water, accelerations = gravity reaction only.
    Integer fields are rounded to nearest and saturated at their wire range (NaN sends 0)."""
    t_us = checked_time_usec(snap.t_us)
    lat_deg, lon_deg, alt_m = ned_to_geodetic(_origin(home), snap.north_m, snap.east_m, snap.depth_m)
    water_speed = math.sqrt(snap.u_water_m_s ** 2 + snap.v_water_m_s ** 2 + snap.w_water_m_s ** 2)
    fx, fy, fz = gravity_specific_force_body(snap.roll_rad, snap.pitch_rad)
    mg_per_m_s2 = 1000.0 / 9.80665
    int32, int16 = (-(1 << 31), (1 << 31) - 1), (-(1 << 15), (1 << 15) - 1)
    return mavlink.MAVLink_hil_state_quaternion_message(
        time_usec=t_us,
        attitude_quaternion=list(quaternion_from_euler(snap.roll_rad, snap.pitch_rad, snap.heading_rad)),
        rollspeed=float(snap.p_rad_s), pitchspeed=float(snap.q_rad_s), yawspeed=float(snap.r_rad_s),
        lat=_clip_int(lat_deg * 1e7, *int32), lon=_clip_int(lon_deg * 1e7, *int32),
        alt=_clip_int(alt_m * 1000.0, *int32),
        vx=_clip_int(snap.vn_m_s * 100.0, *int16), vy=_clip_int(snap.ve_m_s * 100.0, *int16),
        vz=_clip_int(snap.vd_m_s * 100.0, *int16),
        ind_airspeed=_clip_int(water_speed * 100.0, 0, 65535),
        true_airspeed=_clip_int(water_speed * 100.0, 0, 65535),
        xacc=_clip_int(fx * mg_per_m_s2, *int16), yacc=_clip_int(fy * mg_per_m_s2, *int16),
        zacc=_clip_int(fz * mg_per_m_s2, *int16),
    )


@never_raises
def decode_hil_state_quaternion(msg, home: Home = DEFAULT_HOME) -> Decoded:
    """HIL_STATE_QUATERNION -> (GlobalState, None), or (None, reason)."""
    if getattr(msg, "get_type", lambda: None)() != "HIL_STATE_QUATERNION":
        return None, "wrong_message"
    q = msg.attitude_quaternion
    named = (("attitude_quaternion[0]", q[0]), ("attitude_quaternion[1]", q[1]),
             ("attitude_quaternion[2]", q[2]), ("attitude_quaternion[3]", q[3]),
             ("rollspeed", msg.rollspeed), ("pitchspeed", msg.pitchspeed), ("yawspeed", msg.yawspeed))
    for name, value in named:
        if not math.isfinite(value):
            return None, f"non_finite.{name}"
    norm = math.sqrt(sum(c * c for c in q))
    if abs(norm - 1.0) > DEFAULT_STATE_LIMITS.quaternion_norm_tolerance:
        return None, "quaternion_norm"
    roll, pitch, heading = euler_from_quaternion(q[0], q[1], q[2], q[3])
    north_m, east_m, depth_m = geodetic_to_ned(_origin(home), msg.lat * 1e-7, msg.lon * 1e-7, msg.alt * 1e-3)
    return GlobalState(
        t_us=int(msg.time_usec), north_m=north_m, east_m=east_m, depth_m=depth_m,
        roll_rad=roll, pitch_rad=pitch, heading_rad=heading,
        p_rad_s=msg.rollspeed, q_rad_s=msg.pitchspeed, r_rad_s=msg.yawspeed,
        vn_m_s=msg.vx * 0.01, ve_m_s=msg.vy * 0.01, vd_m_s=msg.vz * 0.01,
        water_speed_m_s=msg.true_airspeed * 0.01,
    ), None


class StateDecoder:
    """`decode_odometry` with counts: `decode(msg) -> StateSample | None`."""

    def __init__(self, limits: StateLimits = DEFAULT_STATE_LIMITS) -> None:
        self.limits = limits
        self.counters = DecodeCounters()

    def decode(self, msg) -> StateSample | None:
        sample, reason = decode_odometry(msg, self.limits)
        count_result(self.counters, reason)
        return sample
