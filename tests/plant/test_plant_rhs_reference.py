"""The fast scalar right-hand side equals a plainly written numpy reference of the same physics."""
from __future__ import annotations

import math
import random
import re

import numpy as np
import pytest

from hil_sim.plant_forces import build_rhs
from hil_sim.vehicle import VEHICLE_DIR, load_vehicle
from plant_helpers import nps
from plant_reference import crossflow_terms, reference_rates, rigid_body_terms


def _random_case(rng: random.Random, with_current: bool):
    nu = [rng.uniform(0.6, 2.5), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3),
          rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)]
    angles = [rng.uniform(-0.5, 0.5), rng.uniform(-0.6, 0.6), rng.uniform(-3.1, 3.1)]
    delta = [rng.uniform(-0.35, 0.35) for _ in range(4)]
    n = rng.uniform(0.0, 157.0)
    cur = [rng.uniform(-0.3, 0.3) for _ in range(3)] if with_current else [0.0, 0.0, 0.0]
    acc = [rng.uniform(-0.01, 0.01) for _ in range(3)] if with_current else [0.0, 0.0, 0.0]
    return nu, angles, delta, n, cur, acc


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("with_current", [False, True])
def test_fast_rhs_matches_the_reference_model(seed, with_current):
    veh = nps()
    rhs = build_rhs(veh)
    rng = random.Random(seed)
    for _ in range(25):
        nu, angles, delta, n, cur, acc = _random_case(rng, with_current)
        nu_dot, pos_dot, euler_dot = reference_rates(veh, nu, angles, delta, n, cur, acc)
        expected = np.concatenate([nu_dot, pos_dot, euler_dot])
        got = np.array(rhs(*nu, *angles, *delta, n, *cur, *acc))
        assert np.allclose(got, expected, rtol=1e-9, atol=1e-12), (got - expected)


def test_rigid_body_heave_term_has_the_newton_euler_sign():
    # Pitching nose-up at forward speed the body axes turn under the velocity: Z_rb = m (u q + zG q^2)
    # (the paper's Eq. 3, m[w_dot - u q + v p ...]); the source's bracket has the opposite sign.
    veh = nps()
    u, q = 2.0, 0.1
    tau = rigid_body_terms(veh, np.array([u, 0.0, 0.0, 0.0, q, 0.0]))
    assert tau[2] == pytest.approx(veh.mass_kg * (u * q + veh.cg_m[2] * q * q), rel=1e-12)


ABS_TERMS = {"Xuu": -0.004, "Yr|r|": 0.01, "Yv|r|": -0.02, "Yv|v|": -0.3, "Zq|q|": -0.01, "Zw|q|": 0.02,
             "Zw|w|": -0.3, "Kp|p|": -0.002, "Kv|v|": 0.001, "Kdr": 0.003, "Mq|q|": -0.01, "Mw|q|": 0.02,
             "Mw|w|": 0.05, "Nr|r|": -0.01, "Nv|r|": 0.02, "Nv|v|": 0.03}


def test_the_paper_quadratic_terms_enter_when_a_vehicle_file_gives_them(tmp_path):
    text = (VEHICLE_DIR / "nps_auv.toml").read_text()
    for name, value in ABS_TERMS.items():
        key = f'"{name}"' if "|" in name else name
        text, count = re.subn(rf'^{re.escape(key)}( *)= {{ value = 0\.0,', f"{key}\\1= {{ value = {value},", text,
                              flags=re.M)
        assert count == 1, name
    path = tmp_path / "with_abs.toml"
    path.write_text(text)
    veh = load_vehicle(path)
    assert all(veh.coeff[k] == v for k, v in ABS_TERMS.items())
    rhs = build_rhs(veh)
    plain = build_rhs(nps())
    rng = random.Random(99)
    for _ in range(30):
        nu, angles, delta, n, cur, acc = _random_case(rng, True)
        nu[1:] = [-x if rng.random() < 0.5 else x for x in nu[1:]]
        nu_dot, pos_dot, euler_dot = reference_rates(veh, nu, angles, delta, n, cur, acc)
        expected = np.concatenate([nu_dot, pos_dot, euler_dot])
        got = np.array(rhs(*nu, *angles, *delta, n, *cur, *acc))
        assert np.allclose(got, expected, rtol=1e-9, atol=1e-12)
        assert not np.allclose(got, plain(*nu, *angles, *delta, n, *cur, *acc), rtol=1e-6)


