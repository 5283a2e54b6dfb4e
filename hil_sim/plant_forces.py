"""The right-hand side of the 6-DOF model: body accelerations and Euler/position rates, scalar floats only.

`build_rhs(vehicle)` folds every coefficient product (r2*Xvv, r3*Xvr + m, ...) into closure constants once,
and returns `rhs(u, v, w, p, q, r, phi, theta, psi, d_r, d_s, d_bp, d_bs, n_rad_s, cn, ce, cd, an, ae, ad)`:
  u..r            absolute body velocity (m/s, rad/s)
  phi..psi        ZYX Euler angles (rad)
  d_r..d_bs, n    actual actuator positions (rad) and shaft speed (rad/s)
  cn, ce, cd      current velocity in NED (m/s) at this instant
  an, ae, ad      its time derivative in NED (m/s^2), zero for a constant current
returning (u_dot, v_dot, w_dot, p_dot, q_dot, r_dot, north_dot, east_dot, down_dot, phi_dot, theta_dot,
psi_dot). The model and every sign choice are written up in docs/plant.md; in short:
  * hydrodynamic, rigid-body and control terms of the NPS model use the water-relative velocity
    nu_r = nu - [R^T c; 0]; M nu_r_dot = tau(nu_r, eta, delta) (exact for a uniform current when W = B);
  * nu_dot = nu_r_dot + nu_c x omega + R^T c_dot, and the kinematics use the absolute nu;
  * the rigid-body Coriolis terms are the Newton-Euler ones (the source's heave bracket and its pitch
    (Iz - Ix) p r term have the opposite, unphysical sign; the paper's Eqs. 3 and 5 agree with these);
  * propeller terms are written so that nothing divides by u (see the comment at the propeller constants);
  * cross-flow strips use the local velocity (v + x r, w - x q) for the forces and the moments.
"""
from __future__ import annotations

import math


