"""Ground-station telemetry: pure builders from the autopilot's records, and the rate table.

Builders take NavInput (SI, NED about home, body velocities through the water), FrameInfo, ActuatorCommand
and the executive's stats_snapshot() and return pymavlink messages. Field conventions:
- ATTITUDE: roll, pitch, yaw (rad, yaw in (-pi, pi]) and body rates p, q, r (rad/s).
- GLOBAL_POSITION_INT: lat/lon degE7 about home (autopilot.geo), alt = mm on home's datum
  (home alt - depth), relative_alt = -depth in mm (negative under water), vx/vy/vz = NED velocity through
  the water in cm/s (the vehicle has no current estimate), hdg = heading in cdeg 0..35999.
- LOCAL_POSITION_NED: x north, y east, z = depth (m, down positive), vx/vy/vz as above in m/s.
- VFR_HUD: airspeed = surge u through the water, groundspeed = horizontal speed through the water,
  heading deg 0..359, throttle = |rpm| / rpm_max in % (0..100), alt = home alt - depth (m), climb = -vz.
- NAV_CONTROLLER_OUTPUT: xtrack_error = d1 (m, + right of the leg), alt_error = d2 (m, + above the leg),
  nav_bearing = psi_com, target_bearing = psi0 (the leg's course), both deg 0..359, nav_pitch = theta_com
  (deg), nav_roll = 0 (roll is not commanded), wp_dist = 3D distance to the waypoint ending the active leg
  (m, saturated at 65535), aspd_error = u_com - u (m/s).
- SYS_STATUS: control sensors (rate, attitude, yaw, depth, track, motor outputs) and the state stream
  (MAV_SYS_STATUS_SENSOR_EXTERNAL_GROUND_TRUTH: in HIL the simulator's state) are present and enabled,
  healthy unless in failsafe; load = the executive's median frame compute / period (permille); no battery
  (voltage UINT16_MAX, current -1, remaining -1); drop_rate_comm and errors_comm from the GCS link's
  counters; errors_count1 = inputs refused by the GCS protocols (saturated at 65535).
- ESTIMATOR_STATUS (only while the navigation filter runs, sensor mode): flags from the filter's health
  flags (estimator_flags below), pos_horiz_accuracy = sqrt(2 P) m with P the filter's per-axis position
  variance (the horizontal one-sigma radius, as PX4's eph; frames.csv nav_pos_sigma_m is sqrt(P)),
  pos_vert_accuracy = the depth filter's one-sigma m; the test ratios are not reported (0: the estimate
  record carries no innovations); time_usec = µs since the service started.
- Executive timing as NAMED_VALUE_FLOAT (µs): EX_JIT_P50, EX_JIT_P99, EX_JIT_MAX (release jitter),
  EX_CPU_P50, EX_CPU_MAX (frame compute); NAMED_VALUE_INT: EX_FRAMES, EX_OVERRUN, EX_SKIPS.
Integer fields are rounded and saturated to their wire type (a non-finite input gives the field's
"unknown" value), so no builder can raise on pack.

Rates (`RATE_TABLE`), in µs of the clock passed to the service (wall time, so a lockstep run faster than
real time decimates its frames instead of flooding the ground station). A message with period P is due
from P/4 before its slot, so 2 Hz frames with jitter still meet a 2 Hz row each frame; a late row is
sent once and rescheduled from now (no burst).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

from autopilot.geo import GeoOrigin, ned_to_geodetic
from autopilot.nav.health import AHRS_LOST, DEPTH_LOST, DIVERGED, DVL_LOST, FIX_LOST, NOT_READY
from firmware_iface.hil_commands import AutopilotMode, autopilot_heartbeat

INT16 = (-32768, 32767)
UINT16 = (0, 65535)
INT32 = (-(1 << 31), (1 << 31) - 1)
UNKNOWN_UINT16 = 65535


@dataclass(frozen=True, slots=True)
class TelemetryRate:
    """One row of the rate table: what, how often (µs), why that rate; `per_frame` rows need the
    frame's records (sent from publish), the others are sent from poll as well."""

    name: str
    period_us: int
    note: str
    per_frame: bool = False


