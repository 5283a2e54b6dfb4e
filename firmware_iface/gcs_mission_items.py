"""Mission items on the MAVLink wire <-> the autopilot's Mission (waypoints in NED about home).

Numbering, the generic autopilot's convention (mavlink.io's mission page; what QGroundControl and MAVSDK
use for a non-ArduPilot vehicle): item k is Mission.waypoints[k], item 0 the start of the first leg, and
home is not a mission item (HOME_POSITION carries it). For ArduPilot-style uploads (MAVProxy's `wp load`
of a QGC WPL file, whose first line is home) an uploaded item 0 in an absolute frame (0 GLOBAL, 5
GLOBAL_INT: how those files and ArduPilot give home) is taken as home (`is_home_item`): checked for shape
and otherwise ignored (as ArduPilot ignores it), so a ground station that plans with a different home
cannot move the origin under the navigation; a note says so when they differ. An item 0 in a relative
frame is the first waypoint. Home is the vehicle's: the origin of its NED frame.

Accepted: command 16 (MAV_CMD_NAV_WAYPOINT) and 19 (NAV_LOITER_TIME) in frames 0 GLOBAL, 3 GLOBAL_RELATIVE_ALT
and their _INT variants 5, 6 (in either message: MISSION_ITEM_INT carries degE7, MISSION_ITEM float degrees),
and 178 (DO_CHANGE_SPEED, any frame, no position). Relative frames: alt is metres above home, depth = -alt.
Absolute frames: alt is metres on home's datum, depth = home alt - alt. For a waypoint: param1 hold time (s,
the vehicle circles), param2 acceptance radius (m, 0 = automatic from the turn); param3, param4 (pass radius,
yaw; QGC sends NaN for yaw) are not used; autocontinue must be 1. NAV_LOITER_TIME: param1 = time, param3 = the
circle's radius (+ clockwise, - counter-clockwise, 0 = LOIT_RAD_M). The rules are
autopilot/mission_items.py's (the mission file reads the same). Item 0 (home) must be a NAV_WAYPOINT.
Each refusal is an `ItemFault` with the MAV_MISSION_RESULT code a ground station expects and a text
naming the item and the field.

Download items are normalised: the waypoints from item 0, in frame 6 (GLOBAL_RELATIVE_ALT_INT) in
MISSION_ITEM_INT and 3 (GLOBAL_RELATIVE_ALT) in the legacy MISSION_ITEM, depth as negative relative
altitude, param1 = hold / loiter time, param2 = the acceptance radius given (0 = automatic), param3 = the
loiter radius given (NAV_LOITER_TIME; else 0), param4 = 0,
item 0 current, a DO_CHANGE_SPEED after each waypoint that sets a speed: what the vehicle will fly,
whatever the upload used (MAVSDK's mission plugin downloads frame 6 only). A DO_CHANGE_SPEED is an item
but not a waypoint, so item numbers past one are no longer the waypoint's index.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace

from pymavlink.dialects.v20 import common as mavlink

from autopilot.geo import GeoOrigin, geodetic_to_ned, ned_to_geodetic
from autopilot.mission import MAX_OFFSET_M, Mission, MissionError, Waypoint
from autopilot.mission_items import CMD_DO_CHANGE_SPEED, CMD_NAV_LOITER_TIME, apply_speed_item, waypoint_extras
from firmware_iface.gcs_common import enum_name

CMD_NAV_WAYPOINT = mavlink.MAV_CMD_NAV_WAYPOINT
ABSOLUTE_FRAMES = (mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_FRAME_GLOBAL_INT)                       # 0, 5
RELATIVE_FRAMES = (mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)  # 3, 6
ACCEPTED_FRAMES = ABSOLUTE_FRAMES + RELATIVE_FRAMES
DEG_E7 = 10_000_000
HOME_MISMATCH_NOTE_M = 1.0      # an uploaded home farther than this from the vehicle's gets a note

MISSION_INVALID = mavlink.MAV_MISSION_INVALID
MISSION_UNSUPPORTED = mavlink.MAV_MISSION_UNSUPPORTED
MISSION_UNSUPPORTED_FRAME = mavlink.MAV_MISSION_UNSUPPORTED_FRAME
MISSION_INVALID_PARAM1 = mavlink.MAV_MISSION_INVALID_PARAM1
MISSION_INVALID_X = mavlink.MAV_MISSION_INVALID_PARAM5_X
MISSION_INVALID_Y = mavlink.MAV_MISSION_INVALID_PARAM6_Y
MISSION_INVALID_Z = mavlink.MAV_MISSION_INVALID_PARAM7


@dataclass(frozen=True, slots=True)
class WireItem:
    """One mission item as numbers, whichever message carried it: lat/lon in degrees, alt in metres."""

    seq: int
    frame: int
    command: int
    current: int
    autocontinue: int
    param1: float
    param2: float
    param3: float
    param4: float
    lat_deg: float
    lon_deg: float
    alt_m: float


@dataclass(frozen=True, slots=True)
class SpeedItem:
    """A DO_CHANGE_SPEED in the upload's point list (not a waypoint): mission_from_points applies it."""

    seq: int
    param1: float
    param2: float


