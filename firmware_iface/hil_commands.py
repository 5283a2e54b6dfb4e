"""HIL_ACTUATOR_CONTROLS and HEARTBEAT: the autopilot's answers and both sides' identities.

Actuator channels are normalised by the link's full scales (hil_contract.ActuatorScaling):
controls[0] = rudder / rudder_max, [1] = stern plane / stern_max, [2] = rpm / rpm_max, clipped to
[-1, 1]; time_usec = the stamp of the state sample answered. Pure functions; see
docs/hil-interface.md sections 7 and 8.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

from pymavlink.dialects.v20 import common as mavlink

from autopilot.records import NEUTRAL_STOP, ActuatorCommand
from firmware_iface.hil_contract import DEFAULT_SCALING, ActuatorScaling
from firmware_iface.hil_decoding import (
    MAX_TIME_USEC,
    DecodeCounters,
    Decoded,
    checked_time_usec,
    count_result,
    never_raises,
)

MAVLINK_VERSION_FIELD = 3   # HEARTBEAT.mavlink_version: always 3 for MAVLink 1.0 and 2
CONTROL_TOLERANCE = 1e-6    # a normalised control may exceed 1 by float rounding, not more
MAV_MODE_FLAG_HIL = mavlink.MAV_MODE_FLAG_HIL_ENABLED
MAV_MODE_FLAG_ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED
LOCKSTEP_FLAG = mavlink.HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP
# This contract's one extension of HIL_ACTUATOR_CONTROLS.flags (MAVLink defines bit 0 only): the answer is
# from a frame at or after the mission's completion. It travels with the answer the simulator waits for, so
# a lockstep run ends at the same boundary whatever heartbeats a lossy link drops (docs/hil-interface.md §8).
MISSION_COMPLETE_FLAG = 1 << 1


@dataclass(frozen=True, slots=True)
class ActuatorSample:
    """A decoded HIL_ACTUATOR_CONTROLS. `t_us` is the time stamp of the state sample it answers."""

    t_us: int
    command: ActuatorCommand
    armed: bool
    lockstep: bool
    mission_complete: bool = False

    @property
    def applied(self) -> ActuatorCommand:
        """What the simulator applies: the command when armed, planes neutral and propeller
        stopped when disarmed."""
        return self.command if self.armed else NEUTRAL_STOP


def _normalise(value: float, full_scale: float, name: str) -> float:
    if not math.isfinite(value):
        raise ValueError(f"ActuatorCommand.{name} is not finite: {value!r}")
    return max(-1.0, min(1.0, value / full_scale))


def actuator_controls_from_command(command: ActuatorCommand, answers_t_us: int, *, armed: bool,
                                   lockstep: bool, mission_complete: bool = False,
                                   scaling: ActuatorScaling = DEFAULT_SCALING
                                   ) -> mavlink.MAVLink_hil_actuator_controls_message:
    """HIL_ACTUATOR_CONTROLS for one command: controls[0] = rudder / rudder_max, controls[1] =
    stern plane / stern_max, controls[2] = rpm / rpm_max, each clipped to [-1, 1]; channels 3..15
    are 0. time_usec = `answers_t_us`, the time stamp of the state sample this frame used.
    mode = HIL_ENABLED (| SAFETY_ARMED); flags = LOCKSTEP in lockstep | MISSION_COMPLETE once the mission is
    complete. ValueError on NaN/inf."""
    controls = [0.0] * 16
    controls[0] = _normalise(command.rudder_rad, scaling.rudder_max_rad, "rudder_rad")
    controls[1] = _normalise(command.stern_plane_rad, scaling.stern_plane_max_rad, "stern_plane_rad")
    controls[2] = _normalise(command.propeller_rpm, scaling.propeller_max_rpm, "propeller_rpm")
    mode = MAV_MODE_FLAG_HIL | (MAV_MODE_FLAG_ARMED if armed else 0)
    return mavlink.MAVLink_hil_actuator_controls_message(
        time_usec=checked_time_usec(answers_t_us), controls=controls, mode=mode,
        flags=(LOCKSTEP_FLAG if lockstep else 0) | (MISSION_COMPLETE_FLAG if mission_complete else 0),
    )


@never_raises
def decode_actuator_controls(msg, scaling: ActuatorScaling = DEFAULT_SCALING) -> Decoded:
    """HIL_ACTUATOR_CONTROLS -> (ActuatorSample, None), or (None, reason). Channels 3..15 are
    ignored. A frame without the HIL flag in `mode` is refused: it is not meant for a simulator."""
    if getattr(msg, "get_type", lambda: None)() != "HIL_ACTUATOR_CONTROLS":
        return None, "wrong_message"
    if not msg.mode & MAV_MODE_FLAG_HIL:
        return None, "mode_not_hil"
    if msg.time_usec > MAX_TIME_USEC:
        return None, "range.time_usec"
    normalised = []
    for channel in range(3):
        value = msg.controls[channel]
        if not math.isfinite(value):
            return None, f"non_finite.controls[{channel}]"
        if abs(value) > 1.0 + CONTROL_TOLERANCE:
            return None, f"range.controls[{channel}]"
        normalised.append(max(-1.0, min(1.0, value)))
    command = ActuatorCommand(
        rudder_rad=normalised[0] * scaling.rudder_max_rad,
        stern_plane_rad=normalised[1] * scaling.stern_plane_max_rad,
        propeller_rpm=normalised[2] * scaling.propeller_max_rpm,
    )
    return ActuatorSample(t_us=int(msg.time_usec), command=command,
                          armed=bool(msg.mode & MAV_MODE_FLAG_ARMED),
                          lockstep=bool(msg.flags & LOCKSTEP_FLAG),
                          mission_complete=bool(msg.flags & MISSION_COMPLETE_FLAG)), None


class ActuatorDecoder:
    """`decode_actuator_controls` with counts: `decode(msg) -> ActuatorSample | None`."""

    def __init__(self, scaling: ActuatorScaling = DEFAULT_SCALING) -> None:
        self.scaling = scaling
        self.counters = DecodeCounters()

    def decode(self, msg) -> ActuatorSample | None:
        sample, reason = decode_actuator_controls(msg, self.scaling)
        count_result(self.counters, reason)
        return sample



class AutopilotMode(IntEnum):
    """The autopilot's modes: the contract's mode numbers, HEARTBEAT.custom_mode bits 0-7."""

    STANDBY = 0     # waiting: no valid state stream yet, no mission, disarmed or not started
    MISSION = 1     # tracking the mission
    FAILSAFE = 2    # state stream lost or invalid: planes neutral, propeller stopped
    COMPLETE = 3    # last waypoint captured: planes neutral, propeller stopped
    HOLD = 4        # the ground station paused the mission: heading and depth held at the cruise speed
    SURFACE = 5     # the ground station asked to surface: planes neutral, propeller stopped (buoyancy)


_AUTOPILOT_STATUS = {
    AutopilotMode.STANDBY: mavlink.MAV_STATE_STANDBY,
    AutopilotMode.MISSION: mavlink.MAV_STATE_ACTIVE,
    AutopilotMode.FAILSAFE: mavlink.MAV_STATE_CRITICAL,
    AutopilotMode.COMPLETE: mavlink.MAV_STATE_STANDBY,
    AutopilotMode.HOLD: mavlink.MAV_STATE_ACTIVE,
    AutopilotMode.SURFACE: mavlink.MAV_STATE_ACTIVE,
}
SIMULATOR_CUSTOM_MODE_LOCKSTEP = 1   # bit 0 of the simulator's custom_mode

# Ground stations decode a generic autopilot's custom_mode in PX4's layout (MAVSDK for every non-ArduPilot
# vehicle): main mode in bits 16-23, sub mode in bits 24-31, bits 0-15 reserved. The contract's mode number
# rides in bits 0-7, so both links carry one HEARTBEAT (docs/hil-interface.md §HEARTBEAT,
# docs/ground-station.md §3.1).
PX4_MAIN_AUTO = 4
PX4_SUB_READY, PX4_SUB_LOITER, PX4_SUB_MISSION, PX4_SUB_RTL = 1, 3, 4, 5
PX4_MODE_OF = {
    AutopilotMode.STANDBY: (PX4_MAIN_AUTO, PX4_SUB_READY),
    AutopilotMode.MISSION: (PX4_MAIN_AUTO, PX4_SUB_MISSION),
    AutopilotMode.FAILSAFE: (PX4_MAIN_AUTO, PX4_SUB_RTL),
    AutopilotMode.COMPLETE: (PX4_MAIN_AUTO, PX4_SUB_MISSION),
    AutopilotMode.HOLD: (PX4_MAIN_AUTO, PX4_SUB_LOITER),
    AutopilotMode.SURFACE: (PX4_MAIN_AUTO, PX4_SUB_RTL),
}
CONTRACT_MODE_MASK = 0xFF


def custom_mode_of(mode: AutopilotMode) -> int:
    """HEARTBEAT.custom_mode of `mode`: PX4 main/sub mode in bits 16-31, the contract's number in bits 0-7."""
    main, sub = PX4_MODE_OF[AutopilotMode(mode)]
    return (sub << 24) | (main << 16) | int(mode)


