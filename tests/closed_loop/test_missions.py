"""Missions beyond the paper's, flown closed-loop with the default guidance (the closing-rate heading law,
pass-by and keyhole turns) and scored from the plant's TRUE state (hil_sim/mission_scores.py): survey lanes end
to end, turns without overshoot."""
import dataclasses
import functools
import math
from pathlib import Path

import pytest

from hil_sim.run_folder import mission_scores
from hil_sim.run_inproc import AutopilotSetup, load_mission, run_inproc
from hil_sim.scenario import KNOT_M_S, load_scenario

MISSIONS = Path(__file__).resolve().parents[2] / "hil_sim" / "missions"
START_OFFSET_M = 30.0


def scenario(mission: str, current_kn: float, toward_deg: float):
    base = dataclasses.replace(load_scenario("paper"), mission_path=MISSIONS / f"{mission}.waypoints")
    a, b = load_mission(base).mission.waypoints[:2]
    course = math.atan2(b.east_m - a.east_m, b.north_m - a.north_m)
    return dataclasses.replace(
        base, start_north_m=a.north_m - START_OFFSET_M * math.sin(course),
        start_east_m=a.east_m + START_OFFSET_M * math.cos(course), start_depth_m=a.depth_m,
        start_heading_rad=course, current_speed_m_s=current_kn * KNOT_M_S,
        current_toward_rad=math.radians(toward_deg), time_limit_s=2500.0)


@functools.cache
def flown(mission: str, current_kn: float, toward_deg: float):
    sc = scenario(mission, current_kn, toward_deg)
    rec = run_inproc(sc, AutopilotSetup())
    return mission_scores(rec, rec.frames.as_dict(), rec.mission_complete)


CASES = [("lawnmower", 0.0, 0.0), ("lawnmower", 1.0, 200.0)]


@pytest.mark.slow
@pytest.mark.parametrize("mission, kn, toward", CASES)
def test_survey_completes_passing_every_waypoint_within_its_acceptance_radius(mission, kn, toward):
    s = flown(mission, kn, toward)
    assert s["complete"] and s["all_passed"]
    assert s["time_ratio"] <= 1.2


@pytest.mark.slow
@pytest.mark.parametrize("mission, kn, toward", CASES)
def test_no_turn_overshoots_the_next_leg_by_more_than_10_m(mission, kn, toward):
    assert flown(mission, kn, toward)["worst_overshoot_m"] <= 10.0


@pytest.mark.slow
@pytest.mark.parametrize("mission, kn, toward", CASES)
def test_survey_lanes_after_a_turn_are_flown_within_1_m_over_80_percent_of_their_length(mission, kn, toward):
    # the first lane starts 30 m off the track (the acquisition, not a turn), and the crossing legs are not lanes
    lanes = [leg for leg in flown(mission, kn, toward)["legs"][1:] if leg["length_m"] >= 200.0]
    assert len(lanes) == 3
    assert min(leg["coverage"] for leg in lanes) >= 0.80


SHARP = [("zigzag", 0.0, 0.0), ("zigzag", 1.0, 110.0)]   # turns of 120, 150, 170 and 90 deg on 250 m legs


@pytest.mark.slow
@pytest.mark.parametrize("mission, kn, toward", SHARP)
def test_sharp_turns_up_to_170_deg_overshoot_the_next_leg_by_at_most_10_m_passing_every_waypoint(mission, kn,
                                                                                                  toward):
    s = flown(mission, kn, toward)
    assert s["complete"] and s["all_passed"]
    assert s["worst_overshoot_m"] <= 10.0


@pytest.mark.slow
def test_the_last_waypoint_is_passed_by_about_the_cross_track_error_not_on_its_sphere():
    s = flown("zigzag", 0.0, 0.0)
    assert s["legs"][-1]["closest_m"] <= 1.0     # captured at its normal plane (the sphere is 10 m)
