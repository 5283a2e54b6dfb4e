"""The bench scores a pass-by mission's last waypoint where the vehicle crosses its plane (it is flown to), not
where it first touches the acceptance sphere, so the miss distance is the closest approach."""
from __future__ import annotations

import math

import numpy as np

from hil_sim.metrics import score_tracking

WAYPOINTS_NED = ((0.0, 0.0, 5.0), (200.0, 0.0, 5.0), (200.0, 200.0, 5.0))


def _truth(east_offset_at_end_m: float) -> dict:
    """Straight along AB, then along BC ending 20 m past C, `east_offset_at_end_m` north of BC's line."""
    north = np.concatenate([np.linspace(0.0, 200.0, 201), np.full(221, 200.0 + east_offset_at_end_m)])
    east = np.concatenate([np.zeros(201), np.linspace(0.0, 220.0, 221)])
    n = len(north)
    return {"t_s": np.arange(n, dtype=float), "north_m": north, "east_m": east, "depth_m": np.full(n, 5.0),
            "heading_rad": np.zeros(n), "pitch_rad": np.zeros(n)}


def _score(offset_m: float) -> dict:
    return score_tracking(_truth(offset_m), WAYPOINTS_NED, ["A", "B", "C"], capture_radius_m=50.0,
                          radii_m=[20.0, 10.0], plane_offsets_m=[10.0, 0.0])


def test_the_last_waypoint_miss_is_the_closest_approach_before_its_plane():
    last = _score(0.5)["waypoints"][-1]
    assert last["reached"] and abs(last["miss_distance_m"] - 0.5) < 1e-9


def test_the_last_waypoint_passed_outside_its_radius_is_a_miss():
    last = _score(12.0)["waypoints"][-1]
    assert not last["reached"] and abs(last["miss_distance_m"] - 12.0) < 1e-9


def test_a_mission_without_radii_keeps_the_sphere_capture():
    tracking = score_tracking(_truth(0.5), WAYPOINTS_NED, ["A", "B", "C"], capture_radius_m=10.0)
    last = tracking["waypoints"][-1]
    assert last["reached"] and 8.0 < last["miss_distance_m"] <= 10.0      # at the sphere edge, 1 m samples


def test_a_run_that_ends_just_short_of_the_last_plane_is_scored_on_its_closest_approach():
    truth = {k: v[:-21] for k, v in _truth(0.5).items()}          # stops 1 m short of C's plane
    last = score_tracking(truth, WAYPOINTS_NED, ["A", "B", "C"], capture_radius_m=50.0, radii_m=[20.0, 10.0],
                          plane_offsets_m=[10.0, 0.0])["waypoints"][-1]
    assert last["reached"] and abs(last["miss_distance_m"] - math.hypot(1.0, 0.5)) < 1e-9


def test_each_waypoint_says_how_it_was_taken():
    sphere_first = _score(0.5)["waypoints"]
    assert [w.get("captured_by") for w in sphere_first[1:]] == ["sphere", "flown to"]
    plane_first = score_tracking(_truth(0.5), WAYPOINTS_NED, ["A", "B", "C"], capture_radius_m=50.0,
                                 radii_m=[5.0, 10.0], plane_offsets_m=[10.0, 0.0])["waypoints"]
    assert [w.get("captured_by") for w in plane_first[1:]] == ["plane", "flown to"]
    assert abs(plane_first[1]["miss_distance_m"] - 10.0) < 1e-9        # the closest approach before its plane


def test_a_missed_waypoint_has_no_capture_mode():
    assert _score(12.0)["waypoints"][-1]["captured_by"] is None
