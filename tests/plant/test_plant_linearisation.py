"""Numerical linearisation of the full plant at u0 = 1.83 m/s reproduces the reference's linear models.

The reference (Healey & Lienard data, section 5 of the coefficient notes) gives the steering A(v, r), b and
diving A(w, q, theta), b derived with the physical rigid-body signs; the source model's heave sign would
give A_dive[0][1] = -1.133 instead of -0.289, so this also pins the sign choice.
"""
from __future__ import annotations

import numpy as np
import pytest

from hil_sim.plant import Plant
from plant_helpers import nps

U0 = 1.83
STEERING_A = [[-0.2761, -0.6281], [-0.0559, -0.5818]]
STEERING_B = [0.1272, -0.1562]
DIVING_A = [[-0.3674, -0.2889, 0.0076], [0.2993, -0.9901, -0.0655]]
DIVING_B = [-0.1247, -0.2026]


def _jacobian(plant, x0, cmd, rows, cols, h=1e-6):
    out = np.zeros((len(rows), len(cols)))
    for j, i in enumerate(cols):
        xp, xm = list(x0), list(x0)
        xp[i] += h
        xm[i] -= h
        fp = np.array(plant.state_derivative(xp, cmd))
        fm = np.array(plant.state_derivative(xm, cmd))
        out[:, j] = (fp - fm)[rows] / (2 * h)
    return out


@pytest.fixture(scope="module")
def trim():
    veh = nps()
    rpm = veh.rpm_for_speed(U0)
    return Plant(veh), [U0] + [0.0] * 15 + [rpm], [0.0, 0.0, 0.0, 0.0, rpm]


def test_trim_at_the_self_propulsion_point_is_an_equilibrium(trim):
    plant, x0, cmd = trim
    rates = plant.state_derivative(x0, cmd)
    assert max(abs(r) for i, r in enumerate(rates) if i != 6) < 1e-12     # all but north_dot = u0
    assert rates[6] == pytest.approx(U0)


def test_steering_linearisation_matches_the_reference_model(trim):
    plant, x0, cmd = trim
    a = _jacobian(plant, x0, cmd, rows=[1, 5], cols=[1, 5])
    b = _jacobian(plant, x0, cmd, rows=[1, 5], cols=[12])[:, 0]
    # the full model keeps sway-roll coupling through the mass matrix, so allow 2 %
    assert a == pytest.approx(np.array(STEERING_A), rel=0.02)
    assert b == pytest.approx(np.array(STEERING_B), rel=0.02)


def test_diving_linearisation_matches_the_reference_model(trim):
    plant, x0, cmd = trim
    a = _jacobian(plant, x0, cmd, rows=[2, 4], cols=[2, 4, 10])
    b = _jacobian(plant, x0, cmd, rows=[2, 4], cols=[13])[:, 0]
    assert a == pytest.approx(np.array(DIVING_A), rel=0.005, abs=1e-4)
    assert b == pytest.approx(np.array(DIVING_B), rel=0.005)
