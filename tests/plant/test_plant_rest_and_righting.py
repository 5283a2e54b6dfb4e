"""Hydrostatics: neutral at rest stays at rest; released from 10 deg of roll or pitch it rights itself."""
from __future__ import annotations

import math

import pytest

from hil_sim.plant import Plant
from plant_helpers import nps, run


def test_neutrally_buoyant_vehicle_at_rest_with_zero_inputs_stays_exactly_at_rest():
    plant = Plant(nps())
    plant.reset(north_m=5.0, east_m=-3.0, depth_m=20.0, heading_rad=1.0, u_m_s=0.0)
    start = plant.state_vector()
    run(plant, 60.0)
    assert plant.state_vector() == start


def _amplitudes(snaps, attr):
    return [abs(getattr(s, attr)) for s in snaps]


RELEASES = [
    # (case, reset keyword, speed m/s, seconds to watch, largest angle allowed at the end, deg)
    ("roll at cruise", "roll_rad", 1.5, 30.0, 0.05),
    ("pitch at cruise", "pitch_rad", 1.5, 60.0, 0.5),
    ("pitch at rest", "pitch_rad", 0.0, 240.0, 3.0),
    ("roll at rest", "roll_rad", 0.0, 240.0, 0.1),
]


@pytest.mark.slow
@pytest.mark.parametrize("case, key, speed, seconds, final_max_deg", RELEASES, ids=[r[0] for r in RELEASES])
def test_released_from_ten_degrees_it_rights_itself_and_the_motion_decays(case, key, speed, seconds, final_max_deg):
    plant = Plant(nps())
    plant.reset(u_m_s=speed, **{key: math.radians(10.0)})
    attr = key
    snaps = run(plant, seconds, every_s=0.5)
    angles = [math.degrees(getattr(s, attr)) for s in snaps]
    # it swings back through (or to) upright: the restoring moment acts
    assert min(angles) < 1.0
    # the envelope shrinks: the last quarter's largest excursion is well below the first quarter's
    quarter = len(angles) // 4
    assert max(abs(a) for a in angles[-quarter:]) < 0.5 * max(abs(a) for a in angles[:quarter])
    assert abs(angles[-1]) < final_max_deg
    assert max(abs(a) for a in angles) <= 10.0 + 1e-9


def test_righting_moment_has_the_metacentric_size_for_small_angles():
    # With W = B the only roll moment at rest is -zG W sin(phi): p_dot = Minv[3][3] * that (initially).
    veh = nps()
    plant = Plant(veh)
    phi = math.radians(10.0)
    x = [0.0] * 17
    x[9] = phi
    rates = plant.state_derivative(x, [0.0] * 5)
    expected = float(veh.mass_matrix_inv[3, 3]) * (-veh.cg_m[2] * veh.weight_n * math.sin(phi))
    assert rates[3] == pytest.approx(expected, rel=1e-12)
