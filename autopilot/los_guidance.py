"""Heading laws for strong currents, alternatives to the paper's multi-mode law (autopilot/guidance.py) selected by
GUID_LAW (docs/guidance.md, "Heading laws for strong currents"): line of sight about the course over the ground
(ILOS, ALOS) and the closing-rate law (the default).

The closing angle is a COURSE angle, bounded, and the heading that realises it in the estimated current is
computed for that course (not for the track), so the vehicle keeps moving along the track while it closes:

    chi'   = atan(x),  x = clamp((d1 + sigma * y_int) / Delta, +-tan(chi_max))     ILOS (Borhaug, Pavlov and
    y_int' = U cos^2(chi') d1 / Delta   (= U Delta d1 / ((d1 + sigma y_int)^2 + Delta^2))  Pettersen 2008;
                                                                              Caharija et al. 2016)
    chi'   = atan(clamp(d1 / Delta, +-tan(chi_max))) + beta_hat, |chi'| <= chi_max   ALOS (Fossen 2023)
    beta'  = gamma cos(chi'_los) d1     (= gamma Delta d1 / sqrt(Delta^2 + d1^2)), |beta| <= beta_max
    course_com = psi0 - chi'
    crab'  = asin(-(c . r') / U),  r' = sin(chi') t + cos(chi') r   (right normal of the commanded course)
    psi_com    = psi0 - chi' + crab'                                  (crab' = 0 without the observer)

Closing-rate law (GUID_LAW 3, the project's): the closing angle beyond the crab that closes the track at
d1' = -d1 / T, bounded by how far beyond the crab it may go and by a floor on the progress along the track:

    s_c    = -(c . r) / U,  crab = asin(s_c)                              (the track's crab, as the paper law's)
    psi'   = d1 / (T U cos(crab))                                         (1/cos by its series in s_c^2)
    psi'  in [-L, L]  and  |crab - psi'| <= A,  cos A = (v_min - c . t) / U    (A = 90 deg - asin(.), in
                                                                  [45.6, 90] deg: asin's argument <= 0.7)
    psi_com = psi0 + crab - psi'

Near the track d1' = U sin(crab - psi') + c . r = -U cos(crab) psi' = -d1 / T whatever the current: LOS with a
look-ahead time T (Delta = T times the ground speed), which a fixed Delta cannot give when the ground speed is
0.5-2.5 m/s in a 2 kn current. Far from it the heading may turn L beyond the crab (the paper's 45 deg by
default), but never so far that the progress U cos(heading offset) + c . t drops below v_min (in a current
across the track the fastest closing is almost square to it; with a head current that would go backwards).

Approach speed (GUID_APP_SPD, GUID_APP_D_M = D; used with the closing-rate law): the speed command is the leg's
within D/2 of the track and u_app from D on, linear between, never below the leg's; heading square to a current
across the track closes at U - c_r, so the speed is the lever left once the heading is at its bound.

d1 is the cross-track error (m, + right), Delta the look-ahead distance, t and r the leg's horizontal unit
vectors, c the observer's current estimate, U the leg's speed command through the water. The LOS laws return
chi' - crab' and the closing-rate law psi' - crab, so that psi_com = psi0 - (that) in both.

Per frame: multiply, add, compare; atan by the odd polynomial of Abramowitz and Stegun 4.4.49 on [-1, 1]
(|error| <= 1e-5 rad), so chi_max <= 45 deg; sin/cos/asin by the polynomials of arith.py. 1/Delta, tan(chi_max)
and the integral bounds are computed at configuration. The integral state restarts at zero on every leg.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from autopilot.arith import Arith, asin_approx, clamp_sym, sin_cos_approx

LOS_ILOS = 1
LOS_ALOS = 2
LOS_RATE = 3
LOS_NAMES = {LOS_ILOS: "ILOS", LOS_ALOS: "ALOS", LOS_RATE: "RATE"}

# atan(x) ~ x * (a1 + a3 x^2 + a5 x^4 + a7 x^6 + a9 x^8) on [-1, 1]: Abramowitz and Stegun, Handbook of
# Mathematical Functions, formula 4.4.49 (|error| <= 1e-5).
ATAN_COEFFS = (0.9998660, -0.3302995, 0.1801410, -0.0851330, 0.0208351)
CHI_MAX_LIMIT_DEG = 45.0
# 1/cos(asin(s)) = (1 - q)^(-1/2), q = s^2 <= ASIN_ARG_MAX^2 = 0.49: the binomial series to q^7 (0.5 % short at
# q = 0.49, a gain error only).
SEC_COEFFS = tuple(math.comb(2 * k, k) / 4.0 ** k for k in range(8))
RATE_LIM_MAX_DEG = 90.0
# Below this speed command the closing-rate gain is taken at this speed (1/U is 0 there, see frame.py).
RATE_MIN_SPEED_M_S = 0.2


@dataclass(frozen=True)
class LosParams:
    """Constants of the LOS law, in the numbers of `ar`."""

    ar: Arith
    variant: int          # LOS_ILOS or LOS_ALOS
    inv_delta_per_m: Any  # 1 / look-ahead distance
    ratio_max: Any        # tan(chi_max) (<= 1)
    chi_max_rad: Any      # the bound of the closing course (the polynomial's 1e-5 rad excess is clipped)
    sigma: Any            # ILOS: weight of y_int in the LOS argument (-)
    gamma: Any            # ALOS: adaptation gain, rad/(m*s)
    integ_max: Any        # ILOS |y_int| bound (m); ALOS |beta_hat| bound (rad)
    dt_s: Any
    crab: bool            # GUID_CUR_FF: heading about the commanded course in the observer's current
    atan_coeffs: tuple
    # closing-rate law (LOS_RATE) only
    inv_t_per_s: Any = None     # 1 / T
    lim_rad: Any = None         # L: closing angle beyond the crab
    v_min_m_s: Any = None       # progress floor along the track
    inv_u_slow_s_m: Any = None  # 1 / RATE_MIN_SPEED_M_S, for a leg whose 1/U is given as 0
    sec_coeffs: tuple = ()


@dataclass(frozen=True)
class LosState:
    integ: Any  # ILOS y_int (m) or ALOS beta_hat (rad)


@dataclass(frozen=True)
class LosInfo:
    chi_rad: Any      # commanded course offset from the leg course (+ = left of it, toward the track from the right)
    crab_rad: Any     # heading minus commanded course
    integ: Any
    saturated: bool   # the LOS ratio was clamped at tan(chi_max)


def make_rate_params(ar: Arith, t_s: float, lim_deg: float, v_min_m_s: float, dt_s: float, crab: bool) -> LosParams:
    """Config time: the closing-rate law with time constant t_s, closing angle beyond the crab <= lim_deg,
    progress along the track >= v_min_m_s."""
    if not (t_s > 0.0 and 0.0 < lim_deg <= RATE_LIM_MAX_DEG and dt_s > 0.0 and math.isfinite(v_min_m_s)):
        raise ValueError("closing-rate law: t_s > 0, 0 < lim_deg <= 90, dt_s > 0 and a finite v_min required")
    base = make_los_params(ar, LOS_ILOS, 1.0, CHI_MAX_LIMIT_DEG, 0.0, 0.0, dt_s, crab)
    return replace(base, variant=LOS_RATE, inv_t_per_s=ar.num(1.0 / t_s), lim_rad=ar.num(math.radians(lim_deg)),
                   v_min_m_s=ar.num(v_min_m_s), inv_u_slow_s_m=ar.num(1.0 / RATE_MIN_SPEED_M_S),
                   sec_coeffs=ar.vec(SEC_COEFFS))


def make_los_params(ar: Arith, variant: int, lookahead_m: float, chi_max_deg: float, ki: float,
                    integ_limit: float, dt_s: float, crab: bool) -> LosParams:
    """Config time. ki is sigma (ILOS, -) or gamma (ALOS, rad/(m s)); integ_limit is the |y_int| bound in m
    (ILOS) or the |beta_hat| bound in deg (ALOS)."""
    if variant not in (LOS_ILOS, LOS_ALOS):
        raise ValueError(f"LOS variant {variant!r}: expected {LOS_ILOS} (ILOS) or {LOS_ALOS} (ALOS)")
    if not (lookahead_m > 0.0 and 0.0 < chi_max_deg <= CHI_MAX_LIMIT_DEG and dt_s > 0.0 and ki >= 0.0):
        raise ValueError("LOS: lookahead_m > 0, 0 < chi_max_deg <= 45, dt_s > 0 and ki >= 0 required")
    ratio_max = math.tan(math.radians(chi_max_deg))
    if variant == LOS_ILOS:
        bound = min(integ_limit, lookahead_m * ratio_max / ki) if ki > 0.0 else 0.0
    else:
        bound = math.radians(integ_limit) if ki > 0.0 else 0.0
    return LosParams(ar=ar, variant=variant, inv_delta_per_m=ar.num(1.0 / lookahead_m),
                     ratio_max=ar.num(min(ratio_max, 1.0)), chi_max_rad=ar.num(math.radians(chi_max_deg)),
                     sigma=ar.num(ki if variant == LOS_ILOS else 0.0),
                     gamma=ar.num(ki if variant == LOS_ALOS else 0.0), integ_max=ar.num(bound), dt_s=ar.num(dt_s),
                     crab=bool(crab), atan_coeffs=ar.vec(ATAN_COEFFS))


def initial_los_state(p: LosParams) -> LosState:
    return LosState(integ=p.ar.zero)


def atan_unit(p: LosParams, x):
    """atan(x) for |x| <= 1 (multiply and add only)."""
    x2 = x * x
    c = p.atan_coeffs
    return x * (c[0] + x2 * (c[1] + x2 * (c[2] + x2 * (c[3] + x2 * c[4]))))


def los_step(p: LosParams, s: LosState, d1_m, current_along_m_s, current_right_m_s, u_m_s, inv_u_s_m):
    """One frame. current_along/right: the observer's current on the leg's t and r (m/s); u_m_s and
    inv_u_s_m: the leg's speed command and its inverse (0 for no crab). Returns (psi_corr_rad, state, info)
    with psi_com = psi0 - psi_corr."""
    ar = p.ar
    if p.variant == LOS_RATE:
        return _rate_step(p, s, d1_m, current_along_m_s, current_right_m_s, u_m_s, inv_u_s_m)
    if p.variant == LOS_ILOS:
        x, saturated = clamp_sym((d1_m + p.sigma * s.integ) * p.inv_delta_per_m, p.ratio_max)
        chi = atan_unit(p, x)
        _, cos_chi = sin_cos_approx(ar, chi)
        integ, _ = clamp_sym(s.integ + u_m_s * cos_chi * cos_chi * d1_m * p.inv_delta_per_m * p.dt_s, p.integ_max)
    else:
        x, saturated = clamp_sym(d1_m * p.inv_delta_per_m, p.ratio_max)
        chi_los = atan_unit(p, x)
        _, cos_los = sin_cos_approx(ar, chi_los)
        integ, _ = clamp_sym(s.integ + p.gamma * cos_los * d1_m * p.dt_s, p.integ_max)
        chi = chi_los + integ
    chi, _ = clamp_sym(chi, p.chi_max_rad)
    if p.crab:
        sin_chi, cos_chi = sin_cos_approx(ar, chi)
        across = sin_chi * current_along_m_s + cos_chi * current_right_m_s
        crab, _ = asin_approx(ar, -across * inv_u_s_m)
    else:
        crab = ar.zero
    return chi - crab, LosState(integ=integ), LosInfo(chi_rad=chi, crab_rad=crab, integ=integ, saturated=saturated)


def _series(coeffs: tuple, q):
    acc = coeffs[-1]
    for c in coeffs[-2::-1]:
        acc = c + q * acc
    return acc


def _rate_step(p: LosParams, s: LosState, d1_m, c_along, c_right, u_m_s, inv_u_s_m):
    """The closing-rate law (module docstring); info.chi_rad is the closing angle beyond the crab, psi'."""
    ar = p.ar
    inv_u = p.inv_u_slow_s_m if inv_u_s_m == ar.zero else inv_u_s_m
    if p.crab:
        s_c, _ = clamp_sym((ar.zero - c_right) * inv_u_s_m, ar.asin_arg_max)
        crab, _ = asin_approx(ar, s_c)
        sec = _series(p.sec_coeffs, s_c * s_c)
        a = (p.v_min_m_s - c_along) * inv_u_s_m
    else:
        crab, sec = ar.zero, ar.one
        a = p.v_min_m_s * inv_u_s_m
    if a < ar.zero:
        a = ar.zero
    reach = ar.half_pi - asin_approx(ar, a)[0]          # A: the largest heading offset that keeps v_min
    lo, hi = crab - reach, crab + reach
    if lo < ar.zero - p.lim_rad:
        lo = ar.zero - p.lim_rad
    if hi > p.lim_rad:
        hi = p.lim_rad
    corr = d1_m * p.inv_t_per_s * inv_u * sec
    saturated = True
    if corr > hi:
        corr = hi
    elif corr < lo:
        corr = lo
    else:
        saturated = False
    return corr - crab, s, LosInfo(chi_rad=corr, crab_rad=crab, integ=s.integ, saturated=saturated)


