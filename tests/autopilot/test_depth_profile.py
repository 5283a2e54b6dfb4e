"""Depth-change profile: where the reference starts, how it moves, the pitch it asks for, in float and Q16.16."""
import dataclasses
import math

import pytest

from autopilot.arith import FIXED, FLOAT
from autopilot.depth_profile import (END_M, LEAD_M, make_depth_profile_params, profile_start, profile_step)
from autopilot.frame import build_frame_config, frame_step, initial_frame_state
from autopilot.mission import Mission
from autopilot.params import ParamSet
from autopilot.reference import reference_nav

LIM = math.radians(15.0)
TAU = 10.0
DT = 0.5


def params(ar=FLOAT):
    return make_depth_profile_params(ar, TAU, LIM, DT)


@pytest.mark.parametrize("d2, offset", [(19.0, 18.0), (-7.0, -6.0), (4.0, 3.0), (0.6, 0.0), (-1.0, 0.0), (0.0, 0.0)])
def test_reference_starts_one_metre_ahead_of_the_vehicle_and_not_at_all_within_a_metre(d2, offset):
    assert profile_start(params(), d2).offset_m == pytest.approx(offset)


def test_ramp_at_the_limit_far_away_then_first_order_near():
    p = params()
    s = profile_start(p, 19.0)
    _, ff, moving, s2 = profile_step(p, s, 18.0, 1.5, 1.0 / 1.5)     # 18 m out: the ramp, U sin 15 deg
    assert moving and s.offset_m - s2.offset_m == pytest.approx(1.5 * math.sin(LIM) * DT)
    assert ff == pytest.approx(math.sin(LIM))                           # the pitch the ramp needs, nose down
    near = dataclasses.replace(s, offset_m=2.0)
    _, ff, moving, s3 = profile_step(p, near, 2.0, 1.5, 1.0 / 1.5)     # 2 m < U sin15 * tau: p/tau
    assert s3.offset_m == pytest.approx(2.0 - 2.0 / TAU * DT) and ff == pytest.approx(2.0 / TAU / 1.5)


def test_reference_waits_for_a_vehicle_slower_than_the_ramp():
    p = params()
    s = profile_start(p, 19.0)
    for _ in range(40):            # the vehicle stays at d2 = 19 m: the reference stops LEAD_M ahead of it
        _, _, _, s = profile_step(p, s, 19.0, 1.5, 1.0 / 1.5)
    assert s.offset_m == pytest.approx(19.0 - LEAD_M)


def test_profile_below_the_path_climbs_with_a_nose_up_feedforward():
    p = params()
    _, ff, moving, _ = profile_step(p, profile_start(p, -10.0), -10.0, 1.0, 1.0)
    assert moving and ff == pytest.approx(-math.sin(LIM))


def test_profile_ends_within_end_m_and_off_builds_nothing():
    p = params()
    s = profile_start(p, 3.0)
    for _ in range(200):
        _, _, moving, s = profile_step(p, s, s.offset_m, 1.5, 1.0 / 1.5)
    assert abs(s.offset_m) < END_M and not moving
    assert make_depth_profile_params(FLOAT, 0.0, LIM, DT) is None


def test_q16_16_and_float_follow_the_same_profile():
    pf, px = params(FLOAT), params(FIXED)
    sf, sx = profile_start(pf, 19.0), profile_start(px, FIXED.num(19.0))
    for k in range(120):
        d2 = 19.0 - 0.3 * k * DT
        of, ff_f, mf, sf = profile_step(pf, sf, d2, 1.5, 1.0 / 1.5)
        ox, ff_x, mx, sx = profile_step(px, sx, FIXED.num(d2), FIXED.num(1.5), FIXED.num(1.0 / 1.5))
        assert FIXED.to_float(ox) == pytest.approx(of, abs=2e-3)
        assert FIXED.to_float(ff_x) == pytest.approx(ff_f, abs=1e-3)
        assert mf == mx


POINTS = ((0.0, 0.0, 20.0), (0.0, 300.0, 20.0), (80.0, 300.0, 20.0))


