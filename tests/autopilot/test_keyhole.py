"""Keyhole turns (autopilot/keyhole.py): the geometry closes, the plan picks it for turns the pass-by arc cannot
fly, the per-frame phases in float and Q16.16, and flown-to waypoints captured at their normal plane."""
import math

import pytest

from autopilot.arith import get_arith
from autopilot.keyhole import (PHASE_AWAY, PHASE_NONE, PHASE_TOWARD, away_angle_rad, keyhole_step,
                               make_keyhole_turn, plan_keyhole, switch_inside_m)
from autopilot.params import ParamSet
from autopilot.track_geometry import leg_geometry, track_errors
from autopilot.waypoints import (initial_sequencer_state, make_leg_switches, make_sequencer_params, plan_turns,
                                 sequencer_step)

R, LAG = 16.8, 6.5
DEFAULT = ParamSet.default()


def turn_points(turn_deg, leg=250.0):
    h = math.radians(turn_deg)
    return [(0.0, 0.0, 10.0), (leg, 0.0, 10.0), (leg + leg * math.cos(h), leg * math.sin(h), 10.0)]


@pytest.mark.parametrize("turn_deg, lead_m, away_deg", [(180.0, 0.0, 90.0), (-180.0, 10.0, 90.0), (170.0, 0.0, 100.44),
                                                        (150.0, 0.0, 123.84), (140.0, 0.0, 136.72),
                                                        (170.0, 10.0, 97.47), (150.0, 10.0, 115.31),
                                                        (135.0, 10.0, 131.33)])
def test_turn_away_angle_from_the_two_circle_construction(turn_deg, lead_m, away_deg):
    assert math.degrees(away_angle_rad(math.radians(turn_deg), R, lead_m)) == pytest.approx(away_deg, abs=0.01)


@pytest.mark.parametrize("lead_m", [0.0, 10.0])
@pytest.mark.parametrize("turn_deg", [130.0, 150.0, 170.0, 180.0, -165.0])
def test_the_two_arcs_end_on_the_next_line_heading_along_it(turn_deg, lead_m):
    # W at the origin, this leg along +x (north); fly R-arcs from lead_m before W: away by alpha, then toward by
    # alpha + |delta|
    d = math.radians(turn_deg)
    s = 1.0 if d > 0 else -1.0
    a = away_angle_rad(d, R, lead_m)
    x, y, psi = -lead_m, 0.0, 0.0
    for turn in (-s * a, s * (a + abs(d))):
        k = 1.0 if turn > 0 else -1.0        # + = right (toward +y)
        cx, cy = x - k * R * math.sin(psi), y + k * R * math.cos(psi)
        psi += turn
        x, y = cx + k * R * math.sin(psi), cy - k * R * math.cos(psi)
    assert math.cos(psi - d) == pytest.approx(1.0, abs=1e-9)             # on the next course
    assert -x * math.sin(d) + y * math.cos(d) == pytest.approx(0.0, abs=1e-6)   # on the next line


def test_switch_between_the_circles_is_the_inside_distance_of_the_second():
    assert switch_inside_m(R, 0.0, math.radians(270.0)) == pytest.approx(R)
    assert switch_inside_m(R, LAG, math.radians(270.0)) == pytest.approx(R - LAG)     # the lag: start earlier
    assert switch_inside_m(R, 0.0, math.pi) == pytest.approx(2 * R)


@pytest.mark.parametrize("turn_deg, keyhole", [(90.0, False), (120.0, False), (150.0, False), (170.0, True),
                                               (180.0, True), (-175.0, True)])
def test_plan_flies_a_keyhole_where_the_pass_by_arc_would_overshoot(turn_deg, keyhole):
    pts = turn_points(turn_deg) if abs(turn_deg) < 180 else [(0.0, 0.0, 10.0), (250.0, 0.0, 10.0),
                                                              (0.0, 0.01, 10.0)]
    plan = plan_turns(pts, (1.5, 1.5), (0.0,) * 3, DEFAULT)[0]
    assert plan.flown_to == keyhole
    if keyhole:
        assert plan.keyhole is not None and plan.wheel_over_m == pytest.approx(15.0 + LAG)
        assert plan.accept_radius_m == pytest.approx(math.hypot(15.0, R) - R + 10.0)
        assert plan.overshoot_est_m == 0.0
    none = plan_turns(pts, (1.5, 1.5), (0.0,) * 3, DEFAULT.with_value("WP_KH_OS_M", 1000.0))[0]
    assert not none.flown_to          # keyholes off: the pass-by arc, with its predicted overshoot


