"""Pass-by turns (autopilot/turn_pass_by.py): the predicted end of a full-rudder turn against a step-by-step
kinematic oracle, the wheel-over point it gives, and the turn phase's heading command, in float and Q16.16."""
import math

import pytest

from autopilot.arith import get_arith
from autopilot.frame import build_frame_config, frame_step, initial_frame_state
from autopilot.mission import Mission
from autopilot.params import ParamSet
from autopilot.records import NavInput
from autopilot.track_geometry import leg_geometry, track_errors
from autopilot.turn_pass_by import make_pass_by_turn, pass_by_turn_step, turn_end_offset_m
from autopilot.waypoints import (PHASE_PASS_BY, SequencerState, initial_sequencer_state, make_leg_switches,
                                 make_sequencer_params, plan_turns, sequencer_step)

R, LAG, U, K = 16.8, 6.5, 1.5, 0.8
DEFAULT = ParamSet.default()
DEG = math.radians


def turn(ar, turn_deg, course_in_deg=0.0, wp=(300.0, 0.0)):
    out = DEG(course_in_deg + turn_deg)
    return make_pass_by_turn(ar, DEG(turn_deg), out, 5.0, DEG(45.0), wp, R, LAG, U, K, predict=True)


def oracle_end_offset(n, e, heading, turn_deg, course_in_deg, wp, cn, ce, crab_out):
    """Step the kinematics: LAG metres straight on the heading (no drift time), then a constant-rate arc of radius
    R at speed U*K through the water onto the next course + crab, the current added throughout the arc."""
    out = DEG(course_in_deg + turn_deg)
    s = 1.0 if turn_deg > 0 else -1.0
    n, e = n + LAG * math.cos(heading), e + LAG * math.sin(heading)
    target = out + crab_out
    left = s * math.atan2(math.sin(target - heading), math.cos(target - heading))
    steps = 20000
    dpsi = s * left / steps
    dt = abs(dpsi) * R / (U * K)
    psi = heading
    for _ in range(steps):
        mid = psi + dpsi / 2
        n += (U * K * math.cos(mid) + cn) * dt
        e += (U * K * math.sin(mid) + ce) * dt
        psi += dpsi
    return (n - wp[0]) * -math.sin(out) + (e - wp[1]) * math.cos(out)


@pytest.mark.parametrize("arith, tol", [("float", 0.02), ("fixed", 0.05)])
@pytest.mark.parametrize("turn_deg, course_in_deg, pos, heading_deg, cn, ce, crab_deg", [
    (90.0, 0.0, (276.7, 0.0), 0.0, 0.0, 0.0, 0.0),          # still water, R + lag before W
    (90.0, 0.0, (270.0, 2.0), 5.0, 0.5, 0.0, 19.47),        # a current toward the outside, crab into it
    (-90.0, 0.0, (260.0, -3.0), -10.0, -0.4, 0.3, -11.5),   # left turn, a current from ahead
    (120.0, 30.0, (250.0, 140.0), 25.0, 0.2, -0.6, 8.0),    # a 120 deg turn from course 030
    (-60.0, 170.0, (-280.0, 50.0), 175.0, 0.0, 0.7, -20.0),  # heading across +-180 deg
])
def test_predicted_end_of_the_turn_matches_the_kinematic_oracle(arith, tol, turn_deg, course_in_deg, pos,
                                                                 heading_deg, cn, ce, crab_deg):
    ar = get_arith(arith)
    wp = (300.0, 0.0) if course_in_deg == 0.0 else (pos[0] + 40.0 * math.cos(DEG(course_in_deg)),
                                                     pos[1] + 40.0 * math.sin(DEG(course_in_deg)))
    pt = turn(ar, turn_deg, course_in_deg, wp)
    n = ar.num
    h = math.atan2(math.sin(DEG(heading_deg)), math.cos(DEG(heading_deg)))
    got = turn_end_offset_m(ar, pt, n(pos[0]), n(pos[1]), n(h), n(cn), n(ce), n(DEG(crab_deg)))
    want = oracle_end_offset(pos[0], pos[1], h, turn_deg, course_in_deg, wp, cn, ce, DEG(crab_deg))
    assert ar.to_float(got) == pytest.approx(want, abs=tol + 1e-3 * abs(want))


