"""The least speed at which the stern planes can hold a steep leg's path, as a table of the current along it.

At full plane the steady pitch of a vehicle with its centre of gravity below its centre of buoyancy is
sin(theta_max) = K u^2: the planes' moment grows with u^2 against a constant restoring moment. K (SMC_P_AUTH,
1/(m/s)^2) comes from the design tool's diving model (hil_sim/design: the steady theta per rad of plane at
u0, times the plane limit, over u0^2; NPS AUV 0.534, REMUS 100 0.636). A leg is flyable at water speed U when
its path angle through the water theta_w needs at most the fraction m (SPD_PITCH_USE) of that authority:
    sin|theta_w| <= m K U^2,    sin(theta_w - theta0) = sin(theta0) c_along / U
(theta_w from the current c_along along the leg, as frame._leg_pitch_crab). A following current steepens a
dive through the water (29 deg over the ground at 1.0 m/s in 1 kn is 42 deg through it), a head current
flattens it. The least such U, floored at the leg's own speed command and capped at SPD_MAX_M_S, is tabulated
per steep leg over c_along in [-C_RANGE, C_RANGE] at configuration; per frame it is a table read
(autopilot.lookup_table), together with its inverse for the crab angles.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.arith import Arith
from autopilot.lookup_table import LookupTable, make_table, table_value

C_RANGE_M_S = 1.6      # along-leg currents tabulated (3.1 kn); beyond it the edge value holds
C_PIECES = 16
_BISECT_STEPS = 40


@dataclass(frozen=True)
class SteepLegSpeed:
    """Speed floor of one steep leg: u(c_along) and 1/u(c_along), m/s and s/m."""

    speed: LookupTable
    inv_speed: LookupTable


def needed_speed(theta0_rad: float, c_along_m_s: float, k_auth: float, use: float, u_leg: float,
                 u_max: float) -> float:
    """Least water speed in [u_leg, u_max] at which the leg's path through the water uses at most `use` of the
    planes' authority (u_max when none does)."""
    def flyable(u: float) -> bool:
        arg = math.sin(theta0_rad) * c_along_m_s / u
        if abs(arg) >= 1.0:
            return False
        theta_w = theta0_rad + math.asin(arg)
        return abs(math.sin(theta_w)) <= use * k_auth * u * u

    if flyable(u_leg):
        return u_leg
    if not flyable(u_max):
        return u_max
    lo, hi = u_leg, u_max
    for _ in range(_BISECT_STEPS):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if flyable(mid) else (mid, hi)
    return hi


def make_steep_leg_speeds(ar: Arith, points, leg_speeds, k_auth: float, use: float, u_max: float) -> tuple:
    """Per leg: SteepLegSpeed, or None for a leg its own speed flies in any tabulated current (config time).
    k_auth <= 0 or use <= 0 turns the floor off (every entry None)."""
    out = []
    for (a, b, u_leg) in zip(points[:-1], points[1:], leg_speeds):
        horizontal = math.hypot(b[0] - a[0], b[1] - a[1])
        theta0 = math.atan2(-(b[2] - a[2]), horizontal)
        if k_auth <= 0.0 or use <= 0.0 or u_leg <= 0.0 or u_leg >= u_max:
            out.append(None)
            continue
        fn = lambda c, th=theta0, u=u_leg: needed_speed(th, c, k_auth, use, u, u_max)
        samples = [fn(-C_RANGE_M_S + 2.0 * C_RANGE_M_S * i / C_PIECES) for i in range(C_PIECES + 1)]
        if max(samples) <= u_leg:
            out.append(None)
            continue
        inverse = lambda c, f=fn: 1.0 / f(c)
        out.append(SteepLegSpeed(speed=make_table(ar, fn, -C_RANGE_M_S, C_RANGE_M_S, C_PIECES),
                                 inv_speed=make_table(ar, inverse, -C_RANGE_M_S, C_RANGE_M_S, C_PIECES)))
    return tuple(out)


def steep_leg_speed(s: SteepLegSpeed, c_along_m_s, u_com_m_s, inv_u_s_m):
    """(speed command, its inverse): the leg's, or the floor for the current along it when that is higher."""
    u = table_value(s.speed, c_along_m_s)
    if u > u_com_m_s:
        return u, table_value(s.inv_speed, c_along_m_s)
    return u_com_m_s, inv_u_s_m