RATE_TABLE = (
    TelemetryRate("HEARTBEAT", 1_000_000, "identity, mode, arming (1 Hz is what ground stations time out on)"),
    TelemetryRate("SYS_STATUS", 1_000_000, "health, load, link errors"),
    TelemetryRate("ATTITUDE", 500_000, "every 2 Hz frame", per_frame=True),
    TelemetryRate("GLOBAL_POSITION_INT", 500_000, "every frame: the map position", per_frame=True),
    TelemetryRate("LOCAL_POSITION_NED", 500_000, "every frame: NED about home", per_frame=True),
    TelemetryRate("VFR_HUD", 500_000, "every frame: speed, heading, throttle, depth", per_frame=True),
    TelemetryRate("NAV_CONTROLLER_OUTPUT", 500_000, "every frame: d1, d2, psi_com, psi0, wp_dist", per_frame=True),
    TelemetryRate("MISSION_CURRENT", 1_000_000, "and at once when the current item changes"),
    TelemetryRate("EXECUTIVE_TIMING", 1_000_000, "NAMED_VALUE_FLOAT / _INT EX_*", per_frame=True),
    TelemetryRate("ESTIMATOR_STATUS", 1_000_000, "navigation health and accuracy, while the filter runs",
                  per_frame=True),
    TelemetryRate("HOME_POSITION", 5_000_000, "so a ground station plans about the vehicle's home"),
    TelemetryRate("EXTENDED_SYS_STATE", 1_000_000, "landed_state (MAVSDK's in_air); and at once on a mode change"),
)


class RateScheduler:
    """Which rows of a rate table are due at `now_us`; drift-free, no bursts after a gap."""

    def __init__(self, rows=RATE_TABLE) -> None:
        self.rows = tuple(rows)
        self._next_us: dict[str, int | None] = {row.name: None for row in self.rows}

    def due(self, now_us: int) -> list[str]:
        """Names due now (each is then scheduled one period later)."""
        names = []
        for row in self.rows:
            nxt = self._next_us[row.name]
            if nxt is not None and now_us < nxt - row.period_us // 4:
                continue
            names.append(row.name)
            nxt = now_us + row.period_us if nxt is None else nxt + row.period_us
            if nxt - row.period_us // 4 <= now_us:     # more than a period late: restart from now
                nxt = now_us + row.period_us
            self._next_us[row.name] = nxt
        return names


# ---- number conversions at the wire -------------------------------------------------------------
def _sat_int(value: float, bounds: tuple[int, int], unknown: int) -> int:
    if not math.isfinite(value):
        return unknown
    return int(max(bounds[0], min(bounds[1], round(value))))


def _compass(angle_rad: float, per_deg: int = 1) -> int:
    """Angle as a compass value 0 .. 360*per_deg - 1 (rounded; 0 for a non-finite angle)."""
    if not math.isfinite(angle_rad):
        return 0
    full = 360 * per_deg
    return int(round(math.degrees(angle_rad) % 360.0 * per_deg)) % full


