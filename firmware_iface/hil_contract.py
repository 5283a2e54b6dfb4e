"""The numbers of the HIL contract (docs/hil-interface.md) in one place: identities, rates,
periods, timeouts, actuator scaling and home. Both processes take their defaults from here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

# --- identities ----------------------------------------------------------------------------------
AUTOPILOT_SYSTEM_ID = 1
AUTOPILOT_COMPONENT_ID = mavlink.MAV_COMP_ID_AUTOPILOT1          # 1
# The simulator stands in for the vehicle's own sensors, so it belongs to the vehicle's system,
# as a private-network component (MAV_COMP_ID_USER1) distinct from the autopilot.
SIMULATOR_SYSTEM_ID = 1
SIMULATOR_COMPONENT_ID = mavlink.MAV_COMP_ID_USER1               # 25

# --- time base -----------------------------------------------------------------------------------
SIM_STEP_US = 10_000            # plant step, 100 Hz
CONTROL_PERIOD_US = 500_000     # autopilot frame, 2 Hz; lockstep boundaries t_k = k * 500 ms
HEARTBEAT_PERIOD_US = 1_000_000

# --- defaults for the link parameters --------------------------------------------------------------
DEFAULT_STATE_RATE_HZ = 20.0    # real-time ODOMETRY (and HIL_STATE_QUATERNION) stream
DEFAULT_FS_TIMEOUT_US = 1_500_000       # autopilot: no valid state this long -> failsafe
DEFAULT_COMMAND_HOLD_US = 1_500_000     # simulator: hold last command this long, then safe action
DEFAULT_LOCKSTEP_RESEND_US = 200_000    # simulator: re-send the boundary sample after this (wall)
DEFAULT_LOCKSTEP_TIMEOUT_US = 10_000_000  # simulator: give up with an error after this (wall)


@dataclass(frozen=True, slots=True)
class ActuatorScaling:
    """Full-scale values behind the normalised HIL_ACTUATOR_CONTROLS channels (link parameters)."""

    rudder_max_rad: float = math.radians(20.0)
    stern_plane_max_rad: float = math.radians(20.0)
    propeller_max_rpm: float = 1500.0

    def __post_init__(self) -> None:
        for name in ("rudder_max_rad", "stern_plane_max_rad", "propeller_max_rpm"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"ActuatorScaling.{name} must be a finite positive number, got {value!r}")


def scaling_from_limits(rudder_max_deg: float, stern_max_deg: float, rpm_max: float) -> ActuatorScaling:
    """The link's full scales for a vehicle's actuator limits (a vehicle file's [actuators], a gains file's
    [limits]): one configuration, so both processes scale the wire by the same numbers."""
    return ActuatorScaling(rudder_max_rad=math.radians(rudder_max_deg), stern_plane_max_rad=math.radians(stern_max_deg),
                           propeller_max_rpm=float(rpm_max))


@dataclass(frozen=True, slots=True)
class Home:
    """Origin of the local NED frame: geodetic latitude/longitude (degrees) and altitude (m AMSL)."""

    lat_deg: float = 36.80
    lon_deg: float = -121.90
    alt_m: float = 0.0

    def __post_init__(self) -> None:
        checks = (("lat_deg", -89.0, 89.0), ("lon_deg", -180.0, 180.0), ("alt_m", -11000.0, 9000.0))
        for name, low, high in checks:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
                raise ValueError(f"Home.{name} must be finite within [{low}, {high}], got {value!r}")


DEFAULT_SCALING = ActuatorScaling()
DEFAULT_HOME = Home()
