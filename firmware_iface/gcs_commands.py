"""The command microservice: COMMAND_LONG / COMMAND_INT -> COMMAND_ACK, with no I/O of its own.

Supported (every other command: MAV_RESULT_UNSUPPORTED):
- MAV_CMD_COMPONENT_ARM_DISARM (400): param1 1 arms, 0 disarms. Arming runs `arm_check()` (a reason
  refuses it); disarming is always accepted (it stops the vehicle: planes neutral, propeller stopped).
- MAV_CMD_MISSION_START (300): param1 first item (0: from where the mission stands; after COMPLETE, from
  item 0), param2 last item (0 or the last item: partial missions are not flown). Needs a mission and the
  vehicle armed. After COMPLETE the mission is re-flown from that item (the autopilot transits from where
  it is to the item's waypoint, then flies the mission on: Firmware.restart_from_waypoint).
- MAV_CMD_DO_SET_MISSION_CURRENT (224): param1 the item to steer to (as MISSION_SET_CURRENT; after COMPLETE
  it re-flies from there too, as ArduPilot intends and QGroundControl's "click a waypoint" expects).
  An item outside the mission: DENIED with a note naming the item and the range.
- MAV_CMD_DO_SET_MODE (176), MAV_CMD_DO_SET_STANDARD_MODE (262) and the SET_MODE message: the mode the
  ground station selects (`mode_request`: MISSION, HOLD or SURFACE), decoded by gcs_modes from each
  client's form. MISSION needs a mission and starts it (as MISSION_START, but also while disarmed: the
  vehicle runs it once armed, PX4's way); HOLD pauses it (heading and depth held, gcs_link); SURFACE stops
  the propeller and centres the planes. SET_MODE has no ACK: a refusal is a text note.
- MAV_CMD_DO_SET_HOME (179): home is the origin of the navigation frame, shared with the vehicle (the
  HIL contract) and fixed at start-up, so only the vehicle's own home (within 1 m) is ACCEPTED (a no-op);
  any other position, or "use the current position" away from it, is DENIED with the reason.
- MAV_CMD_REQUEST_MESSAGE (512) for the messages `message_source(id)` can build (AUTOPILOT_VERSION,
  HOME_POSITION), and the older MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES (520) and
  MAV_CMD_GET_HOME_POSITION (410): the ACK, then the message.
Results: ACCEPTED; DENIED for parameters that can never be accepted (a non-finite value, param1 not 0/1,
an item outside the mission, a message we cannot send); TEMPORARILY_REJECTED when the vehicle's state
forbids it now (not armed, no mission, a failed arm check). Every refusal also carries a text note.
A retransmitted command (confirmation > 0) is handled the same way: every handler is idempotent.
"""
from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable

from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.gcs_common import SEVERITY_ERROR, SEVERITY_INFO, TextNote, enum_name, sender
from autopilot.geo import geodetic_to_ned
from firmware_iface.gcs_mission import MissionProtocol
from firmware_iface.gcs_modes import mode_from_do_set_mode, mode_from_set_mode, mode_from_standard
from firmware_iface.hil_commands import AutopilotMode

ACCEPTED = mavlink.MAV_RESULT_ACCEPTED
DENIED = mavlink.MAV_RESULT_DENIED
TEMPORARILY_REJECTED = mavlink.MAV_RESULT_TEMPORARILY_REJECTED
UNSUPPORTED = mavlink.MAV_RESULT_UNSUPPORTED
COMMAND_MESSAGES = frozenset(("COMMAND_LONG", "COMMAND_INT", "SET_MODE"))
HOME_TOLERANCE_M = 1.0


def _item(value: float) -> int | None:
    """A mission item number from a float parameter, or None when it is not a whole number >= 0."""
    if not math.isfinite(value) or value < 0 or not float(value).is_integer() or value > 0xFFFF:
        return None
    return int(value)