def test_still_water_90_deg_turn_is_due_at_the_radius_plus_the_lag_before_the_waypoint():
    ar = get_arith("float")
    pt = turn(ar, 90.0)
    offset = [turn_end_offset_m(ar, pt, 300.0 - x, 0.0, 0.0, 0.0, 0.0, 0.0) for x in (24.0, R + LAG, 22.0)]
    assert offset[0] > 0.0 and offset[1] == pytest.approx(0.0, abs=1e-3) and offset[2] < 0.0


def sequencer(arith, hold=True, points=((0.0, 0.0, 10.0), (300.0, 0.0, 10.0), (300.0, 300.0, 10.0))):
    ar = get_arith(arith)
    plans = plan_turns(list(points), (U, U), (0.0,) * 3, DEFAULT)
    switches = make_leg_switches(ar, plans, pass_by_out_deg=5.0, predict=True, hold=hold)
    return ar, make_sequencer_params(ar, 50.0, 2, 2, switches), leg_geometry(ar, points[0], points[1])


def fly_to_switch(ar, seq, leg, cn=0.0, ce=0.0, crab_out=0.0, east=0.0):
    """Along the leg in 0.5 m steps at heading 0: (metres before W at the switch, the state after it)."""
    n = ar.num
    state = initial_sequencer_state()
    for k in range(400):
        north = 250.0 + 0.5 * k
        err = track_errors(leg, n(north), n(east), n(10.0))
        state, info = sequencer_step(seq, state, leg, err, n(north), n(east), n(10.0), n(cn), n(ce), ar.zero,
                                     ar.zero, n(crab_out))
        if info.reached_index == 1:
            return 300.0 - north, state
    return None, state


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_the_predicting_sequencer_switches_where_the_turn_ends_on_the_next_line(arith):
    ar, seq, leg = sequencer(arith)
    before, state = fly_to_switch(ar, seq, leg)
    assert before == pytest.approx(R + LAG, abs=0.5)
    assert state.leg_index == 1 and state.turn_phase == PHASE_PASS_BY
    # a current of 0.5 m/s toward the outside of the turn (north, past the east leg): earlier by its drift
    before_c, _ = fly_to_switch(ar, seq, leg, cn=0.5)
    assert before_c == pytest.approx(R + LAG + 0.5 * (math.pi / 2) * R / (U * K), abs=0.5)
    # a current from ahead (south) during the turn: later
    assert fly_to_switch(ar, seq, leg, cn=-0.3)[0] < before - 5.0


def test_without_the_hold_the_switch_is_predicted_but_no_turn_phase_follows():
    ar, seq, leg = sequencer("float", hold=False)
    before, state = fly_to_switch(ar, seq, leg)
    assert before == pytest.approx(R + LAG, abs=0.5) and state.turn_phase == 0


def test_the_predicted_switch_never_comes_before_the_previous_turns_roll_out():
    # a 60 m leg between two 90 deg turns: its wheel-over point stays after R tan 45 of roll-out, whatever the
    # current (1.2 m/s toward the outside would ask for 23.3 + 26 m)
    pts = ((0.0, 0.0, 10.0), (300.0, 0.0, 10.0), (300.0, 60.0, 10.0), (0.0, 60.0, 10.0))
    ar = get_arith("float")
    plans = plan_turns(list(pts), (U, U, U), (0.0,) * 4, DEFAULT)
    seq = make_sequencer_params(ar, 50.0, 2, 3, make_leg_switches(ar, plans, predict=True, hold=True))
    leg = leg_geometry(ar, pts[1], pts[2])
    state = SequencerState(leg_index=1, mission_complete=False)
    switched_at = None
    for k in range(120):
        east = 0.5 * k
        err = track_errors(leg, 300.0, east, 10.0)
        state, info = sequencer_step(seq, state, leg, err, 300.0, east, 10.0, 0.0, 1.2, 0.0, math.pi / 2, 0.0)
        if info.reached_index == 2:
            switched_at = east
            break
    assert switched_at == pytest.approx(60.0 - plans[1].wheel_over_max_m, abs=0.5)


LAW = DEG(30.0)   # a law's command short of the crab heading (an intercept)


