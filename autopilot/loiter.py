"""Loiter: hold a circle of radius R about a point, over the ground, in a current (NAV_LOITER_TIME, MIS_END_ACT 2).

Line-of-sight path following (as for a leg, autopilot/los_guidance.py) with the circle as the path: the course
is the circle's tangent turned toward the circle by the arctangent of the radial error over a look-ahead
distance, and the heading is that course plus the crab that holds it in the current observer's estimate:

    u = (p - c) / R,  r = u / |u|,  e = (|u| - 1) R            position in radii, radial unit, radial error (+ out)
    t = lam (-r_e, r_n)                                         tangent; lam +1 clockwise seen from above, -1 counter
    beta = lam atan(clamp(e / Delta, +-1))                      toward the circle, at most 45 deg
    d = rot(t, beta)                                            course over the ground to fly
    crab = asin(-(c_hat . right(d)) / U)                        as the LOS law's (autopilot/los_guidance.py)
    h_d = rot(d, crab),  delta = angle(heading -> h_d)          the heading to fly, relative to the heading now
    ff = lam T_ff (U + c_hat . d) / R                           the lead a steady turn at the circle's rate needs
    psi_com = psi + clamp(delta + ff, +-limit)

T_ff is the heading controller's lag per unit turn rate: on its sliding surface sigma = h_psi psi~ + h_v v + r = 0 a
steady turn at rate r holds psi - psi_com = -r / h_psi, so T_ff = 1 / h_psi (the gains file's heading h[0]).
In still water at R 42 m the circle is flown 0.8 m outside with the lead, 1.3 m without (the sway term h_v v
is not led).

Per frame only multiply, add and compare: 1/R, 1/Delta and the limit are configuration; 1/|u| is Newton's
inverse square root (LOITER_NEWTON_STEPS steps) from a first guess picked by comparing |u|^2 with powers of 4,
so it holds from R/16 to 16 R (beyond: the guess of the last bucket, and delta at its limit by its sign);
sin/cos/asin are arith.py's polynomials, atan the LOS law's. delta is asin(cross(h, h_d)) while the two vectors
are within 44 deg (asin's domain), else the limit toward h_d (toward lam when h_d is within 3 deg of straight
behind).
Within R/16 of the centre the radial direction is not defined: the law turns at the limit toward lam, which
carries the vehicle out onto the circle. The law has no state: it runs again from scratch each frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith, asin_approx, clamp_sym, sin_cos_approx, wrap_pi
from autopilot.los_guidance import ATAN_COEFFS, atan_unit

LOITER_NEWTON_STEPS = 5
LOITER_BUCKETS = 4            # powers of 4 of |u|^2 each side of 1: |u| from 1/16 to 16
LOITER_RADIUS_FACTOR = 2.5    # automatic radius = this x the turning radius: 42 m, held in 1.5 kn (docs/guidance.md)


@dataclass(frozen=True)
class LoiterParams:
    """Constants of the loiter law, in the numbers of `ar`."""

    ar: Arith
    radius_m: Any
    inv_radius_per_m: Any
    inv_delta_per_m: Any
    limit_rad: Any            # |psi_com - psi| bound (GUID_H_LIM_DEG)
    ff_over_r: Any            # T_ff / R (s/m): the turn-rate lead per m/s of speed over the ground
    clockwise: bool
    atan_coeffs: tuple        # the LOS law's atan polynomial (los_guidance.atan_unit reads it)
    bucket_edges: tuple       # |u|^2 thresholds 4^k, k = -LOITER_BUCKETS+1 .. LOITER_BUCKETS
    bucket_guess: tuple       # 1/sqrt(2 * 4^k): first guess of 1/|u| per bucket (one more than the edges)
    small_u2: Any             # |u|^2 below which the radial direction is not defined ((1/16)^2)
    behind_sin: Any           # |sin| of "straight behind" (within 3 deg): turn toward lam there
    half: Any
    three_halves: Any


@dataclass(frozen=True)
class LoiterInfo:
    radial_error_m: Any       # + outside the circle
    beta_rad: Any             # course offset toward the circle
    crab_rad: Any
    delta_rad: Any            # psi_com - psi
    saturated: bool           # delta at its limit


def loiter_radius_m(radius_param_m: float, turn_radius_m: float) -> float:
    """The radius flown: the item's or the parameter's when non-zero (its sign is the direction and is dropped
    here), else LOITER_RADIUS_FACTOR x the turning radius."""
    return abs(radius_param_m) if radius_param_m != 0.0 else LOITER_RADIUS_FACTOR * turn_radius_m


def make_loiter_params(ar: Arith, radius_m: float, lookahead_m: float, limit_deg: float,
                       clockwise: bool = True, lead_s: float = 0.0) -> LoiterParams:
    """Config time; lead_s is T_ff (s, >= 0). ValueError for a radius or look-ahead that is not positive, a
    negative lead, or a limit outside (0, 45]."""
    if not (radius_m > 0.0 and lookahead_m > 0.0 and 0.0 < limit_deg <= 45.0 and lead_s >= 0.0):
        raise ValueError(f"loiter: radius {radius_m!r} m and look-ahead {lookahead_m!r} m must be > 0 and the "
                         f"limit {limit_deg!r} deg in (0, 45]")
    ks = range(-LOITER_BUCKETS + 1, LOITER_BUCKETS + 1)
    edges = tuple(4.0 ** k for k in ks)
    guesses = tuple(1.0 / math.sqrt(2.0 * 4.0 ** k) for k in range(-LOITER_BUCKETS, LOITER_BUCKETS + 1))
    return LoiterParams(ar=ar, radius_m=ar.num(radius_m), inv_radius_per_m=ar.num(1.0 / radius_m),
                        inv_delta_per_m=ar.num(1.0 / lookahead_m), limit_rad=ar.num(math.radians(limit_deg)),
                        ff_over_r=ar.num(lead_s / radius_m),
                        clockwise=bool(clockwise), atan_coeffs=ar.vec(ATAN_COEFFS), bucket_edges=ar.vec(edges),
                        bucket_guess=ar.vec(guesses), small_u2=ar.num(1.0 / 256.0),
                        behind_sin=ar.num(math.sin(math.radians(3.0))), half=ar.num(0.5),
                        three_halves=ar.num(1.5))


def inv_sqrt(p: LoiterParams, x):
    """1/sqrt(x) for x > 0: the bucket's guess, then LOITER_NEWTON_STEPS Newton steps (multiply, add only)."""
    y = p.bucket_guess[-1]
    for edge, guess in zip(p.bucket_edges, p.bucket_guess):
        if x < edge:
            y = guess
            break
    for _ in range(LOITER_NEWTON_STEPS):
        y = y * (p.three_halves - p.half * x * y * y)
    return y


