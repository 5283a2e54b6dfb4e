"""Geometry of one straight leg A -> B in the local NED frame (metres, depth positive down).

`leg_geometry` runs once when a leg is set up (sqrt and atan2 happen there, in float, then the results
are converted to the configuration's numbers). `track_errors` runs every frame with multiply and add only.

Conventions (the paper's Figs. 2 and 3):
- psi0_rad: course of the leg, atan2(east, north), in (-pi, pi].
- theta0_rad: path angle, positive when the leg climbs (depth decreasing): AB of the reference mission
  descends, about -4.76 deg.
- d1_m: horizontal cross-track error, positive when the vehicle is to the RIGHT of the leg.
- d2_m: vertical track error, positive when the vehicle is ABOVE the leg, measured in the vertical plane
  that contains the leg (along the unit normal "up" that lies in that plane, perpendicular to the leg).
- along_m: progress along the leg from A (3-D projection); B's normal plane is crossed at along_m = length_m.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith

HOLD_LEG_LENGTH_M = 1000.0  # nominal length of the hold leg; nothing is captured on it


@dataclass(frozen=True)
class LegGeometry:
    """Constants of one leg, in the numbers of one Arith (floats, or Q16_16 with Q2_30 unit vectors)."""

    a_n: Any
    a_e: Any
    a_d: Any
    b_n: Any
    b_e: Any
    b_d: Any
    t_n: Any  # unit vector A -> B (3-D)
    t_e: Any
    t_d: Any
    right_n: Any  # horizontal unit normal to the right of the course
    right_e: Any
    up_n: Any  # unit normal in the leg's vertical plane, pointing up (depth decreasing)
    up_e: Any
    up_d: Any
    length_m: Any
    psi0_rad: Any
    theta0_rad: Any


@dataclass(frozen=True)
class TrackErrors:
    """Where the vehicle is relative to the leg (numbers of the leg's Arith)."""

    d1_m: Any
    d2_m: Any
    along_m: Any


def leg_geometry(ar: Arith, a_ned: tuple, b_ned: tuple) -> LegGeometry:
    """Constants of the leg from A to B (NED metres). Refuses a leg with no horizontal course.

    Raises ValueError when the horizontal length is zero: the course, and so the cross-track
    direction, is undefined (mission validation refuses such legs earlier with a clearer message).
    """
    an, ae, ad = (float(v) for v in a_ned)
    bn, be, bd = (float(v) for v in b_ned)
    dn, de, dd = bn - an, be - ae, bd - ad
    horizontal = math.hypot(dn, de)
    if not horizontal > 0.0:
        raise ValueError(f"leg {a_ned} -> {b_ned} has no horizontal extent: course undefined")
    length = math.sqrt(dn * dn + de * de + dd * dd)
    psi0 = math.atan2(de, dn)
    theta0 = math.atan2(-dd, horizontal)
    c_psi, s_psi = dn / horizontal, de / horizontal
    c_th, s_th = horizontal / length, -dd / length
    num, unit = ar.num, ar.unit
    return LegGeometry(
        a_n=num(an), a_e=num(ae), a_d=num(ad),
        b_n=num(bn), b_e=num(be), b_d=num(bd),
        t_n=unit(dn / length), t_e=unit(de / length), t_d=unit(dd / length),
        right_n=unit(-s_psi), right_e=unit(c_psi),
        up_n=unit(-s_th * c_psi), up_e=unit(-s_th * s_psi), up_d=unit(-c_th),
        length_m=num(length), psi0_rad=num(psi0), theta0_rad=num(theta0),
    )


def hold_leg_geometry(ar: Arith, a_ned: tuple, b_ned: tuple) -> LegGeometry:
    """The hold leg after the last waypoint B: from B along the final leg's course, at B's depth."""
    an, ae, _ = (float(v) for v in a_ned)
    bn, be, bd = (float(v) for v in b_ned)
    dn, de = bn - an, be - ae
    horizontal = math.hypot(dn, de)
    if not horizontal > 0.0:
        raise ValueError(f"leg {a_ned} -> {b_ned} has no horizontal extent: course undefined")
    scale = HOLD_LEG_LENGTH_M / horizontal
    return leg_geometry(ar, (bn, be, bd), (bn + dn * scale, be + de * scale, bd))


def track_errors(leg: LegGeometry, north_m, east_m, depth_m) -> TrackErrors:
    """Cross-track d1 (right +), vertical d2 (above +) and along-track progress, metres."""
    rn = north_m - leg.a_n
    re = east_m - leg.a_e
    rd = depth_m - leg.a_d
    return TrackErrors(
        d1_m=rn * leg.right_n + re * leg.right_e,
        d2_m=rn * leg.up_n + re * leg.up_e + rd * leg.up_d,
        along_m=rn * leg.t_n + re * leg.t_e + rd * leg.t_d,
    )
