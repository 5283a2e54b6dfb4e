"""Case generation: the factor product, stable hashed ids and seeds, start states, time limits, model error."""
from __future__ import annotations

import math

import numpy as np

from hil_sim.campaign.cases import derived_start, expand, time_limit_s
from hil_sim.campaign.model_error import error_factors, perturb_vehicle, perturbed_names
from hil_sim.campaign.spec import load_spec
from hil_sim.scenario import load_scenario
from hil_sim.vehicle import load_vehicle

SPEC = """
name = "t"
scenario = "paper"
[factors]
current_kn = [0.0, 1.0]
current_toward_deg = [0, 90, 180]
cruise_m_s = [1.2, 1.5]
model_error_pct = [10]
draws = 2
seed = 7
"""


def _cases(write_spec, body=SPEC):
    return expand(load_spec(write_spec(body)))


def test_the_product_flies_zero_current_once_per_combination(write_spec):
    cases = _cases(write_spec)
    # (1 zero-current direction + 3 directions at 1 kn) x 2 speeds x 2 draws
    assert len(cases) == (1 + 3) * 2 * 2
    assert {c.current_toward_deg for c in cases if c.current_kn == 0.0} == {0.0}
    assert len({c.case for c in cases}) == len(cases) and len({c.seed for c in cases}) == len(cases)


def test_expansion_is_deterministic(write_spec):
    assert _cases(write_spec) == _cases(write_spec)


def test_adding_a_factor_value_leaves_the_other_cases_unchanged(write_spec):
    before = {c.case: c for c in _cases(write_spec)}
    after = {c.case: c for c in _cases(write_spec, SPEC.replace("[1.2, 1.5]", "[1.2, 1.5, 1.8]"))}
    assert set(before) < set(after)
    for case_id, case in before.items():
        assert after[case_id].seed == case.seed
        assert after[case_id].cruise_m_s == case.cruise_m_s


def test_another_spec_seed_changes_every_case(write_spec):
    a = {c.case for c in _cases(write_spec)}
    b = {c.case for c in _cases(write_spec, SPEC.replace("seed = 7", "seed = 8"))}
    assert not a & b


def test_the_derived_start_of_the_paper_mission_is_the_paper_start():
    paper = load_scenario("paper")
    waypoints = [(0.0, 0.0, 5.0), (300.0, 0.0, 30.0)]
    north, east, depth, heading_deg = derived_start(waypoints, 30.0, paper.start_depth_m)
    assert (north, east, depth, heading_deg) == (paper.start_north_m, paper.start_east_m, paper.start_depth_m, 0.0)


def test_derived_start_is_right_of_the_first_leg_heading_along_it():
    north, east, _, heading = derived_start([(0.0, 0.0, 5.0), (0.0, 100.0, 5.0)], 10.0, 1.0)   # leg toward east
    assert math.isclose(north, -10.0) and abs(east) < 1e-12 and math.isclose(heading, 90.0)


def test_time_limit_scales_with_length_and_speed_against_the_current():
    line = [(0.0, 0.0, 0.0), (1500.0, 0.0, 0.0)]
    assert time_limit_s(line, (0.0, 0.0, 0.0), 1.0, 0.0) == 2250.0
    assert time_limit_s(line, (0.0, 0.0, 0.0), 1.0, 0.3) == math.ceil(1.5 * 1500 / 0.7)
    assert time_limit_s(line, (0.0, 0.0, 0.0), 1.0, 5.0) == 4500.0          # floor: half the cruise speed
    assert time_limit_s([(0.0, 0.0, 0.0), (10.0, 0.0, 0.0)], (0.0, 0.0, 0.0), 1.5, 0.0) == 120.0


def test_a_spec_time_limit_applies_to_every_case(write_spec):
    cases = _cases(write_spec)
    assert len({c.time_limit_s for c in cases}) > 1
    fixed = _cases(write_spec, SPEC.replace('scenario = "paper"', 'scenario = "paper"\ntime_limit_s = 50'))
    assert {c.time_limit_s for c in fixed} == {50.0}


def test_other_missions_start_at_their_first_waypoint_at_cruise_speed(write_spec):
    cases = _cases(write_spec, 'name = "t"\nscenario = "paper"\nmissions = ["short.waypoints"]\n'
                               '[factors]\ncruise_m_s = [1.1]\nstart_offset_m = [-20]\n')
    (case,) = cases
    assert math.isclose(case.start_east_m, -20.0) and abs(case.start_north_m) < 1e-9
    assert case.start_u_m_s == 1.1 and abs(case.start_heading_deg) < 1e-6


def test_model_error_factors_are_uniform_within_the_band_and_seeded():
    a = error_factors(20.0, 123)
    assert a == error_factors(20.0, 123) and a != error_factors(20.0, 124)
    values = np.array(list(a.values()))
    assert np.all((values >= 0.8) & (values <= 1.2)) and values.std() > 0.05
    assert not any(name.endswith("dot") for name in a)
    assert set(error_factors(0.0, 5).values()) == {1.0}


def test_model_error_keeps_the_mass_matrix_and_scales_every_derivative():
    vehicle = load_vehicle("nps_auv")
    perturbed = perturb_vehicle(vehicle, 20.0, 99)
    factors = error_factors(20.0, 99)
    np.testing.assert_array_equal(perturbed.mass_matrix, vehicle.mass_matrix)
    for name, value in vehicle.coeff.items():
        expected = value * factors[name] if name in perturbed_names() else value
        assert perturbed.coeff[name] == expected
    assert perturbed.coeff["Nr"] != vehicle.coeff["Nr"] and perturbed.coeff["Nrdot"] == vehicle.coeff["Nrdot"]
