"""Mission items (NAV_WAYPOINT param2 / hold, NAV_LOITER_TIME, DO_CHANGE_SPEED) in the mission file, the leg
speeds they give, and the feasibility findings at upload and start."""
import pytest

from autopilot.frame import MissionNotFlyable, build_frame_config, mission_warnings
from autopilot.geo import make_origin
from autopilot.mission import Mission, MissionError, Waypoint
from autopilot.mission_checks import REFUSE, WARN, mission_findings
from autopilot.mission_file import format_qgc_wpl, parse_qgc_wpl
from autopilot.params import ParamSet

HOME = "0\t1\t0\t16\t0\t0\t0\t0\t36.8\t-121.9\t0\t1"


def row(i, cmd, p1=0.0, p2=0.0, lat=36.8, lon=-121.9, alt=-10.0, frame=3):
    return f"{i}\t0\t{frame}\t{cmd}\t{p1}\t{p2}\t0\t0\t{lat}\t{lon}\t{alt}\t1"


def parse(*rows):
    return parse_qgc_wpl("\n".join(["QGC WPL 110", HOME, *rows]) + "\n").mission


def test_param2_is_the_waypoints_acceptance_radius_and_p1_its_hold_time():
    m = parse(row(1, 16), row(2, 16, p1=30.0, p2=12.5, lat=36.803), row(3, 16, lat=36.806))
    assert [wp.accept_radius_m for wp in m.waypoints] == [0.0, 12.5, 0.0]
    assert m.waypoints[1].loiter_s == 30.0


def test_nav_loiter_time_is_a_waypoint_with_its_time():
    m = parse(row(1, 16), row(2, 19, p1=120.0, lat=36.803), row(3, 16, lat=36.806))
    assert m.waypoints[1].loiter_s == 120.0 and len(m.waypoints) == 3


def test_do_change_speed_sets_the_speed_from_the_preceding_waypoint_on():
    m = parse(row(1, 16), row(2, 16, lat=36.803), row(3, 178, p1=1.0, p2=1.0, lat=0, lon=0, alt=0),
              row(4, 16, lat=36.806), row(5, 16, lat=36.809))
    assert m.leg_speeds_m_s(1.5) == (1.5, 1.0, 1.0)


def test_do_change_speed_before_the_first_waypoint_applies_from_the_start_and_minus_one_changes_nothing():
    m = parse(row(1, 178, p2=1.2, lat=0, lon=0, alt=0), row(2, 16), row(3, 178, p2=-1.0), row(4, 16, lat=36.803))
    assert m.leg_speeds_m_s(1.5) == (1.2,)


@pytest.mark.parametrize("bad, match", [
    (row(2, 16, p2=-3.0, lat=36.803), "line 4: param2 \\(acceptance radius\\)"),
    (row(2, 19, p1=float("nan"), lat=36.803), "line 4: param1 \\(loiter time\\)"),
    (row(2, 178, p2=9.0), "line 4: DO_CHANGE_SPEED param2"),
    (row(2, 20, lat=36.803), "line 4: command 20 not supported"),
])
def test_bad_items_are_refused_naming_the_line(bad, match):
    with pytest.raises(MissionError, match=match):
        parse(row(1, 16), bad, row(3, 16, lat=36.806))


def test_format_and_parse_round_trip_keeps_radius_speed_and_loiter():
    m = Mission(waypoints=(Waypoint(0.0, 0.0, 5.0, speed_m_s=1.2), Waypoint(300.0, 0.0, 10.0, accept_radius_m=8.0),
                           Waypoint(300.0, 300.0, 10.0, loiter_s=60.0), Waypoint(600.0, 300.0, 10.0)))
    home = make_origin(36.8, -121.9, 0.0)
    back = parse_qgc_wpl(format_qgc_wpl(m, home)).mission
    for a, b in zip(m.waypoints, back.waypoints):
        assert (a.accept_radius_m, a.speed_m_s, a.loiter_s) == (b.accept_radius_m, b.speed_m_s, b.loiter_s)
        assert abs(a.north_m - b.north_m) < 1e-3 and abs(a.east_m - b.east_m) < 1e-3


PAPER = [(0.0, 0.0, 5.0), (300.0, 0.0, 30.0), (300.0, 300.0, 40.0), (600.0, 300.0, 40.0)]


def test_the_reference_mission_has_no_findings():
    assert mission_findings(Mission.from_points(PAPER), ParamSet.default()) == ()


def test_a_waypoint_beyond_max_depth_is_refused_at_configuration_naming_it():
    m = Mission.from_points(PAPER)
    params = ParamSet.default().with_value("MAX_DEPTH", 35.0)
    found = mission_findings(m, params)
    assert [(f.severity, f.waypoint) for f in found if f.severity == REFUSE] == [(REFUSE, 2), (REFUSE, 3)]
    with pytest.raises(MissionNotFlyable, match="waypoint 2: depth 40.0 m is beyond MAX_DEPTH 35 m"):
        build_frame_config(m, params, "nps_auv_u1p5")


def test_a_speed_above_the_reachable_is_clamped_with_a_warning_naming_the_reachable_speed():
    m = Mission(waypoints=(Waypoint(0.0, 0.0, 5.0, speed_m_s=2.2), Waypoint(300.0, 0.0, 10.0)))
    texts = mission_warnings(m, ParamSet.default())
    assert any("speed 2.20 m/s" in t and "flown at 1.80 m/s" in t for t in texts)
    cfg = build_frame_config(m, ParamSet.default(), "nps_auv_u1p5")
    assert cfg.leg_u_m_s == (1.8,) and cfg.speed_findings == ((0, 2.2, 1.8),)


def test_a_sharp_turn_on_short_legs_warns_of_its_overshoot_or_of_its_keyhole():
    m = Mission.from_points([(0.0, 0.0, 5.0), (120.0, 0.0, 5.0), (0.0, 15.0, 5.0)])   # about 173 deg
    found = mission_findings(m, ParamSet.default().with_value("WP_KH_OS_M", 1000.0))   # keyholes off
    assert any(f.severity == WARN and f.waypoint == 1 and "past the next leg" in f.text for f in found)
    found = mission_findings(m, ParamSet.default())
    assert any(f.severity == WARN and f.waypoint == 1 and "flown as a keyhole" in f.text for f in found)
    assert not any("past the next leg" in f.text for f in found)


def test_a_radius_the_turn_cannot_keep_is_warned():
    m = Mission(waypoints=(Waypoint(0.0, 0.0, 5.0), Waypoint(300.0, 0.0, 5.0, accept_radius_m=2.0),
                           Waypoint(300.0, 300.0, 5.0)))
    found = mission_findings(m, ParamSet.default())
    assert any("outside its acceptance radius 2 m" in f.text for f in found)
