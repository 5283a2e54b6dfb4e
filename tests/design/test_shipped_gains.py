"""The firmware's shipped gains are what the design tool produces; the tool's models match the full plant."""
import numpy as np
import pytest

from autopilot.gains import load_gains
from hil_sim.design.gains_file import render_gains_toml
from hil_sim.design.numerical import linearisation_mismatch
from hil_sim.design.procedure import design_autopilot
from hil_sim.vehicle import load_vehicle


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle("nps_auv")


def test_shipped_gains_file_is_regenerated_exactly_by_the_design_tool(vehicle, tmp_path):
    shipped = load_gains("nps_auv_u1p5")
    design = design_autopilot(vehicle, shipped.meta.u0_m_s)
    fresh_path = tmp_path / "fresh.toml"
    fresh_path.write_text(render_gains_toml("nps_auv", shipped.meta.u0_m_s, design.heading, design.pitch, "test"))
    fresh = load_gains(fresh_path)
    for plane in ("heading", "pitch"):
        a, b = getattr(shipped, plane), getattr(fresh, plane)
        np.testing.assert_allclose(a.h, b.h, rtol=1e-9)
        np.testing.assert_allclose(a.k, b.k, rtol=1e-9, atol=1e-12)
        assert a.hb_inv == pytest.approx(b.hb_inv, rel=1e-9)
        assert a.eta == b.eta and a.boundary_layer == pytest.approx(b.boundary_layer)
        assert tuple(a.poles) == tuple(b.poles)


def test_analytic_models_agree_with_the_numerical_linearisation_of_the_full_plant(vehicle):
    design = design_autopilot(vehicle, 1.5)
    mismatch = linearisation_mismatch(vehicle, design)
    # entries of A are O(0.1-1) 1/s and of b O(0.1) 1/s^2 per rad: agreement to a few thousandths
    assert mismatch["steering_A"] < 5e-3
    assert mismatch["steering_b"] < 1e-3
    assert mismatch["diving_A"] < 1e-3
    assert mismatch["diving_b"] < 2e-4


def test_papers_heading_constants_come_out_of_the_procedure_near_2_2_m_s(vehicle):
    """Bian & Wang's heading law (h = [0.5847, 0.0297, 1], k = [0, 0.312, 0.781], 4.22) has the structure of this
    design on this vehicle at about 2.2 m/s with poles (0, -0.46, -0.46): close, not equal (paper-notes.md)."""
    design = design_autopilot(vehicle, 2.2, heading_poles=(0.0, -0.46, -0.46))
    h, k = design.heading.h, design.heading.k
    assert h[0] == pytest.approx(0.5847, rel=0.1)
    assert abs(h[1] - 0.0297) < 0.03
    assert k[1] == pytest.approx(0.312, rel=0.1)
    assert k[2] == pytest.approx(0.781, rel=0.1)
    assert -design.heading.hb_inv == pytest.approx(4.22, rel=0.1)
