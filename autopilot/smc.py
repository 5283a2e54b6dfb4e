"""Sliding-mode heading (rudder) and pitch (stern plane) laws (the paper's Sections 2.1 and 2.3).

    sigma = h^T x
    delta = -k^T x - (h^T b)^-1 * eta * f(sigma / phi),  saturated at +-delta_max
(times the speed schedule's s(u) = (u0/u)^2 before the limit, when one is configured: autopilot.gain_schedule)
with f = sign (the paper; phi unused), sat (clamp to +-1) or tanh (the bounded table approximation of
autopilot.arith.tanh_approx). (h^T b)^-1 * eta and 1/phi are products formed when the gains are loaded.

Heading: x = [psi - psi_com (wrapped to (-pi, pi] by compare-and-add), v, r].
Pitch:   x = [theta_I, theta - theta_com, w, q], theta_I = integral of (theta - theta_com) dt (Eq. 13),
clamped to +-ti_max and, while the planes are saturated, only allowed to shrink (anti-windup).
The theta_I used in a frame is the state at the start of that frame; the update feeds the next one.

Sign conventions are the vehicle's (NPS AUV): positive rudder turns the vehicle to port, positive stern
plane pitches the nose down. With the paper's gains (hb_inv < 0) a positive sigma (heading right of the
command, or nose above it) therefore gives a positive rudder / stern plane: turn left / pitch down.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith, clamp, clamp_sym, dot, only_shrink, sign, tanh_approx, wrap_pi

FUNC_SIGN = 0
FUNC_SAT = 1
FUNC_TANH = 2
FUNC_NAMES = {FUNC_SIGN: "sign", FUNC_SAT: "sat", FUNC_TANH: "tanh"}


@dataclass(frozen=True)
class SmcParams:
    """Constants of one sliding-mode law, in the numbers of `ar`."""

    ar: Arith
    h: tuple
    k: tuple
    hb_inv_eta: Any  # (h^T b)^-1 * eta, rad per unit of f
    inv_phi: Any  # 1 / boundary layer, 1 / (units of sigma)
    func: int
    delta_max_rad: Any
    ti_max_rad_s: Any  # pitch only: clamp of theta_I
    dt_s: Any


@dataclass(frozen=True)
class PitchSmcState:
    theta_i_rad_s: Any


@dataclass(frozen=True)
class SmcInfo:
    sigma: Any
    saturated: bool


def make_smc_params(ar: Arith, h, k, hb_inv: float, eta: float, boundary_layer: float, func: int,
                    delta_max_rad: float, dt_s: float, ti_max_rad_s: float = 0.0) -> SmcParams:
    """Build the law's constants from a gains section (config time: the one place with division)."""
    if len(h) != len(k):
        raise ValueError(f"smc: h has {len(h)} terms but k has {len(k)}")
    if func not in FUNC_NAMES:
        raise ValueError(f"smc: unknown switching function {func!r}")
    if not (boundary_layer > 0.0 and delta_max_rad > 0.0 and dt_s > 0.0):
        raise ValueError("smc: boundary_layer, delta_max_rad and dt_s must be > 0")
    return SmcParams(
        ar=ar, h=ar.vec(h), k=ar.vec(k), hb_inv_eta=ar.num(hb_inv * eta), inv_phi=ar.num(1.0 / boundary_layer),
        func=func, delta_max_rad=ar.num(delta_max_rad), ti_max_rad_s=ar.num(ti_max_rad_s), dt_s=ar.num(dt_s),
    )


def switching(p: SmcParams, sigma):
    """f(sigma / phi) for the configured function."""
    if p.func == FUNC_SIGN:
        return sign(p.ar, sigma)
    scaled = sigma * p.inv_phi
    if p.func == FUNC_SAT:
        return clamp(scaled, -p.ar.one, p.ar.one)
    return tanh_approx(p.ar, scaled)


def smc_law(p: SmcParams, x: tuple, scale=None):
    """delta (rad, saturated), sigma and the saturation flag for state vector x; `scale` (a number of p.ar, or
    None for 1) multiplies the command before the limit (the speed schedule, autopilot.gain_schedule)."""
    sigma = dot(p.h, x)
    raw = -dot(p.k, x) - p.hb_inv_eta * switching(p, sigma)
    delta, saturated = clamp_sym(raw if scale is None else scale * raw, p.delta_max_rad)
    return delta, sigma, saturated


def heading_error(ar: Arith, psi_rad, psi_com_rad):
    """psi - psi_com wrapped to (-pi, pi]; both inputs in (-pi, pi] (or within (-3 pi, 3 pi] of each other)."""
    return wrap_pi(ar, psi_rad - psi_com_rad)


def smc_heading_step(p: SmcParams, psi_rad, psi_com_rad, v_m_s, r_rad_s, scale=None):
    """Rudder angle (rad) for heading psi_rad toward psi_com_rad. Returns (rudder_rad, info)."""
    x = (heading_error(p.ar, psi_rad, psi_com_rad), v_m_s, r_rad_s)
    delta, sigma, saturated = smc_law(p, x, scale)
    return delta, SmcInfo(sigma=sigma, saturated=saturated)


def initial_pitch_state(p: SmcParams) -> PitchSmcState:
    return PitchSmcState(theta_i_rad_s=p.ar.zero)


def smc_pitch_step(p: SmcParams, s: PitchSmcState, theta_rad, theta_com_rad, w_m_s, q_rad_s, scale=None):
    """Stern-plane angle (rad) for pitch theta_rad toward theta_com_rad. Returns (stern_rad, state, info)."""
    theta_err = theta_rad - theta_com_rad
    x = (s.theta_i_rad_s, theta_err, w_m_s, q_rad_s)
    delta, sigma, saturated = smc_law(p, x, scale)
    candidate = clamp(s.theta_i_rad_s + theta_err * p.dt_s, -p.ti_max_rad_s, p.ti_max_rad_s)
    kept = only_shrink(s.theta_i_rad_s, candidate, saturated)
    return delta, PitchSmcState(theta_i_rad_s=kept), SmcInfo(sigma=sigma, saturated=saturated)
