"""The reference missions flown closed-loop in process against the full plant, scored from truth."""
import math

import numpy as np
import pytest

from autopilot.params import PAPER_LAW_PARAMS

pytestmark = pytest.mark.slow

SCENARIOS = ("paper", "paper-current")
TRACK_RMS_BAR_M = 0.5
# Physics of the crab on BC: asin(0.7717 * sin 70deg / 1.5) (DESIGN.md)
BC_CRAB_DEG = math.degrees(math.asin(0.7717 * math.sin(math.radians(70.0)) / 1.5))


def _legs(metrics):
    return {leg["name"]: leg for leg in metrics["legs"]}


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_every_waypoint_is_captured(fly, scenario):
    _, m = fly(scenario)
    assert m["all_reached"], m["waypoints"]
    assert [w["name"] for w in m["waypoints"] if w["reached"]] == ["A", "B", "C", "D"]
    assert m["mission_complete_reported"]
    assert m["sim_time_s"] < 900.0


@pytest.mark.parametrize("scenario, leg", [("paper", "AB"), ("paper", "BC"), ("paper", "CD"),
                                           ("paper-current", "AB"), ("paper-current", "BC"),
                                           ("paper-current", "CD")])
def test_settled_cross_track_rms_is_within_the_bar(fly, scenario, leg):
    _, m = fly(scenario)
    assert _legs(m)[leg]["settled_xtrack_rms_m"] <= TRACK_RMS_BAR_M


def test_the_current_observer_is_what_brings_bc_within_the_bar(fly):
    # the paper's law alone (the integral learns the crab after each leg switch) overshoots BC after the
    # 129 deg turn and is still returning when the settled window opens; the observer's crab angle is there
    # from the first frame of the leg
    record, m = fly("paper-current")
    _, m_paper_law = fly("paper-current", overrides=tuple(PAPER_LAW_PARAMS.items()))
    assert _legs(m_paper_law)["BC"]["settled_xtrack_rms_m"] > 2 * TRACK_RMS_BAR_M
    assert _legs(m)["BC"]["settled_xtrack_rms_m"] <= TRACK_RMS_BAR_M
    toward = math.radians(20.0)
    speed_m_s = 1.5 * 0.514444
    estimate = (record.frames.column("current_n_m_s")[-1], record.frames.column("current_e_m_s")[-1])
    assert estimate == pytest.approx((speed_m_s * math.cos(toward), speed_m_s * math.sin(toward)), abs=0.02)


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_settled_vertical_rms_is_within_the_bar_on_every_leg(fly, scenario):
    _, m = fly(scenario)
    for leg in m["legs"]:
        assert leg["settled_vtrack_rms_m"] <= TRACK_RMS_BAR_M, leg["name"]


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_heading_correction_never_exceeds_45_degrees(fly, scenario):
    record, m = fly(scenario)
    psi_corr = np.degrees(np.abs(record.frames.column("psi_corr_rad")))
    assert psi_corr.max() <= 45.0 + 1e-9
    assert psi_corr.max() > 40.0, "the start 30 m off the track must drive the proportional mode to its limit"


def test_crab_on_bc_matches_the_current_physics_and_is_the_largest(fly):
    _, m = fly("paper-current")
    legs = _legs(m)
    bc = legs["BC"]["mean_heading_correction_deg"]
    # sign: the current pushes the vehicle left of BC (north), so it heads right of the course: psi' < 0
    assert bc < 0
    assert abs(abs(bc) - BC_CRAB_DEG) <= 3.0
    assert abs(bc) > abs(legs["AB"]["mean_heading_correction_deg"])
    assert abs(bc) > abs(legs["CD"]["mean_heading_correction_deg"])


def test_without_current_there_is_no_crab(fly):
    _, m = fly("paper")
    for leg in m["legs"]:
        assert abs(leg["mean_heading_correction_deg"]) < 1.0, leg["name"]


def test_pitch_correction_on_the_depth_keeping_leg_is_near_zero(fly):
    _, m = fly("paper-current")
    assert abs(_legs(m)["CD"]["mean_pitch_correction_deg"]) <= 1.0


def test_fixed_point_run_captures_every_waypoint_and_tracks_the_float_run(fly):
    rec_float, _ = fly("paper-current")
    rec_fixed, m_fixed = fly("paper-current", arith="fixed")
    assert m_fixed["all_reached"]
    n = min(len(rec_float.truth), len(rec_fixed.truth))
    diff = np.column_stack([rec_fixed.truth.column(c)[:n] - rec_float.truth.column(c)[:n]
                            for c in ("north_m", "east_m", "depth_m")])
    rms = float(np.sqrt(np.mean(np.sum(diff**2, axis=1))))
    assert rms <= 0.1


def test_boundary_layer_chatters_far_less_than_the_papers_sign_function(fly):
    _, m_sat = fly("paper-current")
    _, m_sign = fly("paper-current", overrides=(("SMC_FUNC", 0),))
    assert m_sign["rudder_reversals_per_min"] > 3 * m_sat["rudder_reversals_per_min"]
    assert m_sign["stern_reversals_per_min"] > 10 * m_sat["stern_reversals_per_min"]
