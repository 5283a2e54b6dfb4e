"""The records that cross the firmware's edge: what the autopilot reads each frame, what it writes.

These are the contract between the decoders in `firmware_iface` (or the in-process bench) and the
control laws. All quantities SI; angles in radians; body frame x forward, y starboard, z down;
position in the local NED frame about home (depth = down).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class NavInput:
    """One consistent navigation snapshot, latched at the start of a frame.

    Body velocities are relative to the water (a speed log / DVL water-track): the linearised
    steering and diving models that the sliding-mode laws are designed on are written in them.
    """

    t_us: int
    north_m: float
    east_m: float
    depth_m: float
    roll_rad: float
    pitch_rad: float
    heading_rad: float
    u_m_s: float
    v_m_s: float
    w_m_s: float
    p_rad_s: float
    q_rad_s: float
    r_rad_s: float


@dataclass(frozen=True, slots=True)
class ActuatorCommand:
    """Actuator set-points written at the end of a frame (held until the next one).

    Sign conventions follow the NPS AUV data: positive rudder gives a yaw moment to port (the
    vehicle turns left); positive stern plane gives a nose-down moment.
    """

    rudder_rad: float
    stern_plane_rad: float
    propeller_rpm: float


NEUTRAL_STOP = ActuatorCommand(rudder_rad=0.0, stern_plane_rad=0.0, propeller_rpm=0.0)
