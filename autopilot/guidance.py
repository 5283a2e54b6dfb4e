"""Multi-mode track-keeping guidance (the paper's Eqs. 11, 12, 16, 17, with the typo of Eq. 12 fixed).

One law serves both planes with different parameters:
    |d| >  D_max:  corr = Kp d                                   (P: fast approach)
    |d| <= D_max:  corr = Kp d + Kd d_dot + Ki integral(d dt)     (PID: removes the current's steady error)
then corr is limited to +-limit. Heading: d = d1, corr = psi', psi_com = psi0 - psi'.
Pitch: d = d2, corr = theta', theta_com = theta0 - theta'.

- d_dot: from successive samples, (d - d_prev) * (1/dt) with 1/dt precomputed; zero on the first frame
  of a leg (no derivative kick at start or at a leg switch).
- Integral: held as integral(d dt) in m*s (fine resolution in Q16.16: no dead zone at small d) and
  multiplied by Ki at the output. Anti-windup: clamped to +-integ_max (= the integral term limit / Ki),
  and in a frame whose output saturates, the update is kept only if it shrinks the integral (the output
  is still computed with the candidate, so it does reach the limit). Reset to zero in P mode.
- Bumpless switch: on a mode change the output the old mode would give at this frame is kept, by
  loading the difference into a transfer term that then decays by `bump_decay` per frame
  (exp(-dt/tau)). So neither the derivative term (P -> PID) nor the integral (PID -> P) can kick the
  command, and no permanent bias is left behind. See docs/guidance.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith, clamp, clamp_sym, only_shrink

MODE_NONE = 0
MODE_P = 1
MODE_PID = 2
MODE_LOS = 3   # the heading plane runs the LOS law instead (los_guidance.py); a name for the logs
MODE_NAMES = {MODE_NONE: "-", MODE_P: "P", MODE_PID: "PID", MODE_LOS: "LOS"}

# Largest integral(d dt) kept (m*s); keeps integ_max inside Q16.16 when Ki is tiny.
INTEG_CAP_M_S = 16000.0


@dataclass(frozen=True)
class GuidanceParams:
    """Constants of one plane's guidance law, in the numbers of `ar`."""

    ar: Arith
    kp: Any  # rad/m
    ki: Any  # rad/(m*s)
    kd: Any  # rad/(m/s)
    d_max_m: Any
    limit_rad: Any
    integ_max_m_s: Any
    dt_s: Any
    inv_dt_s: Any
    bump_decay: Any  # per frame, in (0, 1)


@dataclass(frozen=True)
class GuidanceState:
    integ_m_s: Any
    d_prev_m: Any
    has_prev: bool
    mode: int
    bump_rad: Any


@dataclass(frozen=True)
class GuidanceInfo:
    mode: int
    saturated: bool
    d_dot_m_s: Any
    i_term_rad: Any
    bump_rad: Any


def make_guidance_params(ar: Arith, kp: float, ki: float, kd: float, d_max_m: float, limit_rad: float,
                         i_limit_rad: float, dt_s: float, bump_tau_s: float) -> GuidanceParams:
    """Build the law's constants (config time: the one place with division and exp).

    kp rad/m, ki rad/(m s), kd rad/(m/s), d_max_m m, limit_rad and i_limit_rad rad (limit of the
    output and of the integral term), dt_s the frame period, bump_tau_s the decay time of the
    bumpless-transfer term.
    """
    if not (dt_s > 0.0 and bump_tau_s > 0.0 and limit_rad > 0.0 and d_max_m >= 0.0):
        raise ValueError("guidance: dt_s, bump_tau_s and limit_rad must be > 0 and d_max_m >= 0")
    integ_max = min(i_limit_rad / ki, INTEG_CAP_M_S) if ki > 0.0 else 0.0
    return GuidanceParams(
        ar=ar, kp=ar.num(kp), ki=ar.num(ki), kd=ar.num(kd), d_max_m=ar.num(d_max_m),
        limit_rad=ar.num(limit_rad), integ_max_m_s=ar.num(integ_max), dt_s=ar.num(dt_s),
        inv_dt_s=ar.num(1.0 / dt_s), bump_decay=ar.num(math.exp(-dt_s / bump_tau_s)),
    )


def initial_guidance_state(p: GuidanceParams) -> GuidanceState:
    """State at the start of a leg: no history, no integral, no transfer term."""
    z = p.ar.zero
    return GuidanceState(integ_m_s=z, d_prev_m=z, has_prev=False, mode=MODE_NONE, bump_rad=z)


def guidance_step(p: GuidanceParams, s: GuidanceState, d_m):
    """One frame of the law for track error d_m (metres). Returns (corr_rad, new_state, info)."""
    zero = p.ar.zero
    mode = MODE_PID if abs(d_m) <= p.d_max_m else MODE_P
    d_dot = (d_m - s.d_prev_m) * p.inv_dt_s if s.has_prev else zero
    p_term = p.kp * d_m
    bump = s.bump_rad * p.bump_decay

    if mode == MODE_PID:
        integ_old = s.integ_m_s if s.mode == MODE_PID else zero
        integ = clamp(integ_old + d_m * p.dt_s, -p.integ_max_m_s, p.integ_max_m_s)
        extra = p.kd * d_dot + p.ki * integ
    else:
        integ_old = zero
        integ = zero
        extra = zero

    if s.mode != MODE_NONE and mode != s.mode:
        old_extra = p.kd * d_dot + p.ki * s.integ_m_s if s.mode == MODE_PID else zero
        bump, _ = clamp_sym(bump + old_extra - extra, p.limit_rad)

    corr, saturated = clamp_sym(p_term + extra + bump, p.limit_rad)
    if mode == MODE_PID:
        # anti-windup: the command is already at its limit, so keep the integral from growing further
        integ = only_shrink(integ_old, integ, saturated)

    state = GuidanceState(integ_m_s=integ, d_prev_m=d_m, has_prev=True, mode=mode, bump_rad=bump)
    info = GuidanceInfo(mode=mode, saturated=saturated, d_dot_m_s=d_dot, i_term_rad=p.ki * integ, bump_rad=bump)
    return corr, state, info