def _first_frames(changes, arith="float", n=30):
    cfg = build_frame_config(Mission.from_points(POINTS), ParamSet.default().with_values(changes), "nps_auv_u1p5",
                             arith=arith)
    state = initial_frame_state(cfg)
    infos = []
    for k in range(n):
        nav = dataclasses.replace(reference_nav(k * 500_000), north_m=0.0, east_m=2.0 * k, depth_m=1.0,
                                  heading_rad=math.pi / 2)
        _, state, info = frame_step(cfg, state, nav)
        infos.append(info)
    return infos, state


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_on_a_lane_started_19_m_above_the_guidance_integral_stays_empty(arith):
    infos, state = _first_frames({}, arith)
    assert all(i.theta_corr_rad == pytest.approx(LIM, abs=2e-3) for i in infos[1:])   # pitching down at the limit
    assert state.guid_v.integ_m_s == 0.0 if arith == "float" else FIXED.to_float(state.guid_v.integ_m_s) == 0.0
    _, off = _first_frames({"DEP_PRF_T_S": 0.0}, arith)
    integ = off.guid_v.integ_m_s if arith == "float" else FIXED.to_float(off.guid_v.integ_m_s)
    assert integ == 0.0   # the paper's law in P mode at 19 m: no integral either, the difference comes near the lane


def test_near_the_lane_the_profile_keeps_the_integral_that_the_paper_law_winds_up():
    # the vehicle held 3 m above the lane for 20 s (as it passes 5 m .. 0 m on the way in)
    def run(changes):
        cfg = build_frame_config(Mission.from_points(POINTS), ParamSet.default().with_values(changes), "nps_auv_u1p5")
        state = initial_frame_state(cfg)
        for k in range(40):
            nav = dataclasses.replace(reference_nav(k * 500_000), north_m=0.0, east_m=2.0 * k, depth_m=12.0 + 0.2 * k,
                                      heading_rad=math.pi / 2)
            _, state, _ = frame_step(cfg, state, nav)
        return state.guid_v.integ_m_s
    paper, profiled = run({"DEP_PRF_T_S": 0.0}), run({})
    assert paper > 20.0                      # m*s gathered by the paper's PID on the way in
    assert abs(profiled) < 0.1 * paper       # held while the reference moved; only its last seconds after


def test_with_a_filtered_velocity_the_derivative_is_taken_relative_to_the_moving_reference():
    from autopilot.frame import frame_guidance
    cfg = build_frame_config(Mission.from_points(POINTS), ParamSet.default(), "nps_auv_u1p5")
    state = initial_frame_state(cfg)
    nav = dataclasses.replace(reference_nav(0), north_m=0.0, east_m=0.0, depth_m=1.0, heading_rad=math.pi / 2)
    g0 = frame_guidance(cfg, state, nav)
    state = dataclasses.replace(state, guid_h=g0.guid_h, guid_v=g0.guid_v, depth_prof=g0.depth_prof)
    nav1 = dataclasses.replace(nav, t_us=500_000, east_m=0.75, depth_m=1.2)
    g1 = frame_guidance(cfg, state, nav1, ground_velocity_ned=(0.0, 1.5, 0.4))
    state = dataclasses.replace(state, guid_h=g1.guid_h, guid_v=g1.guid_v, depth_prof=g1.depth_prof)
    nav2 = dataclasses.replace(nav, t_us=1_000_000, east_m=1.5, depth_m=1.4)
    g2 = frame_guidance(cfg, state, nav2, ground_velocity_ned=(0.0, 1.5, 0.4))
    p_dot = (g2.depth_prof.used_m - g1.depth_prof.used_m) / 0.5          # the reference's rate, m/s (< 0: down)
    assert p_dot == pytest.approx(-1.5 * math.sin(LIM), abs=1e-6)      # the ramp, once the vehicle moves
    assert g2.gv_info.d_dot_m_s == pytest.approx(-0.4 - p_dot, abs=1e-6)   # d2 falls at the 0.4 m/s of descent