class CommandHandler:
    """Arm state and mission start as commanded by the ground station; see the module docstring.

    `message_source(msg_id)` returns the message to send for a REQUEST_MESSAGE, or None if unsupported.
    """

    def __init__(self, mission: MissionProtocol, *, armed: bool, mission_started: bool,
                 arm_check: Callable[[], str | None] | None = None,
                 message_source: Callable[[int], object | None] | None = None) -> None:
        self.mission = mission
        self.armed = bool(armed)
        self.mission_started = bool(mission_started)
        self.mode_request = AutopilotMode.MISSION
        self.arm_check = arm_check
        self.message_source = message_source
        self.counters: Counter = Counter()
        self.refused: Counter = Counter()

    def handle(self, msg, now_us: int) -> list:
        """One COMMAND_LONG / COMMAND_INT addressed to us -> COMMAND_ACK (+ notes, + messages); a SET_MODE
        -> a note when refused."""
        if msg.get_type() == "SET_MODE":
            return self._on_set_mode(msg)
        command = int(msg.command)
        params = (float(msg.param1), float(msg.param2), float(msg.param3), float(msg.param4))
        if msg.get_type() == "COMMAND_INT":
            params += (msg.x / 1e7, msg.y / 1e7, float(msg.z))
        else:
            params += (float(msg.param5), float(msg.param6), float(msg.param7))
        handler = _COMMANDS.get(command)
        if handler is None:
            result, note, extra = UNSUPPORTED, f"command {command} ({enum_name('MAV_CMD', command)}) not supported", []
        else:
            result, note, extra = handler(self, params)
        name = enum_name("MAV_CMD", command)
        self.counters[name] += 1
        if result != ACCEPTED:
            self.refused[f"{name}:{enum_name('MAV_RESULT', result)}"] += 1
        peer = sender(msg)
        out: list = [mavlink.MAVLink_command_ack_message(command=command, result=result, progress=0, result_param2=0,
                                                         target_system=peer[0], target_component=peer[1])]
        if note is not None:
            out.append(TextNote(SEVERITY_INFO if result == ACCEPTED else SEVERITY_ERROR, note))
        return out + extra

    # ---- the commands: (self, params) -> (result, note or None, messages after the ACK) -------------
    def _arm_disarm(self, p: tuple) -> tuple:
        if p[0] == 1.0:
            if self.armed:
                return ACCEPTED, None, []
            reason = self.arm_check() if self.arm_check is not None else None
            if reason is not None:
                return TEMPORARILY_REJECTED, f"arming refused: {reason}", []
            self.armed = True
            return ACCEPTED, "armed", []
        if p[0] == 0.0:
            was_armed, self.armed = self.armed, False
            return ACCEPTED, "disarmed" if was_armed else None, []
        return DENIED, f"arm/disarm refused: param1 {p[0]!r} must be 1 (arm) or 0 (disarm)", []

    def _mission_start(self, p: tuple) -> tuple:
        first, last = _item(p[0]), _item(p[1])
        if first is None or last is None:
            return DENIED, f"mission start refused: items {p[0]!r}, {p[1]!r} must be whole numbers >= 0", []
        if self.mission.mission is None:
            return TEMPORARILY_REJECTED, "mission start refused: no mission", []
        if not self.armed:
            return TEMPORARILY_REJECTED, "mission start refused: disarmed, arm first", []
        last_item = self.mission.item_count - 1
        if last not in (0, last_item):
            return DENIED, f"mission start refused: last item {last} (only the whole mission, to item {last_item})", []
        refly = self.mission.complete
        if first != 0 or refly:
            reason = self.mission.request_current(first)
            if reason is not None:
                return DENIED, f"mission start refused: {reason}", []
        self.mission_started = True
        self.mode_request = AutopilotMode.MISSION
        note = f"mission re-flown from item {first}" if refly else \
            "mission started" if first == 0 else f"mission started at item {first}"
        return ACCEPTED, note, \
            [self.mission.mission_current_message()]

    def _set_current(self, p: tuple) -> tuple:
        seq = _item(p[0])
        if seq is None:
            return DENIED, f"set current refused: item {p[0]!r} is not a whole number >= 0", []
        reason = self.mission.request_current(seq)
        if reason is not None:
            return DENIED, f"set current refused: {reason}", []
        return ACCEPTED, None, [self.mission.mission_current_message()]

    def _select(self, mode: AutopilotMode | None, reason: str | None) -> tuple:
        if mode is None:
            return DENIED, f"mode change refused: {reason}", []
        if mode == AutopilotMode.MISSION and self.mission.mission is None:
            return TEMPORARILY_REJECTED, "mode change refused: MISSION needs a mission, upload one first", []
        changed = mode != self.mode_request or not self.mission_started
        self.mode_request = mode
        if mode in (AutopilotMode.MISSION, AutopilotMode.HOLD):
            self.mission_started = True
        note = f"mode {mode.name} selected" + ("" if self.armed else " (runs once armed)")
        return ACCEPTED, note if changed else None, []

    def _set_mode(self, p: tuple) -> tuple:
        return self._select(*mode_from_do_set_mode(p))

    def _set_standard_mode(self, p: tuple) -> tuple:
        return self._select(*mode_from_standard(p[0]))

    def _on_set_mode(self, msg) -> list:
        result, note, _ = self._select(*mode_from_set_mode(msg.base_mode, msg.custom_mode))
        self.counters["SET_MODE"] += 1
        if result != ACCEPTED:
            self.refused[f"SET_MODE:{enum_name('MAV_RESULT', result)}"] += 1
        return [] if note is None else [TextNote(SEVERITY_INFO if result == ACCEPTED else SEVERITY_ERROR, note)]

    def _set_home(self, p: tuple) -> tuple:
        home = self.mission.home
        if p[0] == 1.0:
            return DENIED, ("set home refused: home is the origin of the navigation frame, fixed at start-up "
                            "(--home or the mission file)"), []
        lat, lon = p[4], p[5]
        if not (math.isfinite(lat) and math.isfinite(lon) and -90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
            return DENIED, f"set home refused: position {lat!r}, {lon!r} is not a valid latitude, longitude", []
        north, east, _ = geodetic_to_ned(home, lat, lon, home.alt_m)
        distance = math.hypot(north, east)
        if distance > HOME_TOLERANCE_M:
            return DENIED, (f"set home refused: {distance:.0f} m from the vehicle's home, which is the origin of "
                            "the navigation frame, fixed at start-up"), []
        return ACCEPTED, None, []

    def _send(self, msg_id: int) -> tuple:
        message = self.message_source(msg_id) if self.message_source is not None else None
        if message is None:
            return DENIED, f"message {msg_id} cannot be requested", []
        return ACCEPTED, None, [message]

    def _request_message(self, p: tuple) -> tuple:
        msg_id = _item(p[0])
        if msg_id is None:
            return DENIED, f"request message refused: id {p[0]!r}", []
        return self._send(msg_id)

    def _request_capabilities(self, p: tuple) -> tuple:
        if p[0] != 1.0:
            return DENIED, "request capabilities refused: param1 must be 1", []
        return self._send(mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION)

    def _get_home(self, p: tuple) -> tuple:
        return self._send(mavlink.MAVLINK_MSG_ID_HOME_POSITION)


_COMMANDS = {
    mavlink.MAV_CMD_COMPONENT_ARM_DISARM: CommandHandler._arm_disarm,
    mavlink.MAV_CMD_MISSION_START: CommandHandler._mission_start,
    mavlink.MAV_CMD_DO_SET_MISSION_CURRENT: CommandHandler._set_current,
    mavlink.MAV_CMD_REQUEST_MESSAGE: CommandHandler._request_message,
    mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: CommandHandler._request_capabilities,
    mavlink.MAV_CMD_GET_HOME_POSITION: CommandHandler._get_home,
    mavlink.MAV_CMD_DO_SET_MODE: CommandHandler._set_mode,
    mavlink.MAV_CMD_DO_SET_STANDARD_MODE: CommandHandler._set_standard_mode,
    mavlink.MAV_CMD_DO_SET_HOME: CommandHandler._set_home,
}
