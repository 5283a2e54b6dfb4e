"""The sensor samples that cross the firmware's edge into the navigation filter.

The contract between the decoders in `firmware_iface` (or the in-process bench) and autopilot.nav.filter.
SI units, angles in radians, body frame x forward, y starboard, z down, positions in the local NED frame
about home. `t_us` is the time the quantity was measured (an acoustic fix reaches the firmware later than
that: the filter applies it at its measurement time).
"""
from __future__ import annotations

from dataclasses import dataclass

FIX_USBL = 0
FIX_GPS = 1
FIX_SOURCE_NAMES = {FIX_USBL: "usbl", FIX_GPS: "gps"}


@dataclass(frozen=True, slots=True)
class AhrsSample:
    """Attitude (roll, pitch, heading) and body rates (p, q, r) of the AHRS."""

    t_us: int
    roll_rad: float
    pitch_rad: float
    heading_rad: float
    p_rad_s: float
    q_rad_s: float
    r_rad_s: float


@dataclass(frozen=True, slots=True)
class DvlSample:
    """One DVL ping: bottom-track velocity (over the ground) when the seabed is in range, water-track
    velocity (through the water, the reference layer close to the vehicle) when valid; body frame."""

    t_us: int
    bottom_valid: bool
    bt_u_m_s: float
    bt_v_m_s: float
    bt_w_m_s: float
    water_valid: bool
    wt_u_m_s: float
    wt_v_m_s: float
    wt_w_m_s: float


@dataclass(frozen=True, slots=True)
class DepthSample:
    """Depth below the surface from the pressure sensor (m, down positive)."""

    t_us: int
    depth_m: float


@dataclass(frozen=True, slots=True)
class FixSample:
    """A horizontal position fix (USBL or surface GPS), with its one-sigma error per axis."""

    t_us: int
    north_m: float
    east_m: float
    sigma_m: float
    source: int


SAMPLE_TYPES = (AhrsSample, DvlSample, DepthSample, FixSample)
