"""QGC WPL 110 mission text (what MAVProxy and QGroundControl read and write) <-> Mission.

    QGC WPL 110
    <index> <current> <frame> <command> <p1> <p2> <p3> <p4> <lat> <lon> <alt> <autocontinue>

fields separated by tabs (any whitespace is accepted on reading). Item 0 is home: the origin of the local
NED frame (its alt is home's altitude datum). Items 1.. are the waypoints, item 1 being the start of the
first leg. Accepted commands (autopilot/mission_items.py has the rules and the checks):
- 16 NAV_WAYPOINT: p1 hold time (s, the vehicle circles), p2 acceptance radius (m, 0 = automatic from the
  turn); p3 (pass radius) and p4 (yaw) are read and not used;
- 19 NAV_LOITER_TIME: a waypoint with p1 = the time to circle there (s), p3 = the circle's radius (m, + clockwise,
  - counter-clockwise, 0 = LOIT_RAD_M);
- 178 DO_CHANGE_SPEED: p2 = speed through the water (m/s, -1 or 0 = no change) for the legs from the
  preceding waypoint on; it carries no position (frame and lat/lon/alt are not read) and is not a waypoint.
Frames of the waypoint items:
- frame 3 (MAV_FRAME_GLOBAL_RELATIVE_ALT) and 6 (its _INT variant): alt relative to home, depth = -alt;
- frame 0 (MAV_FRAME_GLOBAL) and 5 (its _INT variant): alt on home's datum, depth = -(alt - home alt).
Terrain frames (10, 11: height above the sea floor), local frames and every other command are refused;
autocontinue must be 1. Every refusal is a MissionError naming the line.
Pure text in, objects out: the caller reads and writes the file.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

from autopilot.geo import GeoOrigin, geodetic_to_ned, make_origin, ned_to_geodetic
from autopilot.mission import Mission, MissionError, Waypoint
from autopilot.mission_items import (CMD_DO_CHANGE_SPEED, CMD_NAV_LOITER_TIME, CMD_NAV_WAYPOINT, NAV_COMMANDS,
                                     apply_speed_item, waypoint_extras)

HEADER = "QGC WPL 110"
FRAME_GLOBAL = 0
FRAME_GLOBAL_RELATIVE_ALT = 3
FRAME_GLOBAL_INT = 5
FRAME_GLOBAL_RELATIVE_ALT_INT = 6
_ABSOLUTE_FRAMES = (FRAME_GLOBAL, FRAME_GLOBAL_INT)
_RELATIVE_FRAMES = (FRAME_GLOBAL_RELATIVE_ALT, FRAME_GLOBAL_RELATIVE_ALT_INT)


@dataclass(frozen=True)
class MissionFile:
    """A parsed mission file: home (the NED origin) and the waypoints in NED about it."""

    home: GeoOrigin
    mission: Mission


@dataclass(frozen=True)
class _Item:
    line_no: int
    index: int
    frame: int
    command: int
    p1: float
    p2: float
    lat_deg: float
    lon_deg: float
    alt_m: float
    p3: float = 0.0


def _split(line_no: int, line: str) -> list[str]:
    fields = line.split("\t")
    if len(fields) != 12:
        fields = line.split()
    if len(fields) != 12:
        raise MissionError(f"line {line_no}: expected 12 fields, got {len(fields)}: {line!r}")
    return [f.strip() for f in fields]


def _int_field(line_no: int, name: str, text: str) -> int:
    try:
        return int(text)
    except ValueError:
        pass
    try:
        value = float(text)
    except ValueError:
        raise MissionError(f"line {line_no}: {name} {text!r} is not an integer") from None
    if not value.is_integer():
        raise MissionError(f"line {line_no}: {name} {text!r} is not an integer")
    return int(value)


def _float_field(line_no: int, name: str, text: str, finite: bool = True) -> float:
    try:
        value = float(text)
    except ValueError:
        raise MissionError(f"line {line_no}: {name} {text!r} is not a number") from None
    if finite and not math.isfinite(value):
        raise MissionError(f"line {line_no}: {name} {text!r} is not finite")
    return value


def _parse_item(line_no: int, line: str) -> _Item:
    f = _split(line_no, line)
    index = _int_field(line_no, "index", f[0])
    current = _int_field(line_no, "current", f[1])
    frame = _int_field(line_no, "frame", f[2])
    command = _int_field(line_no, "command", f[3])
    p1 = _float_field(line_no, "p1", f[4], finite=False)
    p2 = _float_field(line_no, "p2", f[5], finite=False)
    p3 = _float_field(line_no, "p3", f[6], finite=False)
    _float_field(line_no, "p4", f[7], finite=False)
    lat = _float_field(line_no, "lat", f[8])
    lon = _float_field(line_no, "lon", f[9])
    alt = _float_field(line_no, "alt", f[10])
    autocontinue = _int_field(line_no, "autocontinue", f[11])
    if current not in (0, 1):
        raise MissionError(f"line {line_no}: current must be 0 or 1, got {current}")
    if autocontinue != 1:
        raise MissionError(f"line {line_no}: autocontinue {autocontinue} not supported (must be 1)")
    if command not in NAV_COMMANDS + (CMD_DO_CHANGE_SPEED,):
        raise MissionError(f"line {line_no}: command {command} not supported (16 NAV_WAYPOINT, 19 NAV_LOITER_TIME, "
                           "178 DO_CHANGE_SPEED)")
    if command == CMD_DO_CHANGE_SPEED:
        return _Item(line_no, index, frame, command, p1, p2, 0.0, 0.0, 0.0)
    if frame not in _ABSOLUTE_FRAMES + _RELATIVE_FRAMES:
        raise MissionError(f"line {line_no}: frame {frame} not supported (0, 3, 5 or 6)")
    if not -90.0 <= lat <= 90.0:
        raise MissionError(f"line {line_no}: lat {lat} out of range")
    if not -180.0 <= lon <= 180.0:
        raise MissionError(f"line {line_no}: lon {lon} out of range")
    return _Item(line_no, index, frame, command, p1, p2, lat, lon, alt, p3=p3)


def parse_qgc_wpl(text: str) -> MissionFile:
    """Parse QGC WPL 110 text into home and a validated Mission (MissionError naming the line)."""
    lines = text.splitlines()
    numbered = [(i + 1, ln) for i, ln in enumerate(lines) if ln.strip()]
    if not numbered:
        raise MissionError("line 1: empty file, expected the header 'QGC WPL 110'")
    header_no, header = numbered[0]
    if header.strip() != HEADER:
        raise MissionError(f"line {header_no}: expected the header {HEADER!r}, got {header.strip()!r}")
    items = []
    for line_no, line in numbered[1:]:
        item = _parse_item(line_no, line)
        if item.index != len(items):
            raise MissionError(f"line {line_no}: item index {item.index}, expected {len(items)}")
        items.append(item)
    if not items:
        raise MissionError(f"line {header_no + 1}: no home item (item 0)")
    home_item = items[0]
    if home_item.command != CMD_NAV_WAYPOINT:
        raise MissionError(f"line {home_item.line_no}: item 0 (home) must be command 16 NAV_WAYPOINT")
    try:
        home = make_origin(home_item.lat_deg, home_item.lon_deg, home_item.alt_m)
    except ValueError as exc:
        raise MissionError(f"line {home_item.line_no}: {exc}") from None
    points = []
    pending = None
    wp_items = [items[0]]
    for item in items[1:]:
        if item.command == CMD_DO_CHANGE_SPEED:
            try:
                points, pending = apply_speed_item(points, item.p1, item.p2, pending)
            except MissionError as exc:
                raise MissionError(f"line {item.line_no}: {exc}") from None
            continue
        try:
            extras = waypoint_extras(item.command, item.p1, item.p2, item.p3)
        except MissionError as exc:
            raise MissionError(f"line {item.line_no}: {exc}") from None
        if item.frame in _RELATIVE_FRAMES:
            north, east, depth = geodetic_to_ned(home, item.lat_deg, item.lon_deg, item.alt_m + home.alt_m)
        else:
            north, east, depth = geodetic_to_ned(home, item.lat_deg, item.lon_deg, item.alt_m)
        points.append(Waypoint(north, east, depth, speed_m_s=pending or 0.0, **extras))
        pending = None
        wp_items.append(item)
    try:
        mission = Mission.from_points(points)
    except MissionError as exc:
        raise MissionError(_with_lines(str(exc), wp_items)) from None
    return MissionFile(home=home, mission=mission)


def _with_lines(message: str, items: list) -> str:
    """Add the file line of every waypoint a Mission error names (waypoint i is item i+1)."""
    named = [int(t) for t in re.findall(r"waypoint (\d+)", message)]
    for leg in re.findall(r"leg (\d+)", message):
        named += [int(leg), int(leg) + 1]
    notes = []
    for wp in sorted(set(named)):
        if wp + 1 < len(items):
            notes.append(f"waypoint {wp} is item {wp + 1} on line {items[wp + 1].line_no}")
    if not items[1:]:
        notes.append("the file has no waypoint items")
    return f"{message} ({'; '.join(notes)})" if notes else message


def format_qgc_wpl(mission: Mission, home: GeoOrigin) -> str:
    """QGC WPL 110 text for the mission about home: home as item 0 (frame 0), waypoints in frame 3 (with a
    DO_CHANGE_SPEED item after a waypoint that sets a speed, NAV_LOITER_TIME for a loiter)."""
    rows = [HEADER, _row(0, 1, FRAME_GLOBAL, CMD_NAV_WAYPOINT, 0.0, 0.0, home.lat_deg, home.lon_deg, home.alt_m)]
    for wp in mission.waypoints:
        lat, lon, alt = ned_to_geodetic(home, wp.north_m, wp.east_m, wp.depth_m)
        command = CMD_NAV_LOITER_TIME if wp.loiter_s > 0.0 else CMD_NAV_WAYPOINT
        rows.append(_row(len(rows) - 1, 0, FRAME_GLOBAL_RELATIVE_ALT, command, wp.loiter_s, wp.accept_radius_m,
                         lat, lon, alt - home.alt_m, p3=wp.loiter_radius_m))
        if wp.speed_m_s > 0.0:
            rows.append(_row(len(rows) - 1, 0, FRAME_GLOBAL_RELATIVE_ALT, CMD_DO_CHANGE_SPEED, 1.0, wp.speed_m_s,
                             0.0, 0.0, 0.0))
    return "\n".join(rows) + "\n"


def _row(index: int, current: int, frame: int, command: int, p1: float, p2: float, lat: float, lon: float,
         alt: float, p3: float = 0.0) -> str:
    return "\t".join([str(index), str(current), str(frame), str(command), f"{p1:.6f}", f"{p2:.6f}",
                      f"{p3:.6f}", "0.000000", f"{lat:.10f}", f"{lon:.10f}", f"{alt:.6f}", "1"])