def autopilot_mode_of(custom_mode: int) -> int:
    """The contract's mode number in an autopilot HEARTBEAT.custom_mode (bits 0-7)."""
    return int(custom_mode) & CONTRACT_MODE_MASK


def autopilot_heartbeat(mode: AutopilotMode, *, armed: bool) -> mavlink.MAVLink_heartbeat_message:
    """The autopilot's 1 Hz HEARTBEAT: MAV_TYPE_SUBMARINE, MAV_AUTOPILOT_GENERIC, base_mode with
    HIL_ENABLED | CUSTOM_MODE_ENABLED (| SAFETY_ARMED, | AUTO+STABILIZE while the laws steer: MISSION,
    HOLD), custom_mode = custom_mode_of(mode)."""
    mode = AutopilotMode(mode)
    base_mode = MAV_MODE_FLAG_HIL | mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    if armed:
        base_mode |= MAV_MODE_FLAG_ARMED
    if mode in (AutopilotMode.MISSION, AutopilotMode.HOLD):
        base_mode |= mavlink.MAV_MODE_FLAG_AUTO_ENABLED | mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED
    return mavlink.MAVLink_heartbeat_message(
        type=mavlink.MAV_TYPE_SUBMARINE, autopilot=mavlink.MAV_AUTOPILOT_GENERIC, base_mode=base_mode,
        custom_mode=custom_mode_of(mode), system_status=_AUTOPILOT_STATUS[mode],
        mavlink_version=MAVLINK_VERSION_FIELD)