def reversal_turn(arith):
    ar = get_arith(arith)
    k = plan_keyhole(math.pi, 0.0, math.pi, R, LAG, 1.5, 0.7, 15.0)
    return ar, make_keyhole_turn(ar, k, 20.0, math.radians(45.0))


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_keyhole_phases_turn_away_then_force_the_turn_then_hand_over(arith):
    ar, kt = reversal_turn(arith)
    f, n = ar.to_float, ar.num
    # right reversal: away = 90 deg left of north; the next leg runs south, its right (inside) is west
    phase, com = keyhole_step(ar, kt, PHASE_AWAY, n(0.0), n(0.0), n(0.0), n(0.0))
    assert phase == PHASE_AWAY and f(com) == pytest.approx(-math.pi / 2, abs=1e-4)
    # at heading -90 the turn left is 270 deg: it needs R - lag inside
    phase, _ = keyhole_step(ar, kt, PHASE_AWAY, n(-math.pi / 2), n(R - LAG - 0.5), n(0.0), n(0.0))
    assert phase == PHASE_AWAY
    phase, com = keyhole_step(ar, kt, PHASE_AWAY, n(-math.pi / 2), n(R - LAG + 0.5), n(0.0), n(0.0))
    assert phase == PHASE_TOWARD and f(com) == pytest.approx(-math.pi / 2 + math.radians(45.0), abs=1e-4)
    # the forced turn goes on through north and east (more than pi in all) ...
    for heading in (0.0, 1.0, 2.0):
        phase, com = keyhole_step(ar, kt, PHASE_TOWARD, n(heading), n(20.0), n(0.0), n(0.0))
        assert phase == PHASE_TOWARD and f(com) == pytest.approx(heading + math.radians(45.0), abs=1e-4)
    # ... until 20 deg short of the next course (south)
    phase, com = keyhole_step(ar, kt, PHASE_TOWARD, n(math.pi - math.radians(19.0)), n(5.0), n(0.0), n(0.0))
    assert phase == PHASE_NONE and com is None


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_a_current_toward_the_outside_starts_the_turn_back_further_inside(arith):
    ar, kt = reversal_turn(arith)
    n = ar.num
    # 0.5 m/s east = toward the outside of the southbound leg (its left): R - lag + 270 deg * R / 1.05 * 0.5
    need = R - LAG + 1.5 * math.pi * R / (1.5 * 0.7) * 0.5
    phase, _ = keyhole_step(ar, kt, PHASE_AWAY, n(-math.pi / 2), n(need - 1.0), n(0.0), n(0.5))
    assert phase == PHASE_AWAY
    phase, _ = keyhole_step(ar, kt, PHASE_AWAY, n(-math.pi / 2), n(need + 1.0), n(0.0), n(0.5))
    assert phase == PHASE_TOWARD


def last_leg_sequencer(arith):
    ar = get_arith(arith)
    pts = [(0.0, 0.0, 10.0), (300.0, 0.0, 10.0)]
    plans = plan_turns(pts, (1.5,), (0.0, 0.0), DEFAULT)
    seq = make_sequencer_params(ar, 50.0, "either", 1, make_leg_switches(ar, plans))
    return ar, seq, leg_geometry(ar, *pts)


@pytest.mark.parametrize("arith", ["float", "fixed"])
@pytest.mark.parametrize("north, east, captured", [(291.0, 0.0, False), (299.5, 2.0, False), (300.1, 2.0, True),
                                                   (300.1, 11.0, False), (310.5, 11.0, True)])
def test_the_last_waypoint_is_captured_at_its_normal_plane_inside_the_radius(arith, north, east, captured):
    ar, seq, leg = last_leg_sequencer(arith)
    n = ar.num
    err = track_errors(leg, n(north), n(east), n(10.0))
    state, info = sequencer_step(seq, initial_sequencer_state(), leg, err, n(north), n(east), n(10.0), n(0.0),
                                 n(0.0), None)
    assert state.mission_complete == captured


def sharp_turn_sequencer(turn_deg=150.0):
    ar = get_arith("float")
    pts = turn_points(turn_deg)
    plans = plan_turns(pts, (1.5, 1.5), (0.0,) * 3, DEFAULT)
    seq = make_sequencer_params(ar, 50.0, "either", 2, make_leg_switches(ar, plans))
    return plans[0], seq, leg_geometry(ar, pts[0], pts[1])


@pytest.mark.parametrize("bounds, phase", [(0.0, 0), (0.5, 0), (-3.0, 0), (1.5, PHASE_AWAY), (3.0, PHASE_AWAY)])
def test_a_sharp_turn_flies_its_keyhole_only_when_the_current_would_push_the_wheel_over_past_its_bound(
        bounds, phase):
    plan, seq, leg = sharp_turn_sequencer()
    assert plan.keyhole is not None and not plan.flown_to      # 150 deg on 250 m legs: pass-by in still water
    # a current east that moves the wheel-over point by `bounds` times its bound (one turning radius)
    current_e_m_s = bounds * R / plan.k_e_s
    # fly along the leg's line frame by frame (1 m steps) until the leg's end is captured
    state = initial_sequencer_state()
    for along in range(100, 260):
        err = track_errors(leg, float(along), 0.0, 10.0)
        state, info = sequencer_step(seq, state, leg, err, float(along), 0.0, 10.0, 0.0, current_e_m_s, 0.0)
        if info.reached_index == 1:
            break
    assert state.leg_index == 1 and state.turn_phase == phase
    if phase:
        assert along == pytest.approx(250.0 - 15.0 - LAG, abs=1.0)    # the keyhole begins the lead before W
    else:
        assert along < 250.0 - 15.0 - LAG                            # the pass-by wheel-over point
