"""The pure mapping between the bench's records and the HIL wire's MAVLink messages: one import
point for both processes.

    simulator -> autopilot   ODOMETRY               control-grade state  -> StateSample(NavInput)
                             HIL_STATE_QUATERNION   global state for loggers / ground stations
                             HEARTBEAT              simulator identity and mode
    autopilot -> simulator   HIL_ACTUATOR_CONTROLS  ActuatorCommand, stamped with the answered sample
                             HEARTBEAT              autopilot identity, HIL flag, arming, mode

No I/O, no clock, no state beyond counters. Encoders take records and return pymavlink message
objects; decoders take message objects and return `(record, None)` or `(None, reason)`, never
raising on anything a peer can send. `StateDecoder` / `ActuatorDecoder` count the reasons.
The code lives in hil_state (state samples), hil_commands (actuators, heartbeats) and
hil_decoding (shared helpers). Field-by-field meaning, units, quantisation: docs/hil-interface.md.
"""
from firmware_iface.hil_commands import (
    CONTROL_TOLERANCE,
    LOCKSTEP_FLAG,
    MAV_MODE_FLAG_ARMED,
    MAV_MODE_FLAG_HIL,
    MAVLINK_VERSION_FIELD,
    MISSION_COMPLETE_FLAG,
    SIMULATOR_CUSTOM_MODE_LOCKSTEP,
    ActuatorDecoder,
    ActuatorSample,
    AutopilotMode,
    PeerHeartbeat,
    actuator_controls_from_command,
    autopilot_heartbeat,
    autopilot_mode_of,
    custom_mode_of,
    decode_actuator_controls,
    decode_heartbeat,
    simulator_heartbeat,
)
from firmware_iface.hil_decoding import MAX_TIME_USEC, DecodeCounters, Decoded
from firmware_iface.hil_state import (
    DEFAULT_STATE_LIMITS,
    ODOMETRY_QUALITY_FAILED,
    ODOMETRY_QUALITY_GOOD,
    UNKNOWN_COVARIANCE,
    GlobalState,
    StateDecoder,
    StateLimits,
    StateSample,
    decode_hil_state_quaternion,
    decode_odometry,
    hil_state_quaternion_from_snapshot,
    odometry_from_snapshot,
)

__all__ = [
    "CONTROL_TOLERANCE", "LOCKSTEP_FLAG", "MAV_MODE_FLAG_ARMED", "MAV_MODE_FLAG_HIL", "MAVLINK_VERSION_FIELD",
    "MISSION_COMPLETE_FLAG", "SIMULATOR_CUSTOM_MODE_LOCKSTEP", "ActuatorDecoder", "ActuatorSample", "AutopilotMode",
    "PeerHeartbeat",
    "actuator_controls_from_command", "autopilot_heartbeat", "autopilot_mode_of", "custom_mode_of",
    "decode_actuator_controls", "decode_heartbeat",
    "simulator_heartbeat", "MAX_TIME_USEC", "DecodeCounters", "Decoded", "DEFAULT_STATE_LIMITS",
    "ODOMETRY_QUALITY_FAILED", "ODOMETRY_QUALITY_GOOD", "UNKNOWN_COVARIANCE", "GlobalState", "StateDecoder",
    "StateLimits", "StateSample", "decode_hil_state_quaternion", "decode_odometry",
    "hil_state_quaternion_from_snapshot", "odometry_from_snapshot",
]