def simulator_heartbeat(*, lockstep: bool, running: bool) -> mavlink.MAVLink_heartbeat_message:
    """The simulator's 1 Hz HEARTBEAT: MAV_TYPE_ONBOARD_CONTROLLER with MAV_AUTOPILOT_INVALID (so
    ground stations do not take it for a second vehicle), base_mode HIL_ENABLED, custom_mode bit 0
    = lockstep, system_status ACTIVE while stepping, STANDBY otherwise."""
    return mavlink.MAVLink_heartbeat_message(
        type=mavlink.MAV_TYPE_ONBOARD_CONTROLLER, autopilot=mavlink.MAV_AUTOPILOT_INVALID,
        base_mode=MAV_MODE_FLAG_HIL, custom_mode=SIMULATOR_CUSTOM_MODE_LOCKSTEP if lockstep else 0,
        system_status=mavlink.MAV_STATE_ACTIVE if running else mavlink.MAV_STATE_STANDBY,
        mavlink_version=MAVLINK_VERSION_FIELD)


@dataclass(frozen=True, slots=True)
class PeerHeartbeat:
    """What a HEARTBEAT says about its sender. `role` is "autopilot", "simulator" or "other"."""

    role: str
    hil: bool
    armed: bool
    custom_mode: int
    system_status: int


@never_raises
def decode_heartbeat(msg) -> Decoded:
    """HEARTBEAT -> (PeerHeartbeat, None), or (None, "wrong_message")."""
    if getattr(msg, "get_type", lambda: None)() != "HEARTBEAT":
        return None, "wrong_message"
    if msg.type == mavlink.MAV_TYPE_SUBMARINE and msg.autopilot != mavlink.MAV_AUTOPILOT_INVALID:
        role = "autopilot"
    elif msg.type == mavlink.MAV_TYPE_ONBOARD_CONTROLLER and msg.base_mode & MAV_MODE_FLAG_HIL:
        role = "simulator"
    else:
        role = "other"
    return PeerHeartbeat(role=role, hil=bool(msg.base_mode & MAV_MODE_FLAG_HIL),
                         armed=bool(msg.base_mode & MAV_MODE_FLAG_ARMED),
                         custom_mode=int(msg.custom_mode), system_status=int(msg.system_status)), None