def build_rhs(veh):
    """Precompute the coefficient products of `veh` and return the scalar right-hand-side function."""
    c = veh.coeff
    L = veh.length_m
    rho = veh.rho_kg_m3
    r2 = 0.5 * rho * L ** 2
    r3 = r2 * L
    r4 = r3 * L
    r5 = r4 * L
    m = veh.mass_kg
    xg, yg, zg = veh.cg_m
    xb, yb, zb = veh.cb_m
    Ix, Iy, Iz, Ixy, Iyz, Ixz = veh.inertia_kg_m2
    W = veh.weight_n
    B = veh.buoyancy_n

    # --- surge: hydrodynamic + rigid body m(r v - q w) + m[xg(q^2+r^2) - yg p q - zg p r]
    kXvv = r2 * c["Xvv"]; kXww = r2 * c["Xww"]
    kXvr = r3 * c["Xvr"] + m; kXwq = r3 * c["Xwq"] - m; kXvp = r3 * c["Xvp"]
    kXqq = r4 * c["Xqq"] + m * xg; kXrr = r4 * c["Xrr"] + m * xg; kXpq = -m * yg
    kXpr = r4 * c["Xpr"] - m * zg; kXpp = r4 * c["Xpp"]
    kXuu = r2 * c["Xuu"]
    kXrdr = r3 * c["Xrdr"]; kXqds = r3 * c["Xqds"]; kXqdb2 = r3 * c["Xqdb2"]
    kXvdr = r2 * c["Xvdr"]; kXwds = r2 * c["Xwds"]; kXwdb2 = r2 * c["Xwdb2"]
    kXdsds = r2 * c["Xdsds"]; kXdrdr = r2 * c["Xdrdr"]
    kXqdsn = r3 * c["Xqdsn"]; kXwdsn = r2 * c["Xwdsn"]; kXdsdsn = r2 * c["Xdsdsn"]
    # --- sway: rigid body m(p w - r u) - m[xg p q - yg(p^2+r^2) + zg q r]
    kYuv = r2 * c["Yv"]; kYvw = r2 * c["Yvw"]
    kYup = r3 * c["Yp"]; kYur = r3 * c["Yr"] - m; kYvq = r3 * c["Yvq"]; kYwp = r3 * c["Ywp"] + m
    kYwr = r3 * c["Ywr"]
    kYpq = r4 * c["Ypq"] - m * xg; kYqr = r4 * c["Yqr"] - m * zg; kYpp = m * yg; kYrr = m * yg
    kYdr = r2 * c["Ydr"]
    kYrar = r4 * c["Yr|r|"]; kYvar = r3 * c["Yv|r|"]; kYvav = r2 * c["Yv|v|"]
    # --- heave: rigid body m(q u - p v) - m[xg p r + yg q r - zg(p^2+q^2)]
    kZuw = r2 * c["Zw"]; kZvv = r2 * c["Zvv"]
    kZuq = r3 * c["Zq"] + m; kZvp = r3 * c["Zvp"] - m; kZvr = r3 * c["Zvr"]
    kZpp = r4 * c["Zpp"] + m * zg; kZpr = r4 * c["Zpr"] - m * xg; kZrr = r4 * c["Zrr"]
    kZqr = -m * yg; kZqq = m * zg
    kZds = r2 * c["Zds"]; kZdb2 = r2 * c["Zdb2"]
    kZqn = r3 * c["Zqn"]; kZwn = r2 * c["Zwn"]; kZdsn = r2 * c["Zdsn"]
    kZqaq = r4 * c["Zq|q|"]; kZwaq = r3 * c["Zw|q|"]; kZwaw = r2 * c["Zw|w|"]
    # --- roll: -(w x I w)_x - m (rg x (w x v))_x
    kKuv = r3 * c["Kv"]; kKvw = r3 * c["Kvw"]
    kKup = r4 * c["Kp"]; kKur = r4 * c["Kr"] + m * zg; kKvq = r4 * c["Kvq"]; kKwp = r4 * c["Kwp"] - m * zg
    kKwr = r4 * c["Kwr"]
    kKpq = r5 * c["Kpq"] + Ixz; kKqr = r5 * c["Kqr"] + (Iy - Iz); kKpr = -Ixy; kKrr = -Iyz; kKqq = Iyz
    kKvp = -m * yg; kKuq = m * yg
    kKpn = r4 * c["Kpn"]; kKprop = r3 * c["Kprop"]; kKdb2 = r3 * c["Kdb2"]; kKdr = r3 * c["Kdr"]
    kKpap = r5 * c["Kp|p|"]; kKvav = r3 * c["Kv|v|"]
    # --- pitch: (Iz - Ix) p r + Ixy q r - Iyz p q - Ixz(p^2 - r^2) + m[xg(p v - q u) - zg(q w - r v)]
    kMuw = r3 * c["Muw"]; kMvv = r3 * c["Mvv"]
    kMuq_h = r4 * c["Muq"]; kMuq = -m * xg; kMvp = r4 * c["Mvp"] + m * xg; kMvr = r4 * c["Mvr"] + m * zg
    kMwq = -m * zg
    kMpp = r5 * c["Mpp"] - Ixz; kMpr = r5 * c["Mpr"] + (Iz - Ix); kMrr = r5 * c["Mrr"] + Ixz
    kMqr = Ixy; kMpq = -Iyz
    kMds = r3 * c["Mds"]; kMdb2 = r3 * c["Mdb2"]
    kMqn = r4 * c["Mqn"]; kMwn = r3 * c["Mwn"]; kMdsn = r3 * c["Mdsn"]
    kMqaq = r5 * c["Mq|q|"]; kMwaq = r4 * c["Mw|q|"]; kMwaw = r3 * c["Mw|w|"]
    # --- yaw: (Ix - Iy) p q + Ixy(p^2 - q^2) + Iyz p r - Ixz q r - m[xg(r u - p w) - yg(q w - r v)]
    kNuv = r3 * c["Nv"]; kNvw = r3 * c["Nvw"]
    kNup = r4 * c["Np"]; kNur_h = r4 * c["Nr"]; kNur = -m * xg; kNvq = r4 * c["Nvq"]; kNwp = r4 * c["Nwp"] + m * xg
    kNwr = r4 * c["Nwr"]
    kNpq = r5 * c["Npq"] + (Ix - Iy); kNqr = r5 * c["Nqr"] - Ixz; kNpp = Ixy; kNqq = -Ixy; kNpr = Iyz
    kNwq = m * yg; kNvr = -m * yg
    kNprop = r3 * c["Nprop"]; kNdr = r3 * c["Ndr"]
    kNrar = r5 * c["Nr|r|"]; kNvar = r4 * c["Nv|r|"]; kNvav = r3 * c["Nv|v|"]
    has_abs_terms = any(c[k] != 0.0 for k in ("Xuu", "Yr|r|", "Yv|r|", "Yv|v|", "Zq|q|", "Zw|q|", "Zw|w|",
                                                 "Kp|p|", "Kv|v|", "Mq|q|", "Mw|q|", "Mw|w|", "Nr|r|", "Nv|r|",
                                                 "Nv|v|"))

    # --- propeller. The source writes prop = k n / u, Xprop = Cd0 (|prop| prop - 1) and the thrust-loading
    # factor epsilon = -1 + sgn(n)/sgn(u) (sqrt(1 + Ct) - 1) / (sqrt(1 + Ct1) - 1), Ct = Ct1 |prop| prop, and
    # every use of epsilon carries at least one factor u. For u > 0 these are exactly
    #     u^2 Xprop   = Cd0 (a|a| - u|u|),   a = k n (the steady speed the shaft speed asks for)
    #     epsilon * u = -u + sgn(n) (sqrt(u^2 + Ct1 a^2) - |u|) / (sqrt(1 + Ct1) - 1)
    # which stay finite and smooth through u = 0 (bollard thrust Cd0 a|a|) with the same steady state u = a.
    # sqrt(u^2 + Ct1 a^2) - |u| is computed as Ct1 a^2 / (sqrt(u^2 + Ct1 a^2) + |u|) against cancellation.
    # u is the water-relative surge speed (the propeller works in the water).
    k_prop = veh.prop_speed_per_rad_s
    kThr = r2 * veh.prop_cd0
    ct1 = veh.prop_thrust_loading * L * L / 2.0
    inv_eps_den = 1.0 / (math.sqrt(ct1 + 1.0) - 1.0)

    # --- restoring: tau = -g(eta) with G = W rg - B rb
    wmb = W - B
    Gx = W * xg - B * xb; Gy = W * yg - B * yb; Gz = W * zg - B * zb

    # --- cross-flow strips, symmetric pairs at +-x (and the centre strip when the count is odd)
    n_strips = veh.crossflow_strips
    dx = L / (n_strips - 1)
    xs = [-L / 2.0 + i * dx for i in range(n_strips)]
    pair_xs = tuple(x for x in xs if x > 1e-12 * L)
    has_centre = n_strips % 2 == 1
    cy = veh.crossflow_cdy * veh.crossflow_height_m
    cz = veh.crossflow_cdz * veh.crossflow_width_m
    kcf = 0.5 * rho * dx

    (i11, i12, i13, i14, i15, i16, i21, i22, i23, i24, i25, i26, i31, i32, i33, i34, i35, i36,
     i41, i42, i43, i44, i45, i46, i51, i52, i53, i54, i55, i56, i61, i62, i63, i64, i65, i66) = \
        veh.mass_matrix_inv_flat

    sin = math.sin
    cos = math.cos
    sqrt = math.sqrt

    def rhs(u, v, w, p, q, r, phi, th, psi, d_r, d_s, d_bp, d_bs, n, cn, ce, cd, an, ae, ad):
        sphi = sin(phi); cphi = cos(phi); sth = sin(th); cth = cos(th); spsi = sin(psi); cpsi = cos(psi)
        # R (body -> NED), ZYX
        R11 = cpsi * cth
        R21 = spsi * cth
        R31 = -sth
        sth_sphi = sth * sphi
        sth_cphi = sth * cphi
        R12 = cpsi * sth_sphi - spsi * cphi
        R22 = spsi * sth_sphi + cpsi * cphi
        R32 = cth * sphi
        R13 = cpsi * sth_cphi + spsi * sphi
        R23 = spsi * sth_cphi - cpsi * sphi
        R33 = cth * cphi

        # current in body axes and the water-relative velocity
        uc = R11 * cn + R21 * ce + R31 * cd
        vc = R12 * cn + R22 * ce + R32 * cd
        wc = R13 * cn + R23 * ce + R33 * cd
        ur = u - uc
        vr = v - vc
        wr = w - wc

        uu = ur * ur; uv = ur * vr; uw = ur * wr; up = ur * p; uq = ur * q; ur_ = ur * r
        vv = vr * vr; vw = vr * wr; vp = vr * p; vq = vr * q; vr_ = vr * r
        ww = wr * wr; wp = wr * p; wq = wr * q; wr_ = wr * r
        pp = p * p; pq = p * q; pr = p * r; qq = q * q; qr = q * r; rr = r * r

        # propeller: thrust - axial drag, and epsilon * u_r without dividing by u_r
        # the five pure damping terms (Yv u v, Zw u w, Kp u p, Muq u q, Nr u r) take |u_r|: see docs/plant.md
        au = ur if ur >= 0.0 else -ur
        av = au * vr; aw = au * wr; ap_ = au * p; aq_ = au * q; ar_ = au * r

        a = k_prop * n
        aa = a * a
        s_den = sqrt(uu + ct1 * aa) + au
        s = ct1 * aa / s_den if s_den > 0.0 else 0.0
        eu = (-ur + s * inv_eps_den) if a >= 0.0 else (-ur - s * inv_eps_den)
        thrust = kThr * ((aa if a >= 0.0 else -aa) - ur * au)

        d_b = d_bp + d_bs
        uu_ds = uu * d_s

        X = (kXvv * vv + kXww * ww + kXvr * vr_ + kXwq * wq + kXvp * vp + kXqq * qq + kXrr * rr + kXpq * pq
             + kXpr * pr + kXpp * pp
             + (kXrdr * ur_ + kXvdr * uv + kXdrdr * uu * d_r) * d_r
             + (kXqds * uq + kXwds * uw + kXdsds * uu_ds) * d_s + (kXqdb2 * uq + kXwdb2 * uw) * d_b
             + (kXqdsn * q + kXwdsn * wr + kXdsdsn * ur * d_s) * d_s * eu
             + thrust - wmb * sth)
        Y = (kYuv * av + kYvw * vw + kYup * up + kYur * ur_ + kYvq * vq + kYwp * wp + kYwr * wr_ + kYpq * pq
             + kYqr * qr + kYpp * pp + kYrr * rr + kYdr * uu * d_r + wmb * R32)
        Z = (kZuw * aw + kZvv * vv + kZuq * uq + kZvp * vp + kZvr * vr_ + kZpp * pp + kZpr * pr + kZrr * rr
             + kZqr * qr + kZqq * qq + kZds * uu_ds + kZdb2 * uu * d_b
             + (kZqn * q + kZwn * wr + kZdsn * ur * d_s) * eu + wmb * R33)
        K = (kKuv * uv + kKvw * vw + kKup * ap_ + kKur * ur_ + kKvq * vq + kKwp * wp + kKwr * wr_ + kKpq * pq
             + kKqr * qr + kKpr * pr + kKrr * rr + kKqq * qq + kKvp * vp + kKuq * uq
             + kKpn * p * eu + kKprop * uu * ur + (kKdb2 * d_b + kKdr * d_r) * uu
             + Gy * R33 - Gz * R32)
        M = (kMuw * uw + kMvv * vv + kMuq * uq + kMuq_h * aq_ + kMvp * vp + kMvr * vr_ + kMwq * wq + kMpp * pp
             + kMpr * pr + kMrr * rr + kMqr * qr + kMpq * pq + (kMds * d_s + kMdb2 * d_b) * uu
             + (kMqn * q + kMwn * wr + kMdsn * ur * d_s) * eu
             - Gz * sth - Gx * R33)
        N = (kNuv * uv + kNvw * vw + kNup * up + kNur * ur_ + kNur_h * ar_ + kNvq * vq + kNwp * wp + kNwr * wr_
             + kNpq * pq + kNqr * qr + kNpp * pp + kNqq * qq + kNpr * pr + kNwq * wq + kNvr * vr_
             + (kNprop + kNdr * d_r) * uu + Gx * R32 + Gy * sth)
        if has_abs_terms:
            aur = ur if ur >= 0.0 else -ur
            avr = vr if vr >= 0.0 else -vr
            awr = wr if wr >= 0.0 else -wr
            ap = p if p >= 0.0 else -p
            aq = q if q >= 0.0 else -q
            arr = r if r >= 0.0 else -r
            X += kXuu * ur * aur
            Y += kYrar * r * arr + kYvar * vr * arr + kYvav * vr * avr
            Z += kZqaq * q * aq + kZwaq * wr * aq + kZwaw * wr * awr
            K += kKpap * p * ap + kKvav * vr * avr
            M += kMqaq * q * aq + kMwaq * wr * aq + kMwaw * wr * awr
            N += kNrar * r * arr + kNvar * vr * arr + kNvav * vr * avr

        # cross-flow drag: strip at x sees (v + x r, w - x q); moments are x cross force
        sy = 0.0; sz = 0.0; sm = 0.0; sn = 0.0
        if has_centre:
            ss = vv + ww
            if ss > 0.0:
                f = (cy * vv + cz * ww) / sqrt(ss)
                sy = f * vr
                sz = f * wr
        for x in pair_xs:
            xr = x * r
            xq = x * q
            y1 = vr + xr; z1 = wr - xq
            y2 = vr - xr; z2 = wr + xq
            a1 = y1 * y1; b1 = z1 * z1; s1 = a1 + b1
            a2 = y2 * y2; b2 = z2 * z2; s2 = a2 + b2
            f1 = (cy * a1 + cz * b1) / sqrt(s1) if s1 > 0.0 else 0.0
            f2 = (cy * a2 + cz * b2) / sqrt(s2) if s2 > 0.0 else 0.0
            fy1 = f1 * y1; fy2 = f2 * y2; fz1 = f1 * z1; fz2 = f2 * z2
            sy += fy1 + fy2
            sz += fz1 + fz2
            sn += x * (fy1 - fy2)
            sm += x * (fz1 - fz2)
        Y -= kcf * sy
        Z -= kcf * sz
        M += kcf * sm
        N -= kcf * sn

        # water-relative accelerations, then the absolute ones
        du = i11 * X + i12 * Y + i13 * Z + i14 * K + i15 * M + i16 * N + vc * r - wc * q
        dv = i21 * X + i22 * Y + i23 * Z + i24 * K + i25 * M + i26 * N + wc * p - uc * r
        dw = i31 * X + i32 * Y + i33 * Z + i34 * K + i35 * M + i36 * N + uc * q - vc * p
        dp = i41 * X + i42 * Y + i43 * Z + i44 * K + i45 * M + i46 * N
        dq = i51 * X + i52 * Y + i53 * Z + i54 * K + i55 * M + i56 * N
        dr = i61 * X + i62 * Y + i63 * Z + i64 * K + i65 * M + i66 * N
        if an != 0.0 or ae != 0.0 or ad != 0.0:
            du += R11 * an + R21 * ae + R31 * ad
            dv += R12 * an + R22 * ae + R32 * ad
            dw += R13 * an + R23 * ae + R33 * ad

        # kinematics on the absolute velocity
        qs_rc = q * sphi + r * cphi
        return (du, dv, dw, dp, dq, dr,
                R11 * u + R12 * v + R13 * w,
                R21 * u + R22 * v + R23 * w,
                R31 * u + R32 * v + R33 * w,
                p + qs_rc * sth / cth,
                q * cphi - r * sphi,
                qs_rc / cth)

    return rhs

