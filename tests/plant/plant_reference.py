"""A slow, plainly written reference of the plant's right-hand side, to check the fast scalar one.

Written independently of hil_sim.plant_forces: numpy vectors, the rigid-body terms from the Newton-Euler
equations (-C_RB(nu_r) nu_r), the hydrodynamic terms typed from the coefficient table (relative
velocities), the source's literal propeller formulas (prop = k n / u, valid for u > 0 and n >= 0), the
cross-flow force of each strip from its local velocity and its moment as r x F, and the restoring forces
from R^T applied to weight and buoyancy. Only valid for u_r > 0 (where |u_r| = u_r).
"""
from __future__ import annotations

import numpy as np


def rotation(phi, theta, psi):
    cx, sx = np.cos(phi), np.sin(phi)
    cy, sy = np.cos(theta), np.sin(theta)
    cz, sz = np.cos(psi), np.sin(psi)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def euler_rate_matrix(phi, theta):
    return np.array([[1, np.sin(phi) * np.tan(theta), np.cos(phi) * np.tan(theta)],
                     [0, np.cos(phi), -np.sin(phi)],
                     [0, np.sin(phi) / np.cos(theta), np.cos(phi) / np.cos(theta)]])


def rigid_body_terms(veh, nu_r):
    """-C_RB(nu_r) nu_r from Newton-Euler about the body origin (CG at rg)."""
    m = veh.mass_kg
    rg = np.array(veh.cg_m)
    ix, iy, iz, ixy, iyz, ixz = veh.inertia_kg_m2
    inertia = np.array([[ix, -ixy, -ixz], [-ixy, iy, -iyz], [-ixz, -iyz, iz]])
    v, w = nu_r[:3], nu_r[3:]
    force = -m * (np.cross(w, v) + np.cross(w, np.cross(w, rg)))
    moment = -np.cross(w, inertia @ w) - m * np.cross(rg, np.cross(w, v))
    return np.concatenate([force, moment])


def hydrodynamic_terms(veh, nu_r):
    c = veh.coeff
    r2, r3, r4, r5 = (veh.scale(k) for k in (2, 3, 4, 5))
    u, v, w, p, q, r = nu_r
    X = (r2 * (c["Xvv"] * v**2 + c["Xww"] * w**2 + c["Xuu"] * u * abs(u))
         + r3 * (c["Xvr"] * v * r + c["Xwq"] * w * q + c["Xvp"] * v * p)
         + r4 * (c["Xqq"] * q**2 + c["Xrr"] * r**2 + c["Xpr"] * p * r + c["Xpp"] * p**2))
    Y = (r2 * (c["Yv"] * u * v + c["Yvw"] * v * w + c["Yv|v|"] * v * abs(v))
         + r3 * (c["Yp"] * u * p + c["Yr"] * u * r + c["Yvq"] * v * q + c["Ywp"] * w * p + c["Ywr"] * w * r
                 + c["Yv|r|"] * v * abs(r))
         + r4 * (c["Ypq"] * p * q + c["Yqr"] * q * r + c["Yr|r|"] * r * abs(r)))
    Z = (r2 * (c["Zw"] * w * u + c["Zvv"] * v**2 + c["Zw|w|"] * w * abs(w))
         + r3 * (c["Zq"] * u * q + c["Zvp"] * v * p + c["Zvr"] * v * r + c["Zw|q|"] * w * abs(q))
         + r4 * (c["Zpp"] * p**2 + c["Zpr"] * p * r + c["Zrr"] * r**2 + c["Zq|q|"] * q * abs(q)))
    K = (r3 * (c["Kv"] * u * v + c["Kvw"] * v * w + c["Kv|v|"] * v * abs(v))
         + r4 * (c["Kp"] * u * p + c["Kr"] * u * r + c["Kvq"] * v * q + c["Kwp"] * w * p + c["Kwr"] * w * r)
         + r5 * (c["Kpq"] * p * q + c["Kqr"] * q * r + c["Kp|p|"] * p * abs(p)))
    M = (r3 * (c["Muw"] * u * w + c["Mvv"] * v**2 + c["Mw|w|"] * w * abs(w))
         + r4 * (c["Muq"] * u * q + c["Mvp"] * v * p + c["Mvr"] * v * r + c["Mw|q|"] * w * abs(q))
         + r5 * (c["Mpp"] * p**2 + c["Mpr"] * p * r + c["Mrr"] * r**2 + c["Mq|q|"] * q * abs(q)))
    N = (r3 * (c["Nv"] * u * v + c["Nvw"] * v * w + c["Nv|v|"] * v * abs(v))
         + r4 * (c["Np"] * u * p + c["Nr"] * u * r + c["Nvq"] * v * q + c["Nwp"] * w * p + c["Nwr"] * w * r
                 + c["Nv|r|"] * v * abs(r))
         + r5 * (c["Npq"] * p * q + c["Nqr"] * q * r + c["Nr|r|"] * r * abs(r)))
    return np.array([X, Y, Z, K, M, N])