def _at_rest(rhs, w, q):
    return rhs(0.0, 0.0, w, 0.0, q, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def test_at_rest_a_pitch_rate_alone_is_damped_both_ways_and_heave_alone_is_opposed():
    rhs = build_rhs(nps())
    assert _at_rest(rhs, 0.0, 0.1)[4] < 0.0 < _at_rest(rhs, 0.0, -0.1)[4]
    assert _at_rest(rhs, 0.2, 0.0)[2] < 0.0 < _at_rest(rhs, -0.2, 0.0)[2]


def test_crossflow_moment_is_x_cross_the_same_strip_forces_not_the_source_form():
    # With heave and pitch rate together the source's Cm (w + x q) and the physical x-cross-F of the strip
    # forces (w - x q) differ; the plant must follow the physics (checked at rest, where cross-flow dominates).
    veh = nps()
    rhs = build_rhs(veh)
    w, q = 0.3, 0.08
    nu_r = np.array([0.0, 0.0, w, 0.0, q, 0.0])
    physical = crossflow_terms(veh, nu_r)
    L, n = veh.length_m, veh.crossflow_strips
    dx = L / (n - 1)
    source_cm = 0.0
    for x in np.linspace(-L / 2, L / 2, n):
        vz = w - x * q
        drag = veh.crossflow_cdz * veh.crossflow_width_m * vz**2
        source_cm += dx * drag * (w + x * q) / abs(vz) * x
    source_m = -0.5 * veh.rho_kg_m3 * source_cm
    assert abs(physical[4] - source_m) > 0.1 * abs(physical[4])
    expected, _, _ = reference_rates(veh, nu_r, (0.0, 0.0, 0.0), (0.0,) * 4, 0.0, (0.0,) * 3, (0.0,) * 3)
    got = np.array(_at_rest(rhs, w, q)[:6])
    assert np.allclose(got, expected, rtol=1e-9, atol=1e-12)


def test_rhs_is_finite_and_continuous_through_zero_surge_speed():
    veh = nps()
    rhs = build_rhs(veh)
    n = 157.0
    def at(u):
        return np.array(rhs(u, 0.05, 0.02, 0.01, 0.01, 0.02, 0.0, 0.0, 0.0, 0.1, 0.1, 0.0, 0.0, n,
                            0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    zero = at(0.0)
    assert np.all(np.isfinite(zero))
    # Lipschitz through u = 0: a change of eps in u changes every rate by O(eps), no 1/u anywhere
    for eps in (1e-3, 1e-6, 1e-9):
        assert np.max(np.abs(at(eps) - zero)) <= 2.0 * eps
        assert np.max(np.abs(at(-eps) - zero)) <= 2.0 * eps


def test_bollard_thrust_at_rest_is_the_propeller_law_limit():
    # u -> 0 at full rpm: X = r2 Cd0 a^2 with a = 0.012 n (the source's u^2 |prop| prop as u -> 0+)
    veh = nps()
    rhs = build_rhs(veh)
    n = 1500 * 2 * math.pi / 60
    a = veh.prop_speed_per_rad_s * n
    thrust = veh.scale(2) * veh.prop_cd0 * a * a
    u_dot = rhs(*([0.0] * 13), n, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)[0]
    expected = float(veh.mass_matrix_inv[0, 0]) * thrust
    assert u_dot == pytest.approx(expected, rel=1e-12)