@dataclass(frozen=True)
class ApproachParams:
    """The approach speed (GUID_APP_SPD_M_S, GUID_APP_D_M), in the numbers of `ar`."""

    ar: Arith
    u_app_m_s: Any      # speed through the water far from the track
    inv_half_d_per_m: Any   # 2 / D: the command is the leg's speed at |d1| <= D/2 and u_app at |d1| >= D


def make_approach_params(ar: Arith, u_app_m_s: float, d_full_m: float) -> ApproachParams | None:
    """Config time: None (off) when u_app_m_s is 0."""
    if u_app_m_s <= 0.0:
        return None
    if not (d_full_m > 0.0 and math.isfinite(u_app_m_s)):
        raise ValueError("approach speed: d_full_m > 0 and a finite speed required")
    return ApproachParams(ar=ar, u_app_m_s=ar.num(u_app_m_s), inv_half_d_per_m=ar.num(2.0 / d_full_m))


def approach_speed(p: ApproachParams, d1_m, u_leg_m_s):
    """The speed command while closing the track: the leg's speed within D/2 of it, the approach speed from D
    on, linear between; never below the leg's speed (m, m/s)."""
    ar = p.ar
    gap = p.u_app_m_s - u_leg_m_s
    if gap <= ar.zero:
        return u_leg_m_s
    x = abs(d1_m) * p.inv_half_d_per_m - ar.one
    if x <= ar.zero:
        return u_leg_m_s
    if x >= ar.one:
        return p.u_app_m_s
    return u_leg_m_s + gap * x