def _rotate(v: tuple, s, c) -> tuple:
    """v = (north, east) turned by the angle with sine s and cosine c (+ = clockwise seen from above)."""
    return v[0] * c - v[1] * s, v[0] * s + v[1] * c


def loiter_step(p: LoiterParams, centre_n_m, centre_e_m, north_m, east_m, heading_rad, current_n_m_s,
                current_e_m_s, u_m_s, inv_u_s_m):
    """One frame of the loiter about (centre_n_m, centre_e_m). heading_rad in (-pi, pi]; current: the observer's
    estimate (m/s); u_m_s, inv_u_s_m: the speed command through the water and its inverse (0: no crab).
    Returns (psi_com, info)."""
    ar = p.ar
    lam = ar.one if p.clockwise else -ar.one
    un = (north_m - centre_n_m) * p.inv_radius_per_m
    ue = (east_m - centre_e_m) * p.inv_radius_per_m
    u2 = un * un + ue * ue
    hs, hc = sin_cos_approx(ar, heading_rad)
    if u2 < p.small_u2:               # at the centre: no radial direction; turn out at the limit
        delta = lam * p.limit_rad
        info = LoiterInfo(radial_error_m=-p.radius_m, beta_rad=ar.zero, crab_rad=ar.zero, delta_rad=delta,
                          saturated=True)
        return wrap_pi(ar, heading_rad + delta), info
    far = not u2 < p.bucket_edges[-1]        # beyond 16 R: only the direction of each vector is used
    q = p.bucket_guess[-1] if far else inv_sqrt(p, u2)
    rn, re = un * q, ue * q
    err = (u2 * q - ar.one) * p.radius_m
    x, _ = clamp_sym(err * p.inv_delta_per_m, ar.one)
    beta = lam * atan_unit(p, x)
    bs, bc = sin_cos_approx(ar, beta)
    dn, de = _rotate((-lam * re, lam * rn), bs, bc)
    across = current_n_m_s * (-de) + current_e_m_s * dn          # the current on the course's right normal
    crab = ar.zero if far else asin_approx(ar, -across * inv_u_s_m)[0]
    cs, cc = sin_cos_approx(ar, crab)
    hdn, hde = _rotate((dn, de), cs, cc)
    sin_d = hc * hde - hs * hdn
    cos_d = hc * hdn + hs * hde
    if cos_d > ar.zero and abs(sin_d) <= ar.asin_arg_max and not far:
        delta, _ = asin_approx(ar, sin_d)
        lead = lam * p.ff_over_r * (u_m_s + current_n_m_s * dn + current_e_m_s * de)
        delta, saturated = clamp_sym(delta + lead, p.limit_rad)
    else:
        toward = lam if cos_d < ar.zero and abs(sin_d) < p.behind_sin else sin_d
        delta, saturated = (p.limit_rad if toward > ar.zero else -p.limit_rad), True
    info = LoiterInfo(radial_error_m=err, beta_rad=beta, crab_rad=crab, delta_rad=delta, saturated=saturated)
    return wrap_pi(ar, heading_rad + delta), info


def make_mission_loiters(ar: Arith, mission, params, lead_s: float = 0.0) -> tuple:
    """Config time: (LoiterParams per waypoint, (north, east) centre per waypoint) for a Mission and a ParamSet:
    the waypoint's NAV_LOITER_TIME radius when non-zero, else LOIT_RAD_M, else the automatic radius; the sign
    is the direction (+ or automatic: clockwise); lead_s: T_ff."""
    laws, centres = [], []
    for wp in mission.waypoints:
        signed = wp.loiter_radius_m if wp.loiter_radius_m != 0.0 else params["LOIT_RAD_M"]
        laws.append(make_loiter_params(ar, loiter_radius_m(signed, params["WP_TURN_R_M"]), params["LOIT_LA_M"],
                                       params["GUID_H_LIM_DEG"], clockwise=signed >= 0.0, lead_s=lead_s))
        centres.append((ar.num(wp.north_m), ar.num(wp.east_m)))
    return tuple(laws), tuple(centres)