def time_boot_ms(now_us: int, boot_us: int) -> int:
    """Milliseconds since the service started, wrapped to uint32 as the field is."""
    return ((now_us - boot_us) // 1000) & 0xFFFFFFFF


def _cos_sin(angle_rad: float) -> tuple[float, float]:
    if not math.isfinite(angle_rad):
        return math.nan, math.nan
    return math.cos(angle_rad), math.sin(angle_rad)


def _wrap_pi(angle_rad: float) -> float:
    c, s = _cos_sin(angle_rad)
    return math.atan2(s, c) if math.isfinite(c) else math.nan


def velocity_ned_m_s(nav) -> tuple[float, float, float]:
    """(vn, ve, vd) of the body velocity (u, v, w) rotated by roll, pitch, heading (ZYX); NaN for a
    non-finite input."""
    cf, sf = _cos_sin(nav.roll_rad)
    ct, st = _cos_sin(nav.pitch_rad)
    cp, sp = _cos_sin(nav.heading_rad)
    u, v, w = nav.u_m_s, nav.v_m_s, nav.w_m_s
    vn = cp * ct * u + (cp * st * sf - sp * cf) * v + (cp * st * cf + sp * sf) * w
    ve = sp * ct * u + (sp * st * sf + cp * cf) * v + (sp * st * cf - cp * sf) * w
    vd = -st * u + ct * sf * v + ct * cf * w
    return vn, ve, vd


# ---- builders ---------------------------------------------------------------------------------
def heartbeat_message(mode: AutopilotMode, armed: bool):
    """HEARTBEAT on the GCS link: the same as on the HIL link (hil_commands.autopilot_heartbeat), so both
    links name one vehicle: MAV_TYPE_SUBMARINE, MAV_AUTOPILOT_GENERIC (a full MAVLink autopilot; not
    ARDUPILOTMEGA, whose ArduSub modes and parameters ground stations would then assume), base_mode
    HIL | CUSTOM_MODE (| SAFETY_ARMED, | AUTO | STABILIZE in MISSION and HOLD), custom_mode in PX4's
    layout with the contract's AutopilotMode in bits 0-7 (hil_commands.custom_mode_of; the table is in
    docs/ground-station.md §3.1)."""
    return autopilot_heartbeat(mode, armed=armed)


UNDER_WAY_MODES = (AutopilotMode.MISSION, AutopilotMode.HOLD)


def extended_sys_state_message(mode: AutopilotMode):
    """EXTENDED_SYS_STATE. A submarine's landed_state: IN_AIR while under way (the laws steer: MISSION,
    HOLD), ON_GROUND at rest (propeller stopped: STANDBY, COMPLETE, FAILSAFE, SURFACE); vtol_state
    UNDEFINED. MAVSDK's in_air is landed_state IN_AIR."""
    landed = (mavlink.MAV_LANDED_STATE_IN_AIR if AutopilotMode(mode) in UNDER_WAY_MODES
              else mavlink.MAV_LANDED_STATE_ON_GROUND)
    return mavlink.MAVLink_extended_sys_state_message(vtol_state=mavlink.MAV_VTOL_STATE_UNDEFINED,
                                                      landed_state=landed)


def attitude_message(t_ms: int, nav):
    """ATTITUDE from a NavInput."""
    return mavlink.MAVLink_attitude_message(time_boot_ms=t_ms, roll=nav.roll_rad, pitch=nav.pitch_rad,
                                            yaw=_wrap_pi(nav.heading_rad),
                                            rollspeed=nav.p_rad_s, pitchspeed=nav.q_rad_s, yawspeed=nav.r_rad_s)


def global_position_int_message(t_ms: int, nav, home: GeoOrigin):
    """GLOBAL_POSITION_INT: position about home, depth as negative relative_alt (mm)."""
    lat, lon, alt = ned_to_geodetic(home, nav.north_m, nav.east_m, nav.depth_m)
    vn, ve, vd = velocity_ned_m_s(nav)
    return mavlink.MAVLink_global_position_int_message(
        time_boot_ms=t_ms, lat=_sat_int(lat * 1e7, INT32, 0), lon=_sat_int(lon * 1e7, INT32, 0),
        alt=_sat_int(alt * 1000.0, INT32, 0), relative_alt=_sat_int(-nav.depth_m * 1000.0, INT32, 0),
        vx=_sat_int(vn * 100.0, INT16, 0), vy=_sat_int(ve * 100.0, INT16, 0), vz=_sat_int(vd * 100.0, INT16, 0),
        hdg=_compass(nav.heading_rad, 100) if math.isfinite(nav.heading_rad) else UNKNOWN_UINT16)


def local_position_ned_message(t_ms: int, nav):
    """LOCAL_POSITION_NED: x north, y east, z = depth (down), velocities through the water."""
    vn, ve, vd = velocity_ned_m_s(nav)
    return mavlink.MAVLink_local_position_ned_message(time_boot_ms=t_ms, x=nav.north_m, y=nav.east_m, z=nav.depth_m,
                                                      vx=vn, vy=ve, vz=vd)


def vfr_hud_message(nav, cmd, home: GeoOrigin, rpm_max: float):
    """VFR_HUD: speed through the water, heading, propeller as throttle %, altitude on home's datum."""
    vn, ve, vd = velocity_ned_m_s(nav)
    throttle = abs(cmd.propeller_rpm) / rpm_max * 100.0 if cmd is not None and rpm_max > 0 else 0.0
    return mavlink.MAVLink_vfr_hud_message(
        airspeed=nav.u_m_s, groundspeed=math.hypot(vn, ve),
        heading=_compass(nav.heading_rad),
        throttle=_sat_int(throttle, (0, 100), 0), alt=home.alt_m - nav.depth_m, climb=-vd)


def nav_controller_output_message(nav, info, target_wp):
    """NAV_CONTROLLER_OUTPUT from the frame's FrameInfo; `target_wp` is the Waypoint ending the
    active leg (None when unknown: wp_dist 0)."""
    if target_wp is not None:
        dist = math.sqrt((target_wp.north_m - nav.north_m) ** 2 + (target_wp.east_m - nav.east_m) ** 2
                         + (target_wp.depth_m - nav.depth_m) ** 2)
    else:
        dist = 0.0
    return mavlink.MAVLink_nav_controller_output_message(
        nav_roll=0.0, nav_pitch=math.degrees(info.theta_com_rad),
        nav_bearing=_compass(info.psi_com_rad), target_bearing=_compass(info.psi0_rad),
        wp_dist=_sat_int(dist, UINT16, 0), alt_error=info.d2_m, aspd_error=info.u_com_m_s - nav.u_m_s,
        xtrack_error=info.d1_m)


CONTROL_SENSORS = (mavlink.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
                   | mavlink.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION | mavlink.MAV_SYS_STATUS_SENSOR_YAW_POSITION
                   | mavlink.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
                   | mavlink.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL | mavlink.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
                   | mavlink.MAV_SYS_STATUS_SENSOR_EXTERNAL_GROUND_TRUTH)


def sys_status_message(*, healthy: bool, load_permille: float, drop_rate_cpercent: float, errors_comm: int,
                       refused_inputs: int):
    """SYS_STATUS (see the module docstring for what each field carries)."""
    return mavlink.MAVLink_sys_status_message(
        onboard_control_sensors_present=CONTROL_SENSORS, onboard_control_sensors_enabled=CONTROL_SENSORS,
        onboard_control_sensors_health=CONTROL_SENSORS if healthy else 0,
        load=_sat_int(load_permille, UINT16, 0), voltage_battery=UNKNOWN_UINT16, current_battery=-1,
        battery_remaining=-1, drop_rate_comm=_sat_int(drop_rate_cpercent, (0, 10000), 0),
        errors_comm=_sat_int(errors_comm, UINT16, 0), errors_count1=_sat_int(refused_inputs, UINT16, 0),
        errors_count2=0, errors_count3=0, errors_count4=0)


def home_position_message(home: GeoOrigin, t_us: int):
    """HOME_POSITION: the NED origin (local x, y, z = 0; identity quaternion)."""
    return mavlink.MAVLink_home_position_message(
        latitude=_sat_int(home.lat_deg * 1e7, INT32, 0), longitude=_sat_int(home.lon_deg * 1e7, INT32, 0),
        altitude=_sat_int(home.alt_m * 1000.0, INT32, 0), x=0.0, y=0.0, z=0.0, q=[1.0, 0.0, 0.0, 0.0],
        approach_x=0.0, approach_y=0.0, approach_z=0.0, time_usec=max(0, t_us))


def estimator_flags(nav_flags: int, fix_rejected: bool = False) -> int:
    """ESTIMATOR_STATUS_FLAGS from the filter's health flags (autopilot/nav/health.py): none before the
    filter is ready; attitude unless AHRS_LOST; horizontal and vertical velocity unless DVL_LOST or
    AHRS_LOST (the DVL measures in the body frame); relative horizontal position (and its prediction)
    while the velocity is good and the position has not DIVERGED; absolute as well unless FIX_LOST;
    vertical position unless DEPTH_LOST; GPS_GLITCH when a position fix was refused since the last report."""
    if nav_flags & NOT_READY:
        return 0
    out = 0
    if not nav_flags & AHRS_LOST:
        out |= mavlink.ESTIMATOR_ATTITUDE
    velocity = not nav_flags & (DVL_LOST | AHRS_LOST)
    if velocity:
        out |= mavlink.ESTIMATOR_VELOCITY_HORIZ | mavlink.ESTIMATOR_VELOCITY_VERT
    if velocity and not nav_flags & DIVERGED:
        out |= mavlink.ESTIMATOR_POS_HORIZ_REL | mavlink.ESTIMATOR_PRED_POS_HORIZ_REL
        if not nav_flags & FIX_LOST:
            out |= mavlink.ESTIMATOR_POS_HORIZ_ABS | mavlink.ESTIMATOR_PRED_POS_HORIZ_ABS
    if not nav_flags & DEPTH_LOST:
        out |= mavlink.ESTIMATOR_POS_VERT_ABS
    if fix_rejected:
        out |= mavlink.ESTIMATOR_GPS_GLITCH
    return out


def estimator_status_message(t_us: int, estimate, depth_sigma_m: float, fix_rejected: bool = False):
    """ESTIMATOR_STATUS from a NavEstimate (autopilot/nav/estimate.py) and the depth filter's one-sigma
    (see the module docstring); a non-finite accuracy goes out as NaN."""
    var = estimate.pos_var_m2
    horiz = math.sqrt(2.0 * var) if math.isfinite(var) and var >= 0 else math.nan
    return mavlink.MAVLink_estimator_status_message(
        time_usec=max(0, int(t_us)), flags=estimator_flags(int(estimate.flags), fix_rejected),
        vel_ratio=0.0, pos_horiz_ratio=0.0, pos_vert_ratio=0.0, mag_ratio=0.0, hagl_ratio=0.0, tas_ratio=0.0,
        pos_horiz_accuracy=horiz, pos_vert_accuracy=depth_sigma_m if math.isfinite(depth_sigma_m) else math.nan)


TIMING_FLOATS = (("EX_JIT_P50", "jitter_us", "p50"), ("EX_JIT_P99", "jitter_us", "p99"),
                 ("EX_JIT_MAX", "jitter_us", "max"), ("EX_CPU_P50", "frame_us", "p50"),
                 ("EX_CPU_MAX", "frame_us", "max"))
TIMING_INTS = (("EX_FRAMES", "frames"), ("EX_OVERRUN", "overruns"), ("EX_SKIPS", "skips"))


def timing_messages(t_ms: int, timing: dict) -> list:
    """NAMED_VALUE_FLOAT / NAMED_VALUE_INT of an Executive.stats_snapshot() (keys as documented there)."""
    out = [mavlink.MAVLink_named_value_float_message(time_boot_ms=t_ms, name=name.encode("ascii"),
                                                     value=float(timing[group][key]))
           for name, group, key in TIMING_FLOATS]
    out += [mavlink.MAVLink_named_value_int_message(time_boot_ms=t_ms, name=name.encode("ascii"),
                                                    value=_sat_int(float(timing[key]), INT32, 0))
            for name, key in TIMING_INTS]
    return out


def load_permille(timing: dict | None) -> float:
    """Median frame compute over the frame period, in permille (0 without timing)."""
    if not timing or not timing["period_us"]:
        return 0.0
    return 1000.0 * float(timing["frame_us"]["p50"]) / float(timing["period_us"])


FLIGHT_SW_VERSION = (0 << 24) | (1 << 16) | (0 << 8) | mavlink.FIRMWARE_VERSION_TYPE_DEV   # 0.1.0 dev
CAPABILITIES = (mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
                | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT | mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
                | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE)


def autopilot_version_message():
    """AUTOPILOT_VERSION: MISSION_INT, legacy MISSION_ITEM, COMMAND_INT, MAVLink 2, parameters bytewise
    (all are REAL32, for which bytewise and C cast coincide: gcs_params);
    no fence or rally missions (so QGroundControl does not try to upload them)."""
    return mavlink.MAVLink_autopilot_version_message(
        capabilities=CAPABILITIES, flight_sw_version=FLIGHT_SW_VERSION, middleware_sw_version=0, os_sw_version=0,
        board_version=0, flight_custom_version=[0] * 8, middleware_custom_version=[0] * 8,
        os_custom_version=[0] * 8, vendor_id=0, product_id=0, uid=0)