@dataclass(frozen=True, slots=True)
class ItemFault:
    """Why an item or a mission is refused: the MISSION_ACK code and a text naming the bad thing."""

    code: int
    text: str


def wire_item(msg) -> WireItem:
    """WireItem of a MISSION_ITEM_INT (x, y in degE7) or a legacy MISSION_ITEM (x, y in degrees)."""
    scale = 1.0 / DEG_E7 if msg.get_type() == "MISSION_ITEM_INT" else 1.0
    return WireItem(seq=int(msg.seq), frame=int(msg.frame), command=int(msg.command), current=int(msg.current),
                    autocontinue=int(msg.autocontinue), param1=float(msg.param1), param2=float(msg.param2),
                    param3=float(msg.param3), param4=float(msg.param4), lat_deg=float(msg.x) * scale,
                    lon_deg=float(msg.y) * scale, alt_m=float(msg.z))


def _frame_text(frame: int) -> str:
    return f"frame {frame} ({enum_name('MAV_FRAME', frame)})"


def _shape_fault(item: WireItem) -> ItemFault | None:
    """Checks shared by home and waypoints: command, frame, finite and in-range coordinates."""
    name = f"item {item.seq}"
    if item.command not in (CMD_NAV_WAYPOINT, CMD_NAV_LOITER_TIME):
        return ItemFault(MISSION_UNSUPPORTED, f"{name}: command {item.command} ({enum_name('MAV_CMD', item.command)})"
                                              f" not supported, only 16 NAV_WAYPOINT, 19 NAV_LOITER_TIME, "
                                              "178 DO_CHANGE_SPEED")
    if item.frame not in ACCEPTED_FRAMES:
        return ItemFault(MISSION_UNSUPPORTED_FRAME, f"{name}: {_frame_text(item.frame)} not supported, "
                                                    "only 0, 3, 5, 6 (global)")
    if not (math.isfinite(item.lat_deg) and -90.0 <= item.lat_deg <= 90.0):
        return ItemFault(MISSION_INVALID_X, f"{name}: latitude {item.lat_deg!r} is not a finite value in [-90, 90]")
    if not (math.isfinite(item.lon_deg) and -180.0 <= item.lon_deg <= 180.0):
        return ItemFault(MISSION_INVALID_Y, f"{name}: longitude {item.lon_deg!r} is not a finite value in "
                                            "[-180, 180]")
    if not math.isfinite(item.alt_m):
        return ItemFault(MISSION_INVALID_Z, f"{name}: altitude {item.alt_m!r} is not finite")
    return None


