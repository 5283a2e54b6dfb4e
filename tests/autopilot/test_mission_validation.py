"""Missions that cannot be flown are refused with a MissionError naming the item."""
import math

import pytest

from autopilot.mission import MAX_WAYPOINTS, Mission, MissionError, Waypoint

REF = [(0.0, 0.0, 5.0), (300.0, 0.0, 30.0), (300.0, 300.0, 40.0), (600.0, 300.0, 40.0)]


def test_reference_mission_is_accepted_with_three_legs():
    m = Mission.from_points(REF)
    assert m.leg_count == 3
    assert m.leg(1) == (Waypoint(300.0, 0.0, 30.0), Waypoint(300.0, 300.0, 40.0))


@pytest.mark.parametrize("points, message", [
    ([], "at least 2 waypoints"),
    ([(0, 0, 5)], "at least 2 waypoints"),
    ([(0, 0, 5), (0, 0, 5)], "leg 0 .*length 0.000 m"),
    ([(0, 0, 5), (100, 0, 5), (100.5, 0.3, 5)], "leg 1 \\(waypoint 1 -> 2\\)"),
    ([(0, 0, 5), (0.5, 0, 40)], "leg 0 .*horizontal length"),
    ([(0, 0, 5), (10, 0, 60)], "leg 0 .*path angle 79.7 deg"),
    ([(0, 0, 5), (math.nan, 0, 5)], "waypoint 1: north_m is not a finite"),
    ([(0, 0, 5), (10, math.inf, 5)], "waypoint 1: east_m is not a finite"),
    ([(0, 0, 5), (10, 0, -3)], "waypoint 1: depth_m = -3"),
    ([(0, 0, 5), (20000, 0, 5)], "waypoint 1: north_m = 20000.0 m is beyond"),
    ([(0, 0, 5), (10, 0)], "waypoint 1: expected \\(north_m, east_m, depth_m\\)"),
    ([(0, 0, 5), (10, "x", 5)], "waypoint 1: east_m must be a number"),
    ([(0, 0, 5), (10, True, 5)], "waypoint 1: east_m must be a number"),
])
def test_unflyable_missions_are_refused_naming_the_item(points, message):
    with pytest.raises(MissionError, match=message):
        Mission.from_points(points)


def test_more_waypoints_than_the_limit_are_refused():
    points = [(10.0 * i, 0.0, 5.0) for i in range(MAX_WAYPOINTS + 1)]
    with pytest.raises(MissionError, match=f"more than the limit of {MAX_WAYPOINTS}"):
        Mission.from_points(points)
    assert Mission.from_points(points[:MAX_WAYPOINTS]).leg_count == MAX_WAYPOINTS - 1


def test_mission_error_is_a_value_error():
    assert issubclass(MissionError, ValueError)


def test_direct_construction_is_validated_too():
    with pytest.raises(MissionError):
        Mission(waypoints=(Waypoint(0.0, 0.0, 5.0),))
