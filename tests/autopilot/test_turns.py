"""Turn anticipation (wheel-over) and per-waypoint acceptance: the plan at configuration, the pass-by capture per
frame in float and Q16.16, and the current's shift of the wheel-over point."""
import math

import pytest

from autopilot.arith import get_arith
from autopilot.frame import build_frame_config, frame_step, initial_frame_state, mission_turn_plans
from autopilot.mission import Mission, Waypoint
from autopilot.params import ParamSet
from autopilot.records import NavInput
from autopilot.track_geometry import leg_geometry, track_errors
from autopilot.waypoints import (initial_sequencer_state, make_leg_switches, make_sequencer_params, plan_turns,
                                 sequencer_step)

R, LAG = 16.8, 6.5
DEFAULT = ParamSet.default()


def turn_points(turn_deg, leg=300.0):
    h = math.radians(turn_deg)
    return [(0.0, 0.0, 10.0), (leg, 0.0, 10.0), (leg + leg * math.cos(h), leg * math.sin(h), 10.0)]


@pytest.mark.parametrize("turn_deg", [30.0, 90.0, -90.0, 120.0, -150.0])
def test_wheel_over_is_radius_times_tan_half_turn_plus_the_lag(turn_deg):
    plan = plan_turns(turn_points(turn_deg), (1.5, 1.5), (0.0,) * 3, DEFAULT)[0]
    assert plan.turn_deg == pytest.approx(turn_deg, abs=1e-6)
    assert plan.wheel_over_m == pytest.approx(R * math.tan(math.radians(abs(turn_deg)) / 2) + LAG, abs=1e-6)
    half = math.radians(abs(turn_deg)) / 2
    assert plan.closest_m == pytest.approx(R * (1 / math.cos(half) - 1), abs=1e-6)
    assert plan.accept_radius_m == pytest.approx(min(plan.closest_m + 10.0, plan.wheel_over_m), abs=1e-6)
    assert plan.overshoot_est_m == pytest.approx(0.0, abs=1e-9)


def test_the_last_leg_ends_at_its_waypoint_with_the_margin_as_radius():
    plan = plan_turns(turn_points(90.0), (1.5, 1.5), (0.0,) * 3, DEFAULT)[1]
    assert plan.wheel_over_m == 0.0 and plan.turn_deg == 0.0 and plan.accept_radius_m == 10.0


def test_param2_sets_the_acceptance_radius_of_its_waypoint():
    plan = plan_turns(turn_points(90.0), (1.5, 1.5), (0.0, 4.0, 7.5), DEFAULT)
    assert plan[0].accept_radius_m == 4.0 and plan[1].accept_radius_m == 7.5


def test_pass_through_mode_has_no_wheel_over_and_uses_wp_radius():
    params = DEFAULT.with_values({"WP_TURN_MODE": 0, "WP_RADIUS_M": 33.0})
    plan = plan_turns(turn_points(90.0), (1.5, 1.5), (0.0,) * 3, params)
    assert [p.wheel_over_m for p in plan] == [0.0, 0.0] and [p.accept_radius_m for p in plan] == [33.0, 33.0]


def test_a_turn_that_does_not_fit_on_its_leg_is_clamped_and_its_overshoot_predicted():
    plan = plan_turns(turn_points(150.0, leg=60.0), (1.5, 1.5), (0.0,) * 3, DEFAULT)[0]
    assert plan.wheel_over_m == pytest.approx(plan.wheel_over_max_m) and plan.wheel_over_max_m == pytest.approx(60.0)
    assert plan.overshoot_est_m > 1.0
    # a 180 deg reversal onto the same line: no wheel-over helps, the arc ends a turning diameter away
    no_keyhole = DEFAULT.with_value("WP_KH_OS_M", 1000.0)
    rev = plan_turns([(0.0, 0.0, 5.0), (300.0, 0.0, 5.0), (0.0, 0.1, 5.0)], (1.5, 1.5), (0.0,) * 3, no_keyhole)[0]
    assert rev.overshoot_est_m == pytest.approx(2 * R, abs=0.5) and not rev.flown_to


def test_a_current_carrying_the_vehicle_past_the_next_leg_starts_the_turn_earlier():
    # north leg, then east: a current toward north carries the turn beyond the east leg
    plan = plan_turns(turn_points(90.0), (1.5, 1.5), (0.0,) * 3, DEFAULT)[0]
    assert plan.k_n_s > 0.0 and plan.k_e_s == pytest.approx(0.0, abs=1e-9)
    t_turn = (math.pi / 2) * R / (1.5 * 0.7)
    assert plan.k_n_s == pytest.approx(t_turn + LAG / 1.5, rel=1e-6)


