"""The design procedure: poles land where placed, h is the zero pole's left eigenvector, sigma_dot = -eta f."""
import numpy as np
import pytest

from hil_sim.design.procedure import DEFAULT_HEADING_POLES, DEFAULT_PITCH_POLES, design_autopilot
from hil_sim.design.sliding_surface import (boundary_layer_for_sampling, design_sliding_mode,
                                            place_poles_single_input)
from hil_sim.vehicle import load_vehicle


@pytest.fixture(scope="module")
def design():
    return design_autopilot(load_vehicle("nps_auv"), 1.5)


@pytest.mark.parametrize("which, poles", [("heading", DEFAULT_HEADING_POLES), ("pitch", DEFAULT_PITCH_POLES)])
def test_closed_loop_poles_are_where_they_were_placed(design, which, poles):
    model = design.steering if which == "heading" else design.diving
    law = getattr(design, which)
    eig = np.sort(np.linalg.eigvals(model.a - np.outer(model.b, law.k)).real)
    np.testing.assert_allclose(eig, np.sort(poles), atol=1e-6)


@pytest.mark.parametrize("which", ["heading", "pitch"])
def test_surface_is_invariant_under_the_linear_feedback(design, which):
    model = design.steering if which == "heading" else design.diving
    law = getattr(design, which)
    residual = law.h @ (model.a - np.outer(model.b, law.k))
    assert np.max(np.abs(residual)) < 1e-9
    assert law.h[-1] == pytest.approx(1.0), "normalised like the paper: the rate coefficient is 1"
    assert law.hb_inv * (law.h @ model.b) == pytest.approx(1.0)


def test_switching_term_drives_sigma_at_rate_eta(design):
    """sigma_dot = h^T(A x + b u) with u = -k^T x - hb_inv eta sign(sigma) equals -eta sign(sigma)."""
    model, law = design.steering, design.heading
    rng = np.random.default_rng(1)
    for _ in range(20):
        x = rng.normal(size=3)
        sigma = law.h @ x
        u = -law.k @ x - law.hb_inv * law.eta * np.sign(sigma)
        sigma_dot = law.h @ (model.a @ x + model.b * u)
        assert sigma_dot == pytest.approx(-law.eta * np.sign(sigma), abs=1e-9)


def test_heading_law_turns_the_rudder_against_a_heading_error(design):
    """Heading to starboard of the command (psi_err > 0): the law must command a turn to port, which on
    this vehicle is positive rudder (positive rudder gives a negative yaw moment)."""
    law = design.heading
    x = np.array([0.2, 0.0, 0.0])
    sigma = law.h @ x
    u = -law.k @ x - law.hb_inv * law.eta * np.sign(sigma)
    assert u > 0


def test_pitch_law_pitches_down_when_nose_above_command(design):
    """theta above theta_com: positive stern plane (nose-down moment) is the answer."""
    law = design.pitch
    x = np.array([0.0, 0.1, 0.0, 0.0])
    sigma = law.h @ x
    u = -law.k @ x - law.hb_inv * law.eta * np.sign(sigma)
    assert u > 0


def test_uncontrollable_model_is_refused():
    a = np.diag([-1.0, -2.0])
    b = np.array([1.0, 0.0])
    with pytest.raises(ValueError, match="not controllable"):
        place_poles_single_input(a, b, (0.0, -1.0))


def test_a_design_without_a_zero_pole_is_refused(design):
    with pytest.raises(ValueError, match="zero"):
        design_sliding_mode(design.steering, (-0.1, -0.4, -0.5), 0.5, 0.5)


@pytest.mark.parametrize("eta, period, z, phi", [(0.48, 0.5, 0.5, 0.48), (0.15, 0.5, 0.0, 0.075), (1.0, 0.1, 0.8, 0.5)])
def test_boundary_layer_sets_the_sampled_pole(eta, period, z, phi):
    width = boundary_layer_for_sampling(eta, period, z)
    assert width == pytest.approx(phi)
    assert 1.0 - eta * period / width == pytest.approx(z)
