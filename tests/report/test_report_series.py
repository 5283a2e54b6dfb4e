"""The series the report draws: recomputed track errors, along-path distance, expected crab, angles,
and where the waypoints come from."""
import json
import math

import numpy as np
import pytest

from hil_sim.report import (
    ReportError, along_path_m, expected_crab_deg, leg_errors, load_run, load_runs, near_deg, planned_along_m,
    unwrap_deg,
)
from report_helpers import PAPER_WAYPOINTS_NED, synthetic_d1_m, synthetic_d2_m


def test_track_errors_recomputed_from_truth_are_the_offsets_the_vehicle_flew(calm_run):
    ab = leg_errors(load_run(calm_run))[0]
    assert ab["name"] == "AB"
    # Until the capture of B the vehicle is still on the synthetic AB leg: d1, d2 are the known offsets.
    np.testing.assert_allclose(ab["d1_m"], synthetic_d1_m(ab["t_leg_s"]), atol=2e-3)
    np.testing.assert_allclose(ab["d2_m"], synthetic_d2_m(ab["t_leg_s"]), atol=2e-3)
    assert ab["settled"][ab["t_leg_s"] >= 60.0].all() and not ab["settled"][ab["t_leg_s"] < 60.0].any()


@pytest.mark.parametrize("leg, expected_deg", [(0, 10.1), (1, -28.9), (2, 10.1)])
def test_expected_crab_in_the_paper_current_matches_the_design_physics(current_run, leg, expected_deg):
    # DESIGN.md: |psi'| = asin(0.7717 sin 70 / 1.5) = 28.9 deg on BC, 10.1 deg on AB and CD.
    assert expected_crab_deg(load_run(current_run))[leg] == pytest.approx(expected_deg, abs=0.05)


def test_no_current_expects_no_crab(calm_run):
    assert expected_crab_deg(load_run(calm_run)) == [0.0, 0.0, 0.0]


def test_planned_along_path_distance_of_the_paper_waypoints():
    np.testing.assert_allclose(planned_along_m(np.array(PAPER_WAYPOINTS_NED)), [0.0, 300.0, 600.0, 900.0])


def test_along_path_distance_grows_within_a_leg_and_breaks_between_legs(calm_run):
    run = load_run(calm_run)
    s = along_path_m(run)
    t = run.truth["t_s"]
    # The start sits 3 m "above" the descending leg AB, and that normal leans forward by the path angle.
    assert s[0] == pytest.approx(3.0 * math.sin(math.atan2(25.0, 300.0)), abs=1e-3)
    starts = [int(np.searchsorted(t, leg.t_start_s)) for leg in run.legs[1:]]
    assert all(math.isnan(s[i]) for i in starts)
    ab = s[: starts[0]]
    assert np.all(np.diff(ab) > 0)  # the synthetic vehicle moves forward along AB at 2 m/s
    assert np.nanmax(s) <= 900.0 + 1.0


@pytest.mark.parametrize("angle_deg, reference_deg, expected_deg", [
    (350.0, 5.0, -10.0),
    (10.0, 355.0, 370.0),
    (90.0, 90.0, 90.0),
    (-179.0, 179.0, 181.0),
])
def test_commands_are_drawn_within_half_a_turn_of_the_heading(angle_deg, reference_deg, expected_deg):
    assert near_deg(math.radians(angle_deg), reference_deg) == pytest.approx(expected_deg)


def test_heading_across_north_is_drawn_without_a_jump():
    heading_rad = np.radians([-10.0, -5.0, 0.0, 5.0]) % (2 * np.pi)  # as logged: 350, 355, 0, 5 deg
    np.testing.assert_allclose(np.diff(unwrap_deg(heading_rad)), [5.0, 5.0, 5.0])


def _edit_metrics(folder, **changes):
    path = folder / "metrics.json"
    metrics = json.loads(path.read_text())
    metrics.update(changes)
    path.write_text(json.dumps(metrics))


def test_waypoints_named_by_the_scenario_in_metrics(calm_run):
    run = load_run(calm_run)
    np.testing.assert_allclose(run.waypoints_ned, PAPER_WAYPOINTS_NED, atol=0.05)
    assert run.waypoint_source == "scenario paper"
    assert run.waypoint_names == ("A", "B", "C", "D")


def test_waypoints_carried_in_metrics_are_used_before_the_scenario(run_copy):
    _edit_metrics(run_copy, scenario="some-scenario-not-on-this-machine", waypoints_ned=PAPER_WAYPOINTS_NED)
    run = load_run(run_copy)
    assert run.waypoint_source.endswith("waypoints_ned")
    np.testing.assert_allclose(run.waypoints_ned, PAPER_WAYPOINTS_NED)


def test_an_unknown_scenario_says_how_to_name_one_and_the_override_works(run_copy):
    _edit_metrics(run_copy, scenario="some-scenario-not-on-this-machine")
    with pytest.raises(ReportError, match="--scenario"):
        load_run(run_copy)
    assert load_run(run_copy, scenario_override="paper").waypoint_source == "scenario paper"


def test_a_scenario_whose_legs_differ_from_the_scored_legs_is_refused(run_copy):
    metrics = json.loads((run_copy / "metrics.json").read_text())
    metrics["legs"][1]["course_deg"] = 45.0
    (run_copy / "metrics.json").write_text(json.dumps(metrics))
    with pytest.raises(ReportError, match=r"leg BC course_deg 45.0 does not match scenario paper \(90.0\)"):
        load_run(run_copy)


def test_two_folders_of_the_same_scenario_get_distinct_labels(calm_run, run_copy):
    labels = [r.label for r in load_runs([calm_run, run_copy])]
    assert len(set(labels)) == 2 and all(label.startswith("paper (") for label in labels)