@pytest.mark.parametrize("arith", ["float", "fixed"])
@pytest.mark.parametrize("turn_deg, course_in, heading, crab, law, turning, command", [
    (90.0, 0.0, 0.0, 0.0, 45.0, True, 45.0),          # far from the crab heading: the forced direction
    (90.0, 0.0, 60.0, 0.0, 70.0, True, 90.0),         # within psi_lim of it: the crab heading
    (90.0, 0.0, 86.0, 0.0, 70.0, False, 70.0),        # within 5 deg: the law
    (90.0, 0.0, 30.0, 0.0, 100.0, False, 100.0),      # the law returns from beyond the line: the law
    (90.0, 0.0, 30.0, 20.0, 100.0, True, 75.0),       # ... but not when its heading is short of a 20 deg crab
    (-90.0, 0.0, 0.0, 10.0, -45.0, True, -45.0),      # left turn, crab toward the outside
    (-90.0, 0.0, -70.0, 10.0, -60.0, True, -80.0),
    (-90.0, 0.0, -78.0, 10.0, -60.0, False, -60.0),
    (90.0, 150.0, 170.0, 0.0, -150.0, True, -145.0),  # the forced command across +-180 deg
])
def test_turn_phase_commands_full_rudder_until_near_the_crab_heading_or_the_law_turns_further(
        arith, turn_deg, course_in, heading, crab, law, turning, command):
    ar = get_arith(arith)
    pt = turn(ar, turn_deg, course_in)
    out = math.atan2(math.sin(DEG(course_in + turn_deg)), math.cos(DEG(course_in + turn_deg)))
    n = ar.num
    still, com = pass_by_turn_step(ar, pt, n(DEG(heading)), n(out), n(DEG(crab)), n(DEG(law)))
    assert still == turning
    assert math.degrees(ar.to_float(com)) == pytest.approx(command, abs=0.01)


def nav(n, e, heading, t_us):
    return NavInput(t_us=t_us, north_m=n, east_m=e, depth_m=10.0, roll_rad=0.0, pitch_rad=0.0, heading_rad=heading,
                    u_m_s=U, v_m_s=0.0, w_m_s=0.0, p_rad_s=0.0, q_rad_s=0.0, r_rad_s=0.0)


@pytest.mark.parametrize("law", [0, 3])
def test_after_the_switch_the_frame_holds_the_turn_instead_of_the_laws_intercept_in_float_and_fixed(law):
    mission = Mission.from_points([(0.0, 0.0, 10.0), (300.0, 0.0, 10.0), (300.0, 300.0, 10.0)])
    params = DEFAULT.with_values({"GUID_LAW": law, "WP_PB_PREDICT": 1, "WP_PB_HOLD": 1})
    cf = build_frame_config(mission, params, "nps_auv_u1p5", "float")
    cq = build_frame_config(mission, params, "nps_auv_u1p5", "fixed")
    sf, sq = initial_frame_state(cf), initial_frame_state(cq)
    for k, north in enumerate([270.0, 274.0, 277.0, 279.0, 280.0, 281.0]):
        heading = 0.0 if north < 278.0 else DEG(15.0) * (north - 278.0)
        x = nav(north, 0.0, heading, k * 500_000)
        _, sf, fi = frame_step(cf, sf, x)
        _, sq, qi = frame_step(cq, sq, x)
        assert fi.leg_index == qi.leg_index and abs(fi.psi_com_rad - qi.psi_com_rad) < 2e-3
        if fi.leg_index == 1:
            # 22 m off the east leg: the law alone would head 45 deg toward it; the phase turns on at full rudder
            assert fi.psi_com_rad == pytest.approx(heading + DEG(45.0), abs=1e-6)
    assert fi.leg_index == 1


def test_the_turn_is_predicted_and_held_only_from_or_onto_a_leg_at_least_wp_pb_hold_m_long():
    # the same 90 deg turn between two 70 m legs: the linear wheel-over, and the heading law flies the turn
    pts = ((230.0, 0.0, 10.0), (300.0, 0.0, 10.0), (300.0, 70.0, 10.0), (230.0, 70.0, 10.0))
    ar = get_arith("float")
    plans = plan_turns(list(pts), (U, U, U), (0.0,) * 4, DEFAULT)
    for hold_min_m, phase, wo in ((100.0, 0, plans[0].wheel_over_m), (70.0, PHASE_PASS_BY, R + LAG)):
        switches = make_leg_switches(ar, plans, predict=True, hold=True, hold_min_m=hold_min_m)
        seq = make_sequencer_params(ar, 50.0, 2, 3, switches)
        before, state = fly_to_switch(ar, seq, leg_geometry(ar, pts[0], pts[1]))
        assert before == pytest.approx(wo, abs=0.5) and state.turn_phase == phase
