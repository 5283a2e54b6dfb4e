"""One classical RK4 step of the full 17-state model, in scalar floats.

The work per step is four calls of the right-hand side (hil_sim.plant_forces). Two exact shortcuts keep
the rest small without changing the RK4 result:
  * the actuators are linear first-order lags, so their RK4 stage values are the closed forms
    delta + alpha_i (command - delta) with constants alpha_i fixed by dt / tau (the same numbers RK4 would
    produce stage by stage); no actuator derivative is evaluated;
  * north, east and depth do not feed back into the forces (uniform current, no free surface), so their
    stage values are never needed: only the four rates are combined at the end.
"""
from __future__ import annotations

import math

RPM_TO_RAD_S = 2.0 * math.pi / 60.0


def actuator_stage_factors(dt_s: float, tau_s: float) -> tuple[float, float, float, float]:
    """(alpha2, alpha3, alpha4, beta): RK4 stage offsets and the full-step gain of a first-order lag."""
    z = dt_s / tau_s
    a2 = 0.5 * z
    a3 = 0.5 * z * (1.0 - a2)
    a4 = z * (1.0 - a3)
    beta = z / 6.0 * (1.0 + 2.0 * (1.0 - a2) + 2.0 * (1.0 - a3) + (1.0 - a4))
    return a2, a3, a4, beta


def build_stepper(rhs, dt_s: float, tau_s: float, limits: tuple[float, float, float, float, float]):
    """Return step(x, cmd, c0, c1) -> new state list.

    x: the 17-state list [u v w p q r north east depth phi theta psi d_r d_s d_bp d_bs rpm];
    cmd: the five held commands in the same actuator order (already clamped to `limits`);
    c0, c1: current velocity NED (m/s) at the start and the end of the step (linear in between).
    Heading is wrapped to (-pi, pi]; the actual actuator positions are saturated to `limits`.
    """
    h = float(dt_s)
    h2 = 0.5 * h
    h6 = h / 6.0
    inv_h = 1.0 / h
    A2, A3, A4, BETA = actuator_stage_factors(h, tau_s)
    lim_r, lim_s, lim_bp, lim_bs, lim_n = limits
    K = RPM_TO_RAD_S
    two_pi = 2.0 * math.pi
    pi = math.pi

    def step(x, cmd, c0, c1):
        u, v, w, p, q, r, xn, xe, xd, phi, th, psi, d_r, d_s, d_bp, d_bs, rpm = x
        e_r = cmd[0] - d_r; e_s = cmd[1] - d_s; e_bp = cmd[2] - d_bp; e_bs = cmd[3] - d_bs; e_n = cmd[4] - rpm
        cn0, ce0, cd0 = c0
        cn1, ce1, cd1 = c1
        an = (cn1 - cn0) * inv_h; ae = (ce1 - ce0) * inv_h; ad = (cd1 - cd0) * inv_h
        cnm = 0.5 * (cn0 + cn1); cem = 0.5 * (ce0 + ce1); cdm = 0.5 * (cd0 + cd1)

        k1 = rhs(u, v, w, p, q, r, phi, th, psi, d_r, d_s, d_bp, d_bs, rpm * K, cn0, ce0, cd0, an, ae, ad)
        k2 = rhs(u + h2 * k1[0], v + h2 * k1[1], w + h2 * k1[2], p + h2 * k1[3], q + h2 * k1[4],
                 r + h2 * k1[5], phi + h2 * k1[9], th + h2 * k1[10], psi + h2 * k1[11],
                 d_r + A2 * e_r, d_s + A2 * e_s, d_bp + A2 * e_bp, d_bs + A2 * e_bs, (rpm + A2 * e_n) * K,
                 cnm, cem, cdm, an, ae, ad)
        k3 = rhs(u + h2 * k2[0], v + h2 * k2[1], w + h2 * k2[2], p + h2 * k2[3], q + h2 * k2[4],
                 r + h2 * k2[5], phi + h2 * k2[9], th + h2 * k2[10], psi + h2 * k2[11],
                 d_r + A3 * e_r, d_s + A3 * e_s, d_bp + A3 * e_bp, d_bs + A3 * e_bs, (rpm + A3 * e_n) * K,
                 cnm, cem, cdm, an, ae, ad)
        k4 = rhs(u + h * k3[0], v + h * k3[1], w + h * k3[2], p + h * k3[3], q + h * k3[4],
                 r + h * k3[5], phi + h * k3[9], th + h * k3[10], psi + h * k3[11],
                 d_r + A4 * e_r, d_s + A4 * e_s, d_bp + A4 * e_bp, d_bs + A4 * e_bs, (rpm + A4 * e_n) * K,
                 cn1, ce1, cd1, an, ae, ad)

        psi = psi + h6 * (k1[11] + 2.0 * (k2[11] + k3[11]) + k4[11])
        if psi > pi:
            psi -= two_pi
        elif psi <= -pi:
            psi += two_pi
        d_r += BETA * e_r
        d_s += BETA * e_s
        d_bp += BETA * e_bp
        d_bs += BETA * e_bs
        rpm += BETA * e_n
        # a lag towards a clamped command stays inside the limits; this only removes rounding overshoot
        if d_r > lim_r: d_r = lim_r
        elif d_r < -lim_r: d_r = -lim_r
        if d_s > lim_s: d_s = lim_s
        elif d_s < -lim_s: d_s = -lim_s
        if d_bp > lim_bp: d_bp = lim_bp
        elif d_bp < -lim_bp: d_bp = -lim_bp
        if d_bs > lim_bs: d_bs = lim_bs
        elif d_bs < -lim_bs: d_bs = -lim_bs
        if rpm > lim_n: rpm = lim_n
        elif rpm < -lim_n: rpm = -lim_n
        return [u + h6 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0]),
                v + h6 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1]),
                w + h6 * (k1[2] + 2.0 * (k2[2] + k3[2]) + k4[2]),
                p + h6 * (k1[3] + 2.0 * (k2[3] + k3[3]) + k4[3]),
                q + h6 * (k1[4] + 2.0 * (k2[4] + k3[4]) + k4[4]),
                r + h6 * (k1[5] + 2.0 * (k2[5] + k3[5]) + k4[5]),
                xn + h6 * (k1[6] + 2.0 * (k2[6] + k3[6]) + k4[6]),
                xe + h6 * (k1[7] + 2.0 * (k2[7] + k3[7]) + k4[7]),
                xd + h6 * (k1[8] + 2.0 * (k2[8] + k3[8]) + k4[8]),
                phi + h6 * (k1[9] + 2.0 * (k2[9] + k3[9]) + k4[9]),
                th + h6 * (k1[10] + 2.0 * (k2[10] + k3[10]) + k4[10]),
                psi, d_r, d_s, d_bp, d_bs, rpm]

    return step
