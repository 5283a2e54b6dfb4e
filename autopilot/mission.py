"""A mission: a validated sequence of waypoints in the local NED frame about home (metres, depth down).

The first waypoint is the start of the first leg; legs are consecutive pairs. Refused, with a
MissionError that names the item:
- fewer than 2 waypoints (an empty mission included), more than MAX_WAYPOINTS;
- a non-finite coordinate, a coordinate farther than MAX_OFFSET_M from home (keeps every difference
  inside the Q16.16 range of the fixed-point build), a negative depth (above the surface);
- a leg shorter than MIN_LEG_M, or with less than MIN_LEG_M horizontally (no course to steer), or
  steeper than MAX_PATH_ANGLE_DEG (a track the vehicle cannot follow by pitching);
- a per-waypoint acceptance radius (0 = automatic from the turn) outside [0, MAX_ACCEPT_RADIUS_M], a leg speed
  (0 = the SPD_CRUISE_M_S parameter) outside [0, MAX_LEG_SPEED_M_S], a loiter time outside [0, MAX_LOITER_S],
  a loiter radius beyond +-MAX_LOITER_RADIUS_M.
A waypoint's speed_m_s applies to the legs from it on until another waypoint sets one (DO_CHANGE_SPEED).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

MAX_WAYPOINTS = 128
MIN_LEG_M = 1.0
MAX_OFFSET_M = 10_000.0
MAX_PATH_ANGLE_DEG = 45.0
MAX_ACCEPT_RADIUS_M = 500.0
MAX_LEG_SPEED_M_S = 5.0
MAX_LOITER_S = 86_400.0
MAX_LOITER_RADIUS_M = 500.0


class MissionError(ValueError):
    """A mission that cannot be flown; the message names the item or the line."""


@dataclass(frozen=True)
class Waypoint:
    north_m: float
    east_m: float
    depth_m: float
    accept_radius_m: float = 0.0  # NAV_WAYPOINT param2; 0 = automatic from the turn geometry
    speed_m_s: float = 0.0        # speed through the water from this waypoint on (DO_CHANGE_SPEED); 0 = unchanged
    loiter_s: float = 0.0         # NAV_LOITER_TIME: time to loiter here before going on
    loiter_radius_m: float = 0.0  # NAV_LOITER_TIME param3: circle radius, + clockwise, - counter; 0 = LOIT_RAD_M

    def as_tuple(self) -> tuple:
        return (self.north_m, self.east_m, self.depth_m)


@dataclass(frozen=True)
class Mission:
    """Waypoints in order; construct with `Mission.from_points` or `Mission(waypoints=...)` (validated)."""

    waypoints: tuple

    def __post_init__(self) -> None:
        validate_waypoints(self.waypoints)

    @classmethod
    def from_points(cls, points) -> Mission:
        """Mission from (north_m, east_m, depth_m) triples or Waypoint objects."""
        wps = []
        for i, p in enumerate(points):
            if isinstance(p, Waypoint):
                wps.append(p)
                continue
            try:
                n, e, d = p
            except (TypeError, ValueError):
                raise MissionError(f"waypoint {i}: expected (north_m, east_m, depth_m), got {p!r}") from None
            wps.append(Waypoint(_coordinate(i, "north_m", n), _coordinate(i, "east_m", e),
                                _coordinate(i, "depth_m", d)))
        return cls(waypoints=tuple(wps))

    @property
    def leg_count(self) -> int:
        return len(self.waypoints) - 1

    def leg_speeds_m_s(self, cruise_m_s: float) -> tuple:
        """Speed command through the water of every leg: the last speed a waypoint at or before the leg's
        start set, else cruise_m_s."""
        speeds, current = [], cruise_m_s
        for wp in self.waypoints[:-1]:
            if wp.speed_m_s > 0.0:
                current = wp.speed_m_s
            speeds.append(current)
        return tuple(speeds)

    def leg(self, index: int) -> tuple:
        """(A, B) waypoints of leg `index`."""
        return self.waypoints[index], self.waypoints[index + 1]


def _coordinate(index: int, name: str, value) -> float:
    if isinstance(value, bool):
        raise MissionError(f"waypoint {index}: {name} must be a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise MissionError(f"waypoint {index}: {name} must be a number, got {value!r}") from None


def validate_waypoints(waypoints) -> None:
    """Raise MissionError naming the first bad item; return None for a flyable sequence."""
    if not isinstance(waypoints, tuple):
        raise MissionError("mission: waypoints must be a tuple of Waypoint")
    if len(waypoints) < 2:
        raise MissionError(f"mission: needs at least 2 waypoints (one leg), got {len(waypoints)}")
    if len(waypoints) > MAX_WAYPOINTS:
        raise MissionError(f"mission: {len(waypoints)} waypoints, more than the limit of {MAX_WAYPOINTS}")
    for i, wp in enumerate(waypoints):
        if not isinstance(wp, Waypoint):
            raise MissionError(f"waypoint {i}: not a Waypoint ({type(wp).__name__})")
        for name in ("north_m", "east_m", "depth_m"):
            value = getattr(wp, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise MissionError(f"waypoint {i}: {name} is not a finite number ({value!r})")
            if abs(value) > MAX_OFFSET_M:
                raise MissionError(f"waypoint {i}: {name} = {value} m is beyond {MAX_OFFSET_M:.0f} m from home")
        if wp.depth_m < 0.0:
            raise MissionError(f"waypoint {i}: depth_m = {wp.depth_m} is above the surface")
        for name, top in (("accept_radius_m", MAX_ACCEPT_RADIUS_M), ("speed_m_s", MAX_LEG_SPEED_M_S),
                          ("loiter_s", MAX_LOITER_S)):
            value = getattr(wp, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= top:
                raise MissionError(f"waypoint {i}: {name} = {value!r} is outside [0, {top:g}]")
        r = wp.loiter_radius_m
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not abs(r) <= MAX_LOITER_RADIUS_M:
            raise MissionError(f"waypoint {i}: loiter_radius_m = {r!r} is outside [-{MAX_LOITER_RADIUS_M:g}, "
                               f"{MAX_LOITER_RADIUS_M:g}]")
    tan_max = math.tan(math.radians(MAX_PATH_ANGLE_DEG))
    for i in range(len(waypoints) - 1):
        a, b = waypoints[i], waypoints[i + 1]
        dn, de, dd = b.north_m - a.north_m, b.east_m - a.east_m, b.depth_m - a.depth_m
        length = math.sqrt(dn * dn + de * de + dd * dd)
        horizontal = math.hypot(dn, de)
        name = f"leg {i} (waypoint {i} -> {i + 1})"
        if length < MIN_LEG_M:
            raise MissionError(f"{name}: length {length:.3f} m is shorter than {MIN_LEG_M} m")
        if horizontal < MIN_LEG_M:
            raise MissionError(f"{name}: horizontal length {horizontal:.3f} m is shorter than {MIN_LEG_M} m "
                               "(no course to steer)")
        if abs(dd) > horizontal * tan_max:
            angle = math.degrees(math.atan2(abs(dd), horizontal))
            raise MissionError(f"{name}: path angle {angle:.1f} deg is steeper than {MAX_PATH_ANGLE_DEG} deg")
