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
    """Return step(x, cmd, cur0, cur1) -> new state list.

    x: the 17-state list [u v w p q r north east depth phi theta psi d_r d_s d_bp d_bs rpm];
    cmd: the five held commands in the same actuator order (already clamped to `limits`);
    cur0, cur1: current velocity NED (m/s) at the start and the end of the step (linear in between).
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

    def step(x, cmd, cur0, cur1):
        u, v, w, p, q, r, xn, xe, xd, phi, th, psi, d_r, d_s, d_bp, d_bs, rpm = x
        e_r = cmd[0] - d_r; e_s = cmd[1] - d_s; e_bp = cmd[2] - d_bp; e_bs = cmd[3] - d_bs; e_n = cmd[4] - rpm
        cn0, ce0, cd0 = cur0
        cn1, ce1, cd1 = cur1
        an = (cn1 - cn0) * inv_h; ae = (ce1 - ce0) * inv_h; ad = (cd1 - cd0) * inv_h
        cnm = 0.5 * (cn0 + cn1); cem = 0.5 * (ce0 + ce1); cdm = 0.5 * (cd0 + cd1)

        a1, b1, c1, p1, q1, r1, n1, e1, z1, f1, t1, s1 = rhs(
            u, v, w, p, q, r, phi, th, psi, d_r, d_s, d_bp, d_bs, rpm * K, cn0, ce0, cd0, an, ae, ad)
        a2, b2, c2, p2, q2, r2, n2, e2, z2, f2, t2, s2 = rhs(
            u + h2 * a1, v + h2 * b1, w + h2 * c1, p + h2 * p1, q + h2 * q1, r + h2 * r1,
            phi + h2 * f1, th + h2 * t1, psi + h2 * s1,
            d_r + A2 * e_r, d_s + A2 * e_s, d_bp + A2 * e_bp, d_bs + A2 * e_bs, (rpm + A2 * e_n) * K,
            cnm, cem, cdm, an, ae, ad)
        a3, b3, c3, p3, q3, r3, n3, e3, z3, f3, t3, s3 = rhs(
            u + h2 * a2, v + h2 * b2, w + h2 * c2, p + h2 * p2, q + h2 * q2, r + h2 * r2,
            phi + h2 * f2, th + h2 * t2, psi + h2 * s2,
            d_r + A3 * e_r, d_s + A3 * e_s, d_bp + A3 * e_bp, d_bs + A3 * e_bs, (rpm + A3 * e_n) * K,
            cnm, cem, cdm, an, ae, ad)
        a4, b4, c4, p4, q4, r4, n4, e4, z4, f4, t4, s4 = rhs(
            u + h * a3, v + h * b3, w + h * c3, p + h * p3, q + h * q3, r + h * r3,
            phi + h * f3, th + h * t3, psi + h * s3,
            d_r + A4 * e_r, d_s + A4 * e_s, d_bp + A4 * e_bp, d_bs + A4 * e_bs, (rpm + A4 * e_n) * K,
            cn1, ce1, cd1, an, ae, ad)

        psi = psi + h6 * (s1 + 2.0 * (s2 + s3) + s4)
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
        return [u + h6 * (a1 + 2.0 * (a2 + a3) + a4),
                v + h6 * (b1 + 2.0 * (b2 + b3) + b4),
                w + h6 * (c1 + 2.0 * (c2 + c3) + c4),
                p + h6 * (p1 + 2.0 * (p2 + p3) + p4),
                q + h6 * (q1 + 2.0 * (q2 + q3) + q4),
                r + h6 * (r1 + 2.0 * (r2 + r3) + r4),
                xn + h6 * (n1 + 2.0 * (n2 + n3) + n4),
                xe + h6 * (e1 + 2.0 * (e2 + e3) + e4),
                xd + h6 * (z1 + 2.0 * (z2 + z3) + z4),
                phi + h6 * (f1 + 2.0 * (f2 + f3) + f4),
                th + h6 * (t1 + 2.0 * (t2 + t3) + t4),
                psi, d_r, d_s, d_bp, d_bs, rpm]

    return step
