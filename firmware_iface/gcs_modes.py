"""Mode requests from ground stations -> the autopilot mode they ask for (pure, no I/O).

The vehicle reports its mode in PX4's custom_mode layout (hil_commands.custom_mode_of) and takes a mode
in each form the common clients send:
- MAV_CMD_DO_SET_MODE with param3 != 0 (MAVSDK, PX4 style): param2 = PX4 main mode, param3 = sub mode;
  AUTO (4) with MISSION (4), LOITER (3, MAVSDK's hold / pause_mission) or RTL (5, its return);
- DO_SET_MODE with param2 >= 65536, or SET_MODE's custom_mode >= 65536: a whole custom_mode in PX4's
  layout (main mode bits 16-23, sub mode bits 24-31; bits 0-15 are ignored);
- DO_SET_MODE with param3 == 0 and param2 < 256, or SET_MODE with such a custom_mode (MAVProxy's `mode
  NAME`: pymavlink numbers a submarine's modes with ArduSub's table): AUTO 3 -> MISSION, ALT_HOLD 2 and
  POSHOLD 16 -> HOLD, SURFACE 9 -> SURFACE;
- MAV_CMD_DO_SET_STANDARD_MODE (common.xml's MAV_STANDARD_MODE): MISSION 6 -> MISSION, CRUISE 3 (keep
  heading and altitude, what HOLD does) -> HOLD, SAFE_RECOVERY 5 -> SURFACE.
Every request needs MAV_MODE_FLAG_CUSTOM_MODE_ENABLED in the base mode (DO_SET_MODE param1, SET_MODE
base_mode); its other flags (armed, HIL) are ignored: arming is MAV_CMD_COMPONENT_ARM_DISARM's job.
Anything else is refused with a reason naming what was asked.
"""
from __future__ import annotations

import math

from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.hil_commands import (
    PX4_MAIN_AUTO,
    PX4_SUB_LOITER,
    PX4_SUB_MISSION,
    PX4_SUB_RTL,
    AutopilotMode,
)

SELECTABLE = (AutopilotMode.MISSION, AutopilotMode.HOLD, AutopilotMode.SURFACE)
PX4_REQUESTS = {(PX4_MAIN_AUTO, PX4_SUB_MISSION): AutopilotMode.MISSION,
                (PX4_MAIN_AUTO, PX4_SUB_LOITER): AutopilotMode.HOLD,
                (PX4_MAIN_AUTO, PX4_SUB_RTL): AutopilotMode.SURFACE}
ARDUSUB_REQUESTS = {3: AutopilotMode.MISSION, 2: AutopilotMode.HOLD, 16: AutopilotMode.HOLD,
                    9: AutopilotMode.SURFACE}
STANDARD_REQUESTS = {mavlink.MAV_STANDARD_MODE_MISSION: AutopilotMode.MISSION,
                     mavlink.MAV_STANDARD_MODE_CRUISE: AutopilotMode.HOLD,
                     mavlink.MAV_STANDARD_MODE_SAFE_RECOVERY: AutopilotMode.SURFACE}
STANDARD_MODE_OF = {AutopilotMode.MISSION: mavlink.MAV_STANDARD_MODE_MISSION,
                    AutopilotMode.COMPLETE: mavlink.MAV_STANDARD_MODE_MISSION,
                    AutopilotMode.HOLD: mavlink.MAV_STANDARD_MODE_CRUISE,
                    AutopilotMode.SURFACE: mavlink.MAV_STANDARD_MODE_SAFE_RECOVERY,
                    AutopilotMode.FAILSAFE: mavlink.MAV_STANDARD_MODE_SAFE_RECOVERY,
                    AutopilotMode.STANDBY: mavlink.MAV_STANDARD_MODE_NON_STANDARD}
_CUSTOM = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED


def _whole(value: float) -> int | None:
    if not math.isfinite(value) or value < 0 or not float(value).is_integer() or value > 0xFFFFFFFF:
        return None
    return int(value)


def _px4_refusal(main: int, sub: int) -> str:
    return f"PX4 mode {main}/{sub} not available (AUTO 4 with MISSION 4, LOITER 3 or RTL 5)"


def _from_custom_mode(custom: int) -> tuple[AutopilotMode | None, str | None]:
    if custom >= 1 << 16:
        main, sub = (custom >> 16) & 0xFF, (custom >> 24) & 0xFF
        mode = PX4_REQUESTS.get((main, sub))
        return (mode, None) if mode is not None else (None, _px4_refusal(main, sub))
    mode = ARDUSUB_REQUESTS.get(custom)
    if mode is None:
        return None, f"custom mode {custom} not available (ArduSub numbers: AUTO 3, ALT_HOLD 2, POSHOLD 16, SURFACE 9)"
    return mode, None


def mode_from_do_set_mode(p: tuple) -> tuple[AutopilotMode | None, str | None]:
    """(mode, None) or (None, reason) for MAV_CMD_DO_SET_MODE params (param1 base mode, param2, param3)."""
    base, custom, sub = _whole(p[0]), _whole(p[1]), _whole(p[2])
    if base is None or custom is None or sub is None:
        return None, f"params {p[0]!r}, {p[1]!r}, {p[2]!r} must be whole numbers >= 0"
    if not base & _CUSTOM:
        return None, f"base mode {base} lacks MAV_MODE_FLAG_CUSTOM_MODE_ENABLED (1)"
    if sub != 0:
        mode = PX4_REQUESTS.get((custom, sub))
        return (mode, None) if mode is not None else (None, _px4_refusal(custom, sub))
    return _from_custom_mode(custom)


def mode_from_set_mode(base_mode: int, custom_mode: int) -> tuple[AutopilotMode | None, str | None]:
    """(mode, None) or (None, reason) for a SET_MODE message."""
    if not int(base_mode) & _CUSTOM:
        return None, f"base mode {base_mode} lacks MAV_MODE_FLAG_CUSTOM_MODE_ENABLED (1)"
    return _from_custom_mode(int(custom_mode))


def mode_from_standard(value: float) -> tuple[AutopilotMode | None, str | None]:
    """(mode, None) or (None, reason) for MAV_CMD_DO_SET_STANDARD_MODE param1."""
    standard = _whole(value)
    mode = STANDARD_REQUESTS.get(standard) if standard is not None else None
    if mode is None:
        return None, (f"standard mode {value!r} not available (MISSION 6, CRUISE 3 = hold heading and depth, "
                      "SAFE_RECOVERY 5 = surface)")
    return mode, None
