"""Linearised steering and diving models of the vehicle at a forward speed u0 (paper Eqs. 7 and 13).

Steering: state [psi, v, r], input rudder; diving: state [theta_I, theta, w, q], input stern plane, with
theta_I the integral of the pitch error (Eq. 13). Built from the vehicle's nondimensional coefficients and its
full mass matrix (rigid body + added mass), at the propeller's self-propulsion point (thrust = drag, so the
propeller-loading terms vanish: epsilon = 0). Cross-flow drag has no linear part and does not appear.
Read with the corrections of the paper notes (A23 has no stray r; moment control terms scale with L^3;
A32 of Eq. 13 is the restoring moment; the rigid-body Coriolis terms use the physical signs).

Quadratic |.| terms (Yv|v|, Nr|r|, Zw|w|, Mq|q|, ...) have no slope at the trim. With `amplitudes` given, each
is replaced by its describing-function gain for a sinusoid of that amplitude, c x|x| ~ (8 / (3 pi)) c X x, so a
vehicle whose damping is mostly quadratic (REMUS 100) is designed on the damping it has in motion. Without
`amplitudes` (or with every |.| coefficient 0, as the NPS AUV) the models are the plain linearisation.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


DESCRIBING_FUNCTION_GAIN = 8.0 / (3.0 * math.pi)


@dataclass(frozen=True)
class QuadAmplitudes:
    """Motion amplitudes at which the quadratic terms are linearised (SI)."""

    v_m_s: float
    r_rad_s: float
    w_m_s: float
    q_rad_s: float


@dataclass(frozen=True)
class LinearModel:
    """x_dot = A x + b u for one subsystem; `states` names the components of x (SI units)."""

    name: str
    u0_m_s: float
    states: tuple[str, ...]
    a: np.ndarray
    b: np.ndarray


def _scales(vehicle):
    half_rho = 0.5 * vehicle.rho_kg_m3
    length = vehicle.length_m
    return tuple(half_rho * length**n for n in (2, 3, 4, 5))


def _equivalent(c, amplitudes, length_m: float, u0: float) -> dict:
    """The linear coefficients with the quadratic terms' describing-function gains added (see the docstring)."""
    if amplitudes is None:
        return c
    k = DESCRIBING_FUNCTION_GAIN / u0
    a = amplitudes
    out = dict(c)
    out["Yv"] = c["Yv"] + k * c["Yv|v|"] * a.v_m_s
    out["Nv"] = c["Nv"] + k * c["Nv|v|"] * a.v_m_s
    out["Yr"] = c["Yr"] + k * c["Yr|r|"] * a.r_rad_s * length_m
    out["Nr"] = c["Nr"] + k * c["Nr|r|"] * a.r_rad_s * length_m
    out["Zw"] = c["Zw"] + k * c["Zw|w|"] * a.w_m_s
    out["Muw"] = c["Muw"] + k * c["Mw|w|"] * a.w_m_s
    out["Zq"] = c["Zq"] + k * c["Zq|q|"] * a.q_rad_s * length_m
    out["Muq"] = c["Muq"] + k * c["Mq|q|"] * a.q_rad_s * length_m
    return out


def steering_model(vehicle, u0_m_s: float, amplitudes: QuadAmplitudes | None = None) -> LinearModel:
    """Eq. (7): psi_dot = r; M_s [v_dot, r_dot] = F [v, r] + B delta_r (all linear terms at u0)."""
    c = _equivalent(vehicle.coeff, amplitudes, vehicle.length_m, u0_m_s)
    r2, r3, r4, _ = _scales(vehicle)
    m = vehicle.mass_kg
    x_g = vehicle.cg_m[0]
    mm = np.asarray(vehicle.mass_matrix, dtype=float)
    mass_vr = mm[np.ix_([1, 5], [1, 5])]
    u0 = u0_m_s
    forces = np.array([
        [r2 * c["Yv"] * u0, r3 * c["Yr"] * u0 - m * u0],
        [r3 * c["Nv"] * u0, r4 * c["Nr"] * u0 - m * x_g * u0],
    ])
    control = np.array([r2 * c["Ydr"] * u0**2, r3 * c["Ndr"] * u0**2])
    inv = np.linalg.inv(mass_vr)
    a_vr = inv @ forces
    b_vr = inv @ control
    a = np.zeros((3, 3))
    a[0, 2] = 1.0
    a[1:, 1:] = a_vr
    b = np.array([0.0, b_vr[0], b_vr[1]])
    return LinearModel("steering", u0, ("psi_rad", "v_m_s", "r_rad_s"), a, b)


def diving_model(vehicle, u0_m_s: float, amplitudes: QuadAmplitudes | None = None) -> LinearModel:
    """Eq. (13): theta_I_dot = theta, theta_dot = q; M_d [w_dot, q_dot] = F [theta, w, q] + B delta_s."""
    c = _equivalent(vehicle.coeff, amplitudes, vehicle.length_m, u0_m_s)
    r2, r3, r4, _ = _scales(vehicle)
    m = vehicle.mass_kg
    x_g, _, z_g = vehicle.cg_m
    z_b = vehicle.cb_m[2]
    mm = np.asarray(vehicle.mass_matrix, dtype=float)
    mass_wq = mm[np.ix_([2, 4], [2, 4])]
    u0 = u0_m_s
    restoring_theta = -(z_g * vehicle.weight_n - z_b * vehicle.buoyancy_n)
    forces = np.array([
        # columns: theta, w, q
        [0.0, r2 * c["Zw"] * u0, r3 * c["Zq"] * u0 + m * u0],
        [restoring_theta, r3 * c["Muw"] * u0, r4 * c["Muq"] * u0 - m * x_g * u0],
    ])
    control = np.array([r2 * c["Zds"] * u0**2, r3 * c["Mds"] * u0**2])
    inv = np.linalg.inv(mass_wq)
    a_wq = inv @ forces
    b_wq = inv @ control
    a = np.zeros((4, 4))
    a[0, 1] = 1.0
    a[1, 3] = 1.0
    a[2:, 1:] = a_wq
    b = np.array([0.0, 0.0, b_wq[0], b_wq[1]])
    return LinearModel("diving", u0, ("theta_i_rad_s", "theta_rad", "w_m_s", "q_rad_s"), a, b)
