"""The 6-state horizontal filter: its covariance algebra against numpy's matrices, and the DVL scale and
heading bias learnt from fixes over a turn."""
import math

import numpy as np
import pytest

from autopilot.arith import FIXED, FLOAT
from autopilot.nav import horizontal as hz
from autopilot.nav.estimate import nav_output
from autopilot.nav.filter import initial_nav_state, make_nav_params, nav_step
from autopilot.nav.health import make_health_params
from autopilot.nav.samples import FIX_USBL, AhrsSample, DepthSample, DvlSample, FixSample
from autopilot.nav.scalar import make_ratio_table
from autopilot.params import ParamSet


def _full(cov):
    m = np.zeros((6, 6))
    for i in range(6):
        for j in range(6):
            m[i, j] = cov[hz.IDX[i][j]]
    return m


def _packed(m):
    return tuple(float(m[i, j]) for i in range(6) for j in range(i, 6))


def _spd(seed):
    a = np.random.default_rng(seed).normal(size=(6, 6))
    return a @ a.T + 6.0 * np.eye(6)


def test_packing_is_the_upper_triangle_row_by_row():
    m = _spd(1)
    assert _packed(m) == tuple(_packed(m))
    assert np.allclose(_full(_packed(m)), m)
    assert hz.N_COV == 21 and hz.IDX[0][5] == 5 and hz.IDX[1][1] == 6 and hz.IDX[5][5] == 20


@pytest.mark.parametrize("dn, de", [(1.5, 0.0), (0.3, -1.4), (-1.0, 1.0)])
def test_prediction_is_f_p_ft_plus_q(dn, de):
    m, a = _spd(2), 0.2 / 100.0
    q = (0.01, 0.02, 0.3, 0.4, 0.05, 0.06)
    f = np.eye(6)
    f[0, 2], f[0, 4], f[0, 5] = a, a * dn, a * de
    f[1, 3], f[1, 4], f[1, 5] = a, a * de, -a * dn
    expected = f @ m @ f.T + np.diag(q)
    assert np.allclose(_full(hz.predict(_packed(m), a, dn, de, q)), expected, atol=1e-12)


def test_two_sequential_components_are_the_joint_kalman_update_of_now():
    m = _spd(3)
    x = tuple(np.random.default_rng(4).normal(size=6))
    z, r = np.array([x[0] + 1.2, x[1] - 0.7]), 0.8
    h = np.zeros((2, 6))
    h[0, 0] = h[1, 1] = 1.0
    s = h @ m @ h.T + r * np.eye(2)
    k = m @ h.T @ np.linalg.inv(s)
    inn = z - h @ np.array(x)
    c0, c1 = hz.col(_packed(m), 0), hz.col(_packed(m), 1)
    rt = make_ratio_table(FLOAT)
    x1, cov1, ok = hz.update2(rt, x, _packed(m), 0, 1, inn[0], inn[1], c0, c1, c0, c1, r, 1e9)
    assert ok
    assert np.allclose(x1, np.array(x) + k @ inn, atol=1e-9)
    assert np.allclose(_full(cov1), m - k @ h @ m, atol=1e-9)
    nis = float(inn @ np.linalg.inv(s) @ inn)
    _x, _c, ok = hz.update2(rt, x, _packed(m), 0, 1, inn[0], inn[1], c0, c1, c0, c1, r, nis * 0.999)
    assert not ok                                             # the gate is the joint chi-square


def test_a_measurement_of_a_past_state_is_the_augmented_state_update():
    # x_now = Phi x_past + w: the joint covariance [[P, Phi M], [M Phi^T, M]], the fix measures x_past
    big = _spd(5)
    past_m = _spd(6)
    a, sn, se = 1.0 / 100.0, 1.5 / 100.0, 0.2 / 100.0
    phi = np.eye(6)
    phi[0, 2], phi[0, 4], phi[0, 5] = a, sn, se
    phi[1, 3], phi[1, 4], phi[1, 5] = a, se, -sn
    p_now = phi @ past_m @ phi.T + np.diag(np.diag(big)) * 0.01
    cross = phi @ past_m
    h = np.zeros((2, 6))
    h[0, 0] = h[1, 1] = 1.0
    r = 4.0
    inn = np.array([0.9, -1.6])
    s = h @ past_m @ h.T + r * np.eye(2)
    k = cross @ h.T @ np.linalg.inv(s)
    x = tuple(np.zeros(6))
    m0, m1 = hz.col(_packed(past_m), 0), hz.col(_packed(past_m), 1)
    c0, c1 = hz.phi_col(m0, a, sn, se), hz.phi_col(m1, a, sn, se)
    x1, cov1, ok = hz.update2(make_ratio_table(FLOAT), x, _packed(p_now), 0, 1, inn[0], inn[1], m0, m1,
                              c0, c1, r, 1e9)
    assert ok
    assert np.allclose(x1, k @ inn, atol=1e-9)
    assert np.allclose(_full(cov1), p_now - k @ h @ cross.T, atol=1e-9)


