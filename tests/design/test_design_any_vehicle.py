"""The design tool on any vehicle file: the shipped REMUS 100 gains are what it makes, its robustness report
reads true margins, and the describing-function and kept-pole options behave as documented."""
import math

import numpy as np
import pytest

from autopilot.gains import load_gains
from hil_sim.design.gains_file import render_gains_toml
from hil_sim.design.linear_models import QuadAmplitudes, diving_model, steering_model
from hil_sim.design.procedure import design_autopilot, resolve_poles
from hil_sim.design.robustness import expm, linear_gain, loop_margins, sampled_plant, spectral_radius
from hil_sim.vehicle import load_vehicle

REMUS_ARGS = dict(heading_poles=(0.0, -0.3, "open"), pitch_poles=(0.0, -0.35, -0.6, "open"),
                  amplitudes=QuadAmplitudes(0.05, 0.1, 0.05, 0.1))


@pytest.fixture(scope="module")
def remus():
    return load_vehicle("remus100")


def test_shipped_remus_gains_are_regenerated_by_the_design_tool(remus, tmp_path):
    shipped = load_gains("remus100_u1p5")
    assert "--heading-poles 0,-0.3,open --pitch-poles 0,-0.35,-0.6,open --amplitudes 0.05,0.1" in shipped.meta.source
    design = design_autopilot(remus, shipped.meta.u0_m_s, **REMUS_ARGS)
    path = tmp_path / "fresh.toml"
    path.write_text(render_gains_toml("remus100", 1.5, design.heading, design.pitch, "t", vehicle=remus))
    fresh = load_gains(path)
    for plane in ("heading", "pitch"):
        a, b = getattr(shipped, plane), getattr(fresh, plane)
        np.testing.assert_allclose(a.h, b.h, rtol=1e-9)
        np.testing.assert_allclose(a.k, b.k, rtol=1e-9, atol=1e-12)
        assert a.hb_inv == pytest.approx(b.hb_inv, rel=1e-9)
        assert a.boundary_layer == pytest.approx(b.boundary_layer)
    assert shipped.limits == fresh.limits and dict(shipped.params) == dict(fresh.params)


def test_gains_limits_are_the_vehicle_files_limits():
    for gains, vehicle in (("nps_auv_u1p5", "nps_auv"), ("remus100_u1p5", "remus100")):
        g, v = load_gains(gains), load_vehicle(vehicle)
        assert g.limits.rudder_max_deg == pytest.approx(math.degrees(v.rudder_max_rad))
        assert g.limits.stern_max_deg == pytest.approx(math.degrees(v.stern_max_rad))
        assert g.limits.rpm_max == v.rpm_max
        assert dict(g.params)["SMC_RUD_MAX_DEG"] == pytest.approx(g.limits.rudder_max_deg)


def test_amplitudes_change_nothing_on_a_vehicle_without_quadratic_terms():
    nps = load_vehicle("nps_auv")
    amp = QuadAmplitudes(0.1, 0.2, 0.1, 0.2)
    np.testing.assert_array_equal(steering_model(nps, 1.5).a, steering_model(nps, 1.5, amp).a)
    np.testing.assert_array_equal(diving_model(nps, 1.5).a, diving_model(nps, 1.5, amp).a)


def test_quadratic_damping_at_amplitude_stabilises_remus_linear_yaw(remus):
    plain = max(np.linalg.eigvals(steering_model(remus, 1.5).a).real)
    moving = max(np.linalg.eigvals(steering_model(remus, 1.5, QuadAmplitudes(0.1, 0.2, 0.1, 0.2)).a).real)
    assert plain > 0.5          # Prestero's linear terms alone: directionally unstable
    assert moving < plain - 0.5


def test_open_pole_is_the_models_fastest_and_is_refused_on_an_unstable_only_model(remus):
    model = steering_model(remus, 1.5, REMUS_ARGS["amplitudes"])
    poles = resolve_poles(model, (0.0, -0.3, "open"))
    assert poles[2] == pytest.approx(min(np.linalg.eigvals(model.a).real))
    with pytest.raises(ValueError, match="pole 'fast'"):
        resolve_poles(model, (0.0, "fast", -1.0))


def test_expm_matches_the_closed_form_of_a_rotation():
    m = np.array([[0.0, -2.0], [2.0, 0.0]])
    np.testing.assert_allclose(expm(m), [[math.cos(2), -math.sin(2)], [math.sin(2), math.cos(2)]], atol=1e-12)


def test_gain_margin_is_where_the_sampled_loop_loses_stability():
    nps = load_vehicle("nps_auv")
    d = design_autopilot(nps, 1.5)
    k = linear_gain(d.heading)
    m = loop_margins(d.steering.a, d.steering.b, k, 0.5, nps.actuator_tau_s, 0)
    phi, gamma, _ = sampled_plant(d.steering.a, d.steering.b, 0.5, nps.actuator_tau_s, 0)
    row = np.zeros(phi.shape[0])
    row[:3] = k
    assert spectral_radius(phi, gamma, row, 0.98 * m.gain_margin_high) < 1.0
    assert spectral_radius(phi, gamma, row, 1.02 * m.gain_margin_high) > 1.0
    # a frame of delay costs margin
    late = loop_margins(d.steering.a, d.steering.b, k, 0.5, nps.actuator_tau_s, 1)
    assert late.gain_margin_high < m.gain_margin_high and late.phase_margin_deg < m.phase_margin_deg


def test_remus_design_with_nps_poles_has_poor_margins_and_the_shipped_one_good(remus):
    nps_style = design_autopilot(remus, 1.5)
    m = loop_margins(nps_style.steering.a, nps_style.steering.b, linear_gain(nps_style.heading), 0.5, 0.1, 0)
    shipped = design_autopilot(remus, 1.5, **REMUS_ARGS)
    good = loop_margins(shipped.steering.a, shipped.steering.b, linear_gain(shipped.heading), 0.5, 0.1, 0)
    assert m.phase_margin_deg < 15.0 < 40.0 < good.phase_margin_deg


def test_switching_authority_raises_eta_only_where_the_switching_term_is_weak(remus):
    from hil_sim.design.procedure import SWITCH_AUTHORITY

    nps = design_autopilot(load_vehicle("nps_auv"), 1.5)
    assert (nps.heading.eta, nps.pitch.eta) == (0.48, 0.15)
    d = design_autopilot(remus, 1.5, **REMUS_ARGS)
    assert d.heading.eta == 0.48                      # 0.45 x 0.48 rad already > half of 15 deg
    assert abs(d.pitch.hb_inv) * d.pitch.eta == pytest.approx(SWITCH_AUTHORITY * remus.stern_max_rad)
    assert d.pitch.boundary_layer == pytest.approx(2 * 0.5 * d.pitch.eta)   # phi = eta T / (1 - z): gain unchanged


def test_vehicle_check_reports_the_remus_turn_and_unstable_linear_yaw(remus):
    from hil_sim.commands.vehicle import check

    r = check(remus, 1.5)
    assert r["steady"]["rpm"] == pytest.approx(1457.6, abs=0.1)
    full = r["turns"][1]
    assert 8.0 < full["tactical_diameter_m"] < 16.0 and abs(full["steady_turn_rate_deg_s"]) > 10.0
    assert max(e[0] for e in r["linear_open_loop_eigenvalues"]["steering"]) > 0.5
    assert r["pitch_step"]["pitch_deg"] < -10.0        # positive stern pitches nose down
