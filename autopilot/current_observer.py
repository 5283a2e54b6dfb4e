"""Ocean-current observer and the crab angle it gives a leg (an extension of the paper; docs/guidance.md,
"The ocean-current observer and the crab angle").

The navigation gives the position over the ground and the velocity through the water (u, v, w in the body
frame, a DVL water track). Their difference is the current. The observer is a second-order position
observer with the current as a constant bias state:

    predict   p_hat <- p_hat + (v_water_ned(k-1) + v_water_ned(k)) / 2 * dt + c_hat * dt
    correct   e = p - p_hat;  p_hat <- p_hat + k_pos * e;  c_hat <- c_hat + k_cur * e

per horizontal axis (north, east), with v_water_ned the horizontal rows of the body-to-NED rotation
R(phi, theta, psi) applied to (u, v, w): leaving the pitch out would read the 1-2 % of forward speed that a
10 deg pitch takes from the horizontal as a current along the heading. With both error-dynamics poles at
z0 = exp(-dt / tau): k_pos = 1 - z0^2, k_cur = (1 - z0)^2 / dt (config time). Position noise is filtered
with the time constant tau (GUID_CUR_TAU_S, default 10 s), so the estimate is smooth enough for a feedforward.

Fast start: nothing is known of the current at the first sample, so the n-th update uses the gains of
tau_n = min(tau, max(tau0, START_TAU_PER_S * n * dt)) (GUID_CUR_TAU0_S): a memory that grows with the time
flown, as a least-squares fit of the drift would. With tau0 = 1 s a step of current is 94 % in after 5 s and
99 % after 10 s (with tau = 10 s alone: 26 % after 10 s, 80 % after 30 s); the gains of those first frames are a
table built at configuration. A re-initialisation after a gap keeps the estimate and the steady gains.

The crab angle for a leg is the heading offset at which the water velocity cancels the current's component
across the leg: sin(crab) = -(c_hat . right) / U_cruise, crab = asin(...) (a polynomial, argument clamped
to +-0.7). Heading guidance then commands psi_com = psi0 + crab - psi', so the paper's psi' (and its
+-45 deg limit) acts about the course over the ground instead of the heading, and the integral only has
to remove what the estimate misses.

Per frame: multiply, add, compare (sin/cos/asin as polynomials, arith.py). A sample interval that is not
one frame period (a failsafe gap, a restart) re-initialises the position estimate and keeps the current.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith, asin_approx, clamp_sym, sin_cos_approx, wrap_pi

# Beyond this the estimate is not believed (a navigation jump): each axis is clamped to it.
CURRENT_ABS_MAX_M_S = 3.0
# Fast start: the time constant of the n-th update grows as this fraction of the time flown (0.3: within
# 10-20 % of a least-squares fit's noise over the same samples, tests/autopilot/test_current_observer.py).
START_TAU_PER_S = 0.3
# A cruise speed below this gives no crab angle (sin(crab) = c / U is not meaningful near zero speed).
CRAB_MIN_SPEED_M_S = 0.2


@dataclass(frozen=True)
class CurrentObserverParams:
    ar: Arith
    dt_s: Any
    half_dt_s: Any
    k_pos: Any
    k_cur_per_s: Any
    current_max_m_s: Any
    inv_speed_s_m: Any   # 1 / U_cruise, or 0 (no crab) below CRAB_MIN_SPEED_M_S
    enabled: bool        # GUID_CUR_FF: apply the crab angle to the heading command
    period_us: int
    gap_tolerance_us: int
    start_gains: tuple = ()  # (k_pos, k_cur) of updates 1, 2, ... while tau_n < tau (fast start)


@dataclass(frozen=True)
class CurrentObserverState:
    has_prev: bool
    t_prev_us: int
    pn_hat_m: Any
    pe_hat_m: Any
    vn_water_prev_m_s: Any
    ve_water_prev_m_s: Any
    cn_hat_m_s: Any
    ce_hat_m_s: Any
    updates: int = 0   # updates since the first sample, counted up to len(start_gains)


def _gains(tau_s: float, dt_s: float) -> tuple[float, float]:
    z0 = math.exp(-dt_s / tau_s)
    return 1.0 - z0 * z0, (1.0 - z0) ** 2 / dt_s


def make_current_observer_params(ar: Arith, tau_s: float, dt_s: float, u_cruise_m_s: float,
                                 enabled: bool, tau0_s: float | None = None) -> CurrentObserverParams:
    """Config time: observer gains from the time constant tau_s and the frame period dt_s; tau0_s (< tau_s)
    the first updates' time constant (fast start), None or >= tau_s for the steady gains from the start."""
    if not (tau_s > 0.0 and dt_s > 0.0 and (tau0_s is None or tau0_s > 0.0)):
        raise ValueError("current observer: tau_s, tau0_s and dt_s must be > 0")
    k_pos, k_cur = _gains(tau_s, dt_s)
    start = []
    if tau0_s is not None:
        n = 1
        while (tau_n := max(tau0_s, START_TAU_PER_S * n * dt_s)) < tau_s:
            start.append(tuple(ar.num(g) for g in _gains(tau_n, dt_s)))
            n += 1
    inv_speed = 1.0 / u_cruise_m_s if u_cruise_m_s >= CRAB_MIN_SPEED_M_S else 0.0
    period_us = int(round(dt_s * 1e6))
    return CurrentObserverParams(
        ar=ar, dt_s=ar.num(dt_s), half_dt_s=ar.num(dt_s / 2.0), k_pos=ar.num(k_pos),
        k_cur_per_s=ar.num(k_cur), current_max_m_s=ar.num(CURRENT_ABS_MAX_M_S),
        inv_speed_s_m=ar.num(inv_speed), enabled=bool(enabled), period_us=period_us,
        gap_tolerance_us=period_us // 4, start_gains=tuple(start))


def initial_current_observer_state(p: CurrentObserverParams) -> CurrentObserverState:
    z = p.ar.zero
    return CurrentObserverState(has_prev=False, t_prev_us=0, pn_hat_m=z, pe_hat_m=z, vn_water_prev_m_s=z,
                                ve_water_prev_m_s=z, cn_hat_m_s=z, ce_hat_m_s=z)


def water_velocity_ne(ar: Arith, roll_rad, pitch_rad, heading_rad, u_m_s, v_m_s, w_m_s) -> tuple:
    """The horizontal (north, east) rows of the body-to-NED rotation (ZYX Euler) applied to the
    water-relative body velocity (u, v, w): what the vehicle does through the water over the ground."""
    sphi, cphi = sin_cos_approx(ar, wrap_pi(ar, roll_rad))
    sth, cth = sin_cos_approx(ar, wrap_pi(ar, pitch_rad))
    spsi, cpsi = sin_cos_approx(ar, wrap_pi(ar, heading_rad))
    # forward-horizontal and starboard-horizontal components, then rotated by the heading
    fwd = u_m_s * cth + (v_m_s * sphi + w_m_s * cphi) * sth
    stbd = v_m_s * cphi - w_m_s * sphi
    return fwd * cpsi - stbd * spsi, fwd * spsi + stbd * cpsi


def current_observer_step(p: CurrentObserverParams, s: CurrentObserverState, t_us: int, north_m, east_m,
                          roll_rad, pitch_rad, heading_rad, u_m_s, v_m_s, w_m_s) -> CurrentObserverState:
    """One frame: the new state (positions m, velocities m/s, angles rad, in the numbers of p.ar)."""
    vn, ve = water_velocity_ne(p.ar, roll_rad, pitch_rad, heading_rad, u_m_s, v_m_s, w_m_s)
    in_step = s.has_prev and abs(t_us - s.t_prev_us - p.period_us) <= p.gap_tolerance_us
    if not in_step:
        return CurrentObserverState(has_prev=True, t_prev_us=t_us, pn_hat_m=north_m, pe_hat_m=east_m,
                                    vn_water_prev_m_s=vn, ve_water_prev_m_s=ve,
                                    cn_hat_m_s=s.cn_hat_m_s, ce_hat_m_s=s.ce_hat_m_s,
                                    updates=len(p.start_gains) if s.has_prev else 0)
    if s.updates < len(p.start_gains):
        k_pos, k_cur = p.start_gains[s.updates]
        updates = s.updates + 1
    else:
        k_pos, k_cur, updates = p.k_pos, p.k_cur_per_s, s.updates
    pn_pred = s.pn_hat_m + (s.vn_water_prev_m_s + vn) * p.half_dt_s + s.cn_hat_m_s * p.dt_s
    pe_pred = s.pe_hat_m + (s.ve_water_prev_m_s + ve) * p.half_dt_s + s.ce_hat_m_s * p.dt_s
    en = north_m - pn_pred
    ee = east_m - pe_pred
    cn, _ = clamp_sym(s.cn_hat_m_s + k_cur * en, p.current_max_m_s)
    ce, _ = clamp_sym(s.ce_hat_m_s + k_cur * ee, p.current_max_m_s)
    return CurrentObserverState(has_prev=True, t_prev_us=t_us, pn_hat_m=pn_pred + k_pos * en,
                                pe_hat_m=pe_pred + k_pos * ee, vn_water_prev_m_s=vn, ve_water_prev_m_s=ve,
                                cn_hat_m_s=cn, ce_hat_m_s=ce, updates=updates)


def crab_angle(p: CurrentObserverParams, s: CurrentObserverState, right_n, right_e):
    """The heading offset (rad, + = to the right of the course) that holds a leg whose right-hand unit
    normal is (right_n, right_e) against the estimated current; zero when disabled. Returns (crab, clamped)."""
    if not p.enabled:
        return p.ar.zero, False
    across_m_s = s.cn_hat_m_s * right_n + s.ce_hat_m_s * right_e
    return asin_approx(p.ar, -across_m_s * p.inv_speed_s_m)