def control_terms(veh, nu_r, delta, n_rad_s):
    """Literal transcription of the source's tau1..tau6 (u > 0, n >= 0 only)."""
    c = veh.coeff
    r2, r3, r4 = (veh.scale(k) for k in (2, 3, 4))
    u, v, w, p, q, r = nu_r
    dr, ds, dbp, dbs = delta
    L = veh.length_m
    if u == 0.0 and n_rad_s == 0.0:
        return np.zeros(6)      # every term carries a factor u (and u^2 Xprop -> 0 with n = 0)
    assert u > 0.0 and n_rad_s >= 0.0
    prop = veh.prop_speed_per_rad_s * n_rad_s / u
    xprop = veh.prop_cd0 * (abs(prop) * prop - 1.0)
    ct = veh.prop_thrust_loading * L**2 * abs(prop) * prop / 2.0
    ct1 = veh.prop_thrust_loading * L**2 / 2.0
    eps = -1.0 + (np.sqrt(ct + 1.0) - 1.0) / (np.sqrt(ct1 + 1.0) - 1.0)
    t1 = (r3 * (c["Xrdr"] * u * r * dr + (c["Xqds"] * ds + c["Xqdb2"] * (dbp + dbs)) * u * q)
          + r2 * (c["Xvdr"] * u * v * dr + (c["Xwds"] * ds + c["Xwdb2"] * (dbp + dbs)) * u * w
                  + (c["Xdsds"] * ds**2 + c["Xdrdr"] * dr**2) * u**2)
          + r3 * c["Xqdsn"] * u * q * ds * eps + r2 * (c["Xwdsn"] * u * w * ds + c["Xdsdsn"] * u**2 * ds**2) * eps
          + r2 * u**2 * xprop)
    t2 = r2 * c["Ydr"] * u**2 * dr
    t3 = (r2 * u**2 * (c["Zds"] * ds + c["Zdb2"] * (dbp + dbs)) + r3 * c["Zqn"] * u * q * eps
          + r2 * (c["Zwn"] * u * w + c["Zdsn"] * u**2 * ds) * eps)
    t4 = (r4 * c["Kpn"] * u * p * eps + r3 * u**3 * c["Kprop"] + r3 * u**2 * c["Kdb2"] * (dbp + dbs)
          + r3 * c["Kdr"] * u**2 * dr)
    t5 = (r4 * c["Mqn"] * u * q * eps + r3 * (c["Mwn"] * w * u + c["Mdsn"] * u**2 * ds) * eps
          + r3 * u**2 * (c["Mds"] * ds + c["Mdb2"] * (dbp + dbs)))
    t6 = r3 * u**2 * c["Nprop"] + r3 * u**2 * c["Ndr"] * dr
    return np.array([t1, t2, t3, t4, t5, t6])


def crossflow_terms(veh, nu_r):
    n = veh.crossflow_strips
    L = veh.length_m
    dx = L / (n - 1)
    out = np.zeros(6)
    v_lin, omega = nu_r[:3], nu_r[3:]
    for x in np.linspace(-L / 2, L / 2, n):
        pos = np.array([x, 0.0, 0.0])
        local = v_lin + np.cross(omega, pos)
        vy, vz = local[1], local[2]
        speed = np.hypot(vy, vz)
        if speed == 0.0:
            continue
        drag = veh.crossflow_cdy * veh.crossflow_height_m * vy**2 + veh.crossflow_cdz * veh.crossflow_width_m * vz**2
        force = -0.5 * veh.rho_kg_m3 * dx * drag / speed * np.array([0.0, vy, vz])
        out[:3] += force
        out[3:] += np.cross(pos, force)
    return out


def restoring_terms(veh, eta_angles):
    phi, theta, psi = eta_angles
    down_in_body = rotation(phi, theta, psi).T @ np.array([0.0, 0.0, 1.0])
    f_w = veh.weight_n * down_in_body
    f_b = -veh.buoyancy_n * down_in_body
    force = f_w + f_b
    moment = np.cross(np.array(veh.cg_m), f_w) + np.cross(np.array(veh.cb_m), f_b)
    return np.concatenate([force, moment])


def reference_rates(veh, nu, angles, delta, n_rad_s, current_ned, current_rate_ned):
    """(nu_dot, position rate NED, Euler rates) for absolute nu and a uniform current (NED)."""
    nu = np.asarray(nu, dtype=float)
    R = rotation(*angles)
    v_c = R.T @ np.asarray(current_ned, dtype=float)
    nu_r = nu - np.concatenate([v_c, np.zeros(3)])
    tau = (rigid_body_terms(veh, nu_r) + hydrodynamic_terms(veh, nu_r) + control_terms(veh, nu_r, delta, n_rad_s)
           + crossflow_terms(veh, nu_r) + restoring_terms(veh, angles))
    nu_r_dot = np.linalg.solve(np.asarray(veh.mass_matrix), tau)
    omega = nu[3:]
    vc_dot = -np.cross(omega, v_c) + R.T @ np.asarray(current_rate_ned, dtype=float)
    nu_dot = nu_r_dot + np.concatenate([vc_dot, np.zeros(3)])
    pos_dot = R @ nu[:3]
    euler_dot = euler_rate_matrix(angles[0], angles[1]) @ omega
    return nu_dot, pos_dot, euler_dot