def is_home_item(item: WireItem) -> bool:
    """An uploaded item is home (ArduPilot's and the QGC WPL files' convention) when it is item 0 in an
    absolute frame; any other item is a waypoint."""
    return item.seq == 0 and item.frame in ABSOLUTE_FRAMES


def check_home_item(item: WireItem, home: GeoOrigin) -> tuple[ItemFault | None, str | None]:
    """(fault, note) for an uploaded item 0: a fault refuses the upload; a note (position differs from
    the vehicle's home, which stays the origin) is for the operator."""
    if item.command != CMD_NAV_WAYPOINT:
        return ItemFault(MISSION_UNSUPPORTED, f"item {item.seq} (home): command {item.command} not supported, "
                                              "only 16 NAV_WAYPOINT"), None
    fault = _shape_fault(item)
    if fault is not None:
        return fault, None
    north, east, _ = geodetic_to_ned(home, item.lat_deg, item.lon_deg, home.alt_m)
    if math.hypot(north, east) > HOME_MISMATCH_NOTE_M:
        return None, (f"item 0 (home) is {math.hypot(north, east):.0f} m from the vehicle's home; "
                      f"waypoints are placed about the vehicle's home")
    return None, None


def waypoint_from_item(item: WireItem, home: GeoOrigin) -> tuple[object | None, ItemFault | None]:
    """(Waypoint, None) for an acceptable waypoint item, (SpeedItem, None) for a DO_CHANGE_SPEED,
    else (None, fault). mission_from_points takes the list of both."""
    name = f"item {item.seq}"
    if item.command == CMD_DO_CHANGE_SPEED:
        try:
            apply_speed_item([], item.param1, item.param2)
        except MissionError as exc:
            return None, ItemFault(MISSION_INVALID, f"{name}: {exc}")
        return SpeedItem(item.seq, item.param1, item.param2), None
    fault = _shape_fault(item)
    if fault is not None:
        return None, fault
    try:
        extras = waypoint_extras(item.command, item.param1, item.param2, item.param3)
    except MissionError as exc:
        code = MISSION_INVALID_PARAM1 if "param1" in str(exc) else mavlink.MAV_MISSION_INVALID_PARAM3 \
            if "param3" in str(exc) else mavlink.MAV_MISSION_INVALID_PARAM2
        return None, ItemFault(code, f"{name}: {exc}")
    if item.autocontinue != 1:
        return None, ItemFault(MISSION_INVALID, f"{name}: autocontinue {item.autocontinue} not supported, must be 1")
    alt_on_datum_m = item.alt_m + home.alt_m if item.frame in RELATIVE_FRAMES else item.alt_m
    north, east, depth = geodetic_to_ned(home, item.lat_deg, item.lon_deg, alt_on_datum_m)
    if abs(north) > MAX_OFFSET_M:
        return None, ItemFault(MISSION_INVALID_X, f"{name}: {north:.0f} m north of home, beyond {MAX_OFFSET_M:.0f} m")
    if abs(east) > MAX_OFFSET_M:
        return None, ItemFault(MISSION_INVALID_Y, f"{name}: {east:.0f} m east of home, beyond {MAX_OFFSET_M:.0f} m")
    if depth < 0.0:
        return None, ItemFault(MISSION_INVALID_Z, f"{name}: depth {depth:.2f} m is above the surface "
                                                  "(altitude must be <= 0 relative to home)")
    if depth > MAX_OFFSET_M:
        return None, ItemFault(MISSION_INVALID_Z, f"{name}: depth {depth:.0f} m beyond {MAX_OFFSET_M:.0f} m")
    return Waypoint(north, east, depth, **extras), None


