"""Depth-change profile: a depth error is closed along a reference the vehicle can follow.

On a leg's first frame (and the mission's) the vertical guidance is given the error to a moving reference
instead of to the path: e = d2 - p. The offset p starts LEAD_M ahead of the vehicle toward the path (p = 0
when the vehicle is within LEAD_M of it: the paper's law as it was) and decays to zero as
    p_dot = -clamp(p / tau, -r_max, r_max),   r_max = u_com * sin(theta'_lim)
(a ramp at the vertical speed of the guidance's pitch limit, then a first-order approach with time constant
tau, DEP_PRF_T_S), and the pitch the reference's rate needs, theta_ff = -p_dot / u_com, is added to the
guidance's correction (the sum within theta'_lim). p is kept within LEAD_M of d2, so a vehicle slower than the
ramp sets the pace, and the guidance's integral is held at zero until |p| <= END_M: it does not wind up on the
way, and the vehicle does not overshoot the depth. theta_ff falls off over tau, slower than the pitch loop's
response. Per frame: multiply, add, compare (1/tau and sin(theta'_lim) at configuration).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith, clamp

LEAD_M = 1.0   # the reference leads the vehicle by at most this much
END_M = 0.2    # the profile has ended (the guidance integral runs again) once the offset is within this


@dataclass(frozen=True)
class DepthProfileParams:
    ar: Arith
    inv_tau_s: Any
    sin_lim: Any
    dt_s: Any
    lead_m: Any
    end_m: Any


@dataclass(frozen=True)
class DepthProfileState:
    offset_m: Any   # p: where the reference is, relative to the path (same sign convention as d2)
    used_m: Any     # the offset the last frame gave the guidance (for a derivative taken from a velocity)


def make_depth_profile_params(ar: Arith, tau_s: float, theta_lim_rad: float, dt_s: float) -> DepthProfileParams | None:
    """Config time; None when tau_s is 0 (no profile)."""
    if tau_s <= 0.0:
        return None
    if not (dt_s > 0.0 and 0.0 < theta_lim_rad < math.pi / 2.0):
        raise ValueError("depth profile: need dt_s > 0 and 0 < theta_lim < pi/2")
    return DepthProfileParams(ar=ar, inv_tau_s=ar.num(1.0 / tau_s), sin_lim=ar.num(math.sin(theta_lim_rad)),
                              dt_s=ar.num(dt_s), lead_m=ar.num(LEAD_M),
                              end_m=ar.num(END_M))


def profile_start(p: DepthProfileParams, d2_m) -> DepthProfileState:
    """The profile of a leg's first frame: LEAD_M ahead of the vehicle toward the path (none within LEAD_M)."""
    offset = d2_m - clamp(d2_m, -p.lead_m, p.lead_m)
    return DepthProfileState(offset_m=offset, used_m=offset)


def profile_step(p: DepthProfileParams, s: DepthProfileState, d2_m, u_com_m_s, inv_u_s_m):
    """(offset this frame m, pitch feedforward rad (positive = nose down, as theta'), whether the profile is
    still moving (the guidance integral is held while it is), next state)."""
    r_max = u_com_m_s * p.sin_lim
    rate = clamp(s.offset_m * p.inv_tau_s, -r_max, r_max)    # -p_dot, m/s
    # the reference never runs more than lead_m ahead of the vehicle: a vehicle slower than the ramp sets its pace
    nxt = clamp(s.offset_m - rate * p.dt_s, d2_m - p.lead_m, d2_m + p.lead_m)
    moving = abs(s.offset_m) > p.end_m
    return s.offset_m, rate * inv_u_s_m, moving, DepthProfileState(offset_m=nxt, used_m=s.offset_m)