def mission_and_sequencer(arith, points):
    ar = get_arith(arith)
    plans = plan_turns(points, (1.5,) * (len(points) - 1), (0.0,) * len(points), DEFAULT)
    seq = make_sequencer_params(ar, 50.0, 2, len(points) - 1, make_leg_switches(ar, plans))
    return ar, plans, seq, leg_geometry(ar, points[0], points[1])


@pytest.mark.parametrize("arith", ["float", "fixed"])
@pytest.mark.parametrize("before_m, captured", [(40.0, False), (24.0, False), (23.0, True), (5.0, True)])
def test_pass_by_captures_at_the_wheel_over_point_on_the_track(arith, before_m, captured):
    ar, plans, seq, leg = mission_and_sequencer(arith, turn_points(90.0))
    n, e, d = ar.num(300.0 - before_m), ar.num(0.0), ar.num(10.0)
    err = track_errors(leg, n, e, d)
    state, info = sequencer_step(seq, initial_sequencer_state(), leg, err, n, e, d, ar.zero, ar.zero, ar.zero)
    assert (info.reached_index == 1) == captured
    assert info.by_plane == captured


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_the_estimated_current_moves_the_wheel_over_point(arith):
    ar, plans, seq, leg = mission_and_sequencer(arith, turn_points(90.0))
    n, e, d = ar.num(300.0 - 30.0), ar.num(0.0), ar.num(10.0)     # 30 m before: not yet in still water
    err = track_errors(leg, n, e, d)
    _, still = sequencer_step(seq, initial_sequencer_state(), leg, err, n, e, d, ar.zero, ar.zero, ar.zero)
    _, north = sequencer_step(seq, initial_sequencer_state(), leg, err, n, e, d, ar.num(0.5), ar.zero, ar.zero)
    assert still.reached_index == -1 and north.reached_index == 1


def test_a_given_radius_larger_than_the_wheel_over_captures_by_the_sphere_first():
    ar = get_arith("float")
    points = turn_points(90.0)
    plans = plan_turns(points, (1.5, 1.5), (0.0, 40.0, 0.0), DEFAULT)
    seq = make_sequencer_params(ar, 50.0, 2, 2, make_leg_switches(ar, plans))
    leg = leg_geometry(ar, points[0], points[1])
    n, e, d = 300.0 - 35.0, -5.0, 10.0        # 35.4 m from B, 11.7 m before the wheel-over plane
    err = track_errors(leg, n, e, d)
    _, info = sequencer_step(seq, initial_sequencer_state(), leg, err, n, e, d, 0.0, 0.0, 0.0)
    assert info.reached_index == 1 and info.by_sphere and not info.by_plane


def nav(n, e, d, heading=0.0, t_us=0):
    return NavInput(t_us=t_us, north_m=n, east_m=e, depth_m=d, roll_rad=0.0, pitch_rad=0.0, heading_rad=heading,
                    u_m_s=1.5, v_m_s=0.0, w_m_s=0.0, p_rad_s=0.0, q_rad_s=0.0, r_rad_s=0.0)


@pytest.mark.parametrize("law", [0, 1, 2])
def test_pass_by_frame_float_and_fixed_switch_in_the_same_frame_and_agree(law):
    mission = Mission.from_points(turn_points(90.0))
    params = DEFAULT.with_value("GUID_LAW", law)
    cf = build_frame_config(mission, params, "nps_auv_u1p5", "float")
    cq = build_frame_config(mission, params, "nps_auv_u1p5", "fixed")
    sf, sq = initial_frame_state(cf), initial_frame_state(cq)
    for k, n in enumerate(range(250, 290, 2)):
        x = nav(float(n), 1.2, 10.3, heading=0.02, t_us=k * 500_000)
        cmd_f, sf, fi = frame_step(cf, sf, x)
        cmd_q, sq, qi = frame_step(cq, sq, x)
        assert fi.leg_index == qi.leg_index and fi.reached_index == qi.reached_index
        assert abs(fi.psi_com_rad - qi.psi_com_rad) < 2e-3
        assert abs(cmd_f.rudder_rad - cmd_q.rudder_rad) < 1e-2
    assert fi.leg_index == 1      # switched at about 23 m before B


def test_mission_turn_plans_use_the_clamped_leg_speeds():
    m = Mission(waypoints=(Waypoint(0.0, 0.0, 5.0, speed_m_s=2.4), Waypoint(300.0, 0.0, 5.0),
                           Waypoint(300.0, 300.0, 5.0)))
    slow = mission_turn_plans(m, DEFAULT)
    assert slow[0].k_n_s == pytest.approx((math.pi / 2) * R / (1.8 * 0.7) + LAG / 1.8, rel=1e-6)
