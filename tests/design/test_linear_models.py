"""The analytic linear models reproduce the published linearisation of the NPS AUV data (at 1.83 m/s)."""
import numpy as np
import pytest

from hil_sim.design.linear_models import diving_model, steering_model
from hil_sim.vehicle import load_vehicle

# Linearised steering and diving models of the NPS AUV at u0 = 1.83 m/s (6 ft/s), rho = 1025,
# as derived from the coefficient set (reference data carried in the vehicle file's source notes).
STEERING_A_VR = [[-0.2761, -0.6281], [-0.0559, -0.5818]]
STEERING_B_VR = [0.1272, -0.1562]
DIVING_A_WQ_THETA = [[-0.3674, -0.2889, 0.0076], [0.2993, -0.9901, -0.0655]]
DIVING_B_WQ = [-0.1247, -0.2026]


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle("nps_auv")


def test_steering_model_matches_published_linearisation(vehicle):
    model = steering_model(vehicle, 1.83)
    np.testing.assert_allclose(model.a[1:, 1:], STEERING_A_VR, atol=6e-4)
    np.testing.assert_allclose(model.b[1:], STEERING_B_VR, atol=6e-4)
    assert model.a[0].tolist() == [0.0, 0.0, 1.0], "psi_dot = r"


def test_diving_model_matches_published_linearisation(vehicle):
    model = diving_model(vehicle, 1.83)
    # published order is (w, q, theta); ours is (theta_I, theta, w, q)
    ours = model.a[2:, [2, 3, 1]]
    np.testing.assert_allclose(ours, DIVING_A_WQ_THETA, atol=6e-4)
    np.testing.assert_allclose(model.b[2:], DIVING_B_WQ, atol=6e-4)
    assert model.a[0, 1] == 1.0 and model.a[1, 3] == 1.0, "theta_I_dot = theta, theta_dot = q"


def test_entries_scale_with_speed_and_control_with_speed_squared(vehicle):
    slow, fast = steering_model(vehicle, 1.0), steering_model(vehicle, 2.0)
    np.testing.assert_allclose(fast.a[1:, 1:], 2.0 * slow.a[1:, 1:], rtol=1e-12)
    np.testing.assert_allclose(fast.b, 4.0 * slow.b, rtol=1e-12)
    d_slow, d_fast = diving_model(vehicle, 1.0), diving_model(vehicle, 2.0)
    # the hydrostatic column (theta) does not scale with speed
    np.testing.assert_allclose(d_fast.a[2:, 1], d_slow.a[2:, 1], rtol=1e-12)
    np.testing.assert_allclose(d_fast.a[2:, 2:], 2.0 * d_slow.a[2:, 2:], rtol=1e-12)