def _l_run(scale, bias_deg, current=(0.2, -0.3), speed=1.5, leg_s=150.0, fix_sigma_m=0.5):
    """North for leg_s, a 20 s turn to east, east for leg_s: AHRS heading `bias_deg` high, DVL water track
    scaled by `scale`; exact fixes every 5 s (declared fix_sigma_m), 1 s late. Samples in delivery order."""
    out, pending = [], []
    bias = math.radians(bias_deg)
    north = east = 0.0
    turn_s, total = 20.0, 2 * leg_s + 20.0
    for k in range(int(total * 100) + 1):
        t_us, ts = k * 10_000, k * 0.01
        frac = min(max((ts - leg_s) / turn_s, 0.0), 1.0)
        psi = frac * math.pi / 2
        r = (math.pi / 2 / turn_s) if 0.0 < ts - leg_s < turn_s else 0.0
        if t_us % 50_000 == 0:
            out.append(AhrsSample(t_us, 0.0, 0.0, math.remainder(psi + bias, 2 * math.pi), 0.0, 0.0, r))
        if t_us % 200_000 == 0:
            out.append(DvlSample(t_us, False, 0.0, 0.0, 0.0, True, scale * speed, 0.0, 0.0))
        if t_us % 100_000 == 0:
            out.append(DepthSample(t_us, 10.0))
        if t_us % 5_000_000 == 0:
            fix = FixSample(t_us, north, east, fix_sigma_m, FIX_USBL)
            pending.append((t_us + (0 if t_us == 0 else 1_000_000), fix))
        while pending and pending[0][0] <= t_us:
            out.append(pending.pop(0)[1])
        north += (speed * math.cos(psi) + current[0]) * 0.01
        east += (speed * math.sin(psi) + current[1]) * 0.01
    return out, (north, east)


def _fly(samples, ar):
    params = ParamSet.default()
    p = make_nav_params(ar, params)
    s = initial_nav_state(p)
    for x in samples:
        s = nav_step(p, s, x)
    return p, make_health_params(p, params), s


@pytest.mark.slow
def test_a_turn_separates_the_dvl_scale_and_the_heading_bias_from_the_current():
    samples, (north, east) = _l_run(scale=1.012, bias_deg=1.5)
    p, h, s = _fly(samples, FLOAT)
    f = FLOAT.to_float
    assert f(s.sc_pct) == pytest.approx((1 / 1.012 - 1) * 100, abs=0.2)      # -1.19 %
    assert f(s.hb_crad) == pytest.approx(math.radians(1.5) * 100, abs=0.3)   # 2.62 crad
    assert f(s.cn_cms) == pytest.approx(20.0, abs=0.5) and f(s.ce_cms) == pytest.approx(-30.0, abs=0.5)
    nav, _ = nav_output(p, h, s, samples[-1].t_us)
    assert math.hypot(nav.north_m - north, nav.east_m - east) < 0.5


@pytest.mark.slow
def test_the_six_state_filter_in_q16_16_follows_float_over_a_turn():
    samples, _ = _l_run(scale=0.99, bias_deg=-1.0, leg_s=100.0)
    pf, hf, sf = _fly(samples, FLOAT)
    pq, hq, sq = _fly(samples, FIXED)
    t = samples[-1].t_us
    nf, _ = nav_output(pf, hf, sf, t)
    nq, _ = nav_output(pq, hq, sq, t)
    assert abs(nf.north_m - nq.north_m) < 0.1 and abs(nf.east_m - nq.east_m) < 0.1
    # the biases themselves agree within about one sigma of their estimate there (0.35 crad, 0.35 %)
    assert abs(FLOAT.to_float(sf.hb_crad) - FIXED.to_float(sq.hb_crad)) < 0.5
    assert abs(FLOAT.to_float(sf.sc_pct) - FIXED.to_float(sq.sc_pct)) < 0.5
