"""Mission items beyond the plain waypoint, as the mission file and the ground-station upload read them.

- 16 NAV_WAYPOINT: param1 hold time (s; the vehicle circles, as for NAV_LOITER_TIME), param2 acceptance radius
  (m, 0 = automatic from the turn geometry, autopilot/waypoints.py); param3 and param4 are not used.
- 19 NAV_LOITER_TIME: param1 time to circle at the waypoint (s); param3 the circle's radius (m, + clockwise,
  - counter-clockwise, 0 or NaN = the LOIT_RAD_M parameter: autopilot/loiter.py); param2 and param4 not used.
- 178 DO_CHANGE_SPEED: param2 speed through the water (m/s; -1 or 0 = no change), from the preceding waypoint
  on (before the first waypoint: from the start); param1 (speed type) is not used: the vehicle only has a
  speed through the water. A speed beyond SPD_MAX_M_S is accepted here and clamped, with a finding, by
  autopilot/mission_checks.py.
NaN in an unused parameter is accepted (QGroundControl sends NaN for yaw). Each refusal is a MissionError
naming the parameter; the callers add the line or the item number.
"""
from __future__ import annotations

import math
from dataclasses import replace

from autopilot.mission import (MAX_ACCEPT_RADIUS_M, MAX_LEG_SPEED_M_S, MAX_LOITER_RADIUS_M, MAX_LOITER_S,
                               MissionError, Waypoint)

CMD_NAV_WAYPOINT = 16
CMD_NAV_LOITER_TIME = 19
CMD_DO_CHANGE_SPEED = 178
NAV_COMMANDS = (CMD_NAV_WAYPOINT, CMD_NAV_LOITER_TIME)


def waypoint_extras(command: int, param1: float, param2: float, param3: float = 0.0) -> dict:
    """Waypoint keyword fields (accept_radius_m, loiter_s, loiter_radius_m) of a NAV item; MissionError naming
    the parameter."""
    if command not in NAV_COMMANDS:
        raise MissionError(f"command {command} is not a waypoint command (16 or 19)")
    if not (math.isfinite(param1) and 0.0 <= param1 <= MAX_LOITER_S):
        what = "hold time" if command == CMD_NAV_WAYPOINT else "loiter time"
        raise MissionError(f"param1 ({what}) {param1!r} s is not a finite value in [0, {MAX_LOITER_S:g}]")
    radius = 0.0
    if command == CMD_NAV_WAYPOINT and not math.isnan(param2):
        if not (math.isfinite(param2) and 0.0 <= param2 <= MAX_ACCEPT_RADIUS_M):
            raise MissionError(f"param2 (acceptance radius) {param2!r} m is not a value in "
                               f"[0, {MAX_ACCEPT_RADIUS_M:g}]")
        radius = float(param2)
    loiter_radius = 0.0
    if command == CMD_NAV_LOITER_TIME and not math.isnan(param3):
        if not (math.isfinite(param3) and abs(param3) <= MAX_LOITER_RADIUS_M):
            raise MissionError(f"param3 (loiter radius) {param3!r} m is not a value in [-{MAX_LOITER_RADIUS_M:g}, "
                               f"{MAX_LOITER_RADIUS_M:g}]")
        loiter_radius = float(param3)
    return {"accept_radius_m": radius, "loiter_s": float(param1), "loiter_radius_m": loiter_radius}


def change_speed(param2: float) -> float | None:
    """The speed (m/s) a DO_CHANGE_SPEED sets, or None for "no change" (-1 or 0)."""
    if param2 in (-1.0, 0.0):
        return None
    if not (math.isfinite(param2) and 0.0 < param2 <= MAX_LEG_SPEED_M_S):
        raise MissionError(f"DO_CHANGE_SPEED param2 (speed) {param2!r} m/s is not a value in (0, "
                           f"{MAX_LEG_SPEED_M_S:g}], -1 or 0")
    return float(param2)


def apply_speed_item(points: list, param1: float, param2: float, pending: float | None = None) -> tuple:
    """(points, pending) after a DO_CHANGE_SPEED: the last waypoint so far gets the speed; with no waypoint
    yet, the speed is pending for the first one. param1 (speed type) is not used."""
    speed = change_speed(param2)
    if speed is None:
        return points, pending
    if not points:
        return points, speed
    last = points[-1]
    if not isinstance(last, Waypoint):
        last = Waypoint(*last)
    return points[:-1] + [replace(last, speed_m_s=speed)], pending