def mission_from_points(points: list, first_seq: int = 1) -> tuple[Mission | None, ItemFault | None]:
    """The validated Mission for the waypoints of items first_seq.. (1 after an uploaded home, else 0), with
    the DO_CHANGE_SPEED items among them, or the fault (zero-length or too steep legs, too few waypoints) as
    MAV_MISSION_INVALID, its text in item
    numbers (exact when no DO_CHANGE_SPEED precedes the waypoint named)."""
    waypoints, pending = [], None
    for p in points:
        if isinstance(p, SpeedItem):
            waypoints, pending = apply_speed_item(waypoints, p.param1, p.param2, pending)
            continue
        if pending is not None:
            p = Waypoint(*p) if not isinstance(p, Waypoint) else p
            p = replace(p, speed_m_s=pending)
            pending = None
        waypoints.append(p)
    try:
        return Mission.from_points(waypoints), None
    except MissionError as exc:
        return None, ItemFault(MISSION_INVALID, _in_items(str(exc), first_seq))


def _in_items(text: str, first_seq: int = 1) -> str:
    """A Mission error (waypoint numbers from 0) in the ground station's item numbers."""
    return re.sub(r"waypoints? (\d+)(?: -> (\d+))?",
                  lambda m: f"item {int(m[1]) + first_seq}" + (f" -> {int(m[2]) + first_seq}" if m[2] else ""),
                  text)


def items_of_mission(mission: Mission | None, home: GeoOrigin) -> tuple:
    """Every item a download returns: each waypoint from item 0, relative altitude (alt = -depth); none
    without a mission."""
    if mission is None:
        return ()
    items = []
    for wp in mission.waypoints:
        lat, lon, alt = ned_to_geodetic(home, wp.north_m, wp.east_m, wp.depth_m)
        command = CMD_NAV_LOITER_TIME if wp.loiter_s > 0.0 else CMD_NAV_WAYPOINT
        items.append(WireItem(seq=len(items), frame=mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, command=command,
                              current=1 if not items else 0, autocontinue=1, param1=wp.loiter_s,
                              param2=wp.accept_radius_m if command == CMD_NAV_WAYPOINT else 0.0,
                              param3=wp.loiter_radius_m if command == CMD_NAV_LOITER_TIME else 0.0,
                              param4=0.0, lat_deg=lat, lon_deg=lon, alt_m=alt - home.alt_m))
        if wp.speed_m_s > 0.0:
            items.append(WireItem(seq=len(items), frame=mavlink.MAV_FRAME_MISSION, command=CMD_DO_CHANGE_SPEED,
                                  current=0, autocontinue=1, param1=1.0, param2=wp.speed_m_s, param3=-1.0,
                                  param4=0.0, lat_deg=0.0, lon_deg=0.0, alt_m=0.0))
    return tuple(items)


def waypoint_item_seqs(items: tuple) -> tuple:
    """The item number of each waypoint (Mission.waypoints[k] is item waypoint_item_seqs(items)[k]): every
    item but the DO_CHANGE_SPEEDs."""
    return tuple(item.seq for item in items if item.command != CMD_DO_CHANGE_SPEED)


def item_message(item: WireItem, target: tuple[int, int], as_int: bool):
    """MISSION_ITEM_INT (degE7, rounded) or legacy MISSION_ITEM (float degrees) for `item`, to `target`."""
    frame = item.frame
    if as_int and frame == mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT:
        frame = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT       # what MAVSDK's mission plugin accepts
    fields = dict(target_system=target[0], target_component=target[1], seq=item.seq, frame=frame,
                  command=item.command, current=item.current, autocontinue=item.autocontinue,
                  param1=item.param1, param2=item.param2, param3=item.param3, param4=item.param4,
                  z=item.alt_m, mission_type=mavlink.MAV_MISSION_TYPE_MISSION)
    if as_int:
        return mavlink.MAVLink_mission_item_int_message(x=round(item.lat_deg * DEG_E7), y=round(item.lon_deg * DEG_E7),
                                                        **fields)
    return mavlink.MAVLink_mission_item_message(x=item.lat_deg, y=item.lon_deg, **fields)
