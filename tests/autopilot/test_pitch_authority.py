"""Steep legs: the least speed the planes need, the path angle through the water, in float and Q16.16."""
import dataclasses
import math

import pytest

from autopilot.arith import FIXED, FLOAT
from autopilot.frame import build_frame_config, frame_step, initial_frame_state
from autopilot.gains import load_gains
from autopilot.mission import Mission
from autopilot.params import ParamSet
from autopilot.pitch_authority import make_steep_leg_speeds, needed_speed, steep_leg_speed
from autopilot.reference import reference_nav

K_NPS = load_gains("nps_auv_u1p5").params   # the design tool's SMC_P_AUTH for the NPS AUV is in its [params]
K = dict(K_NPS)["SMC_P_AUTH"]
USE = 0.8
DIVE = math.radians(-28.8)
# dive_climb's legs: level, 28.8 deg dive to 60 m, level, climb, level
POINTS = ((0.0, 0.0, 5.0), (200.0, 0.0, 5.0), (300.0, 0.0, 60.0), (500.0, 0.0, 60.0), (600.0, 0.0, 5.0),
          (800.0, 0.0, 5.0))


def test_design_tool_authority_is_the_nps_auv_figure():
    assert K == pytest.approx(0.534, abs=0.001)


@pytest.mark.parametrize("c_along, expected", [
    (0.0, math.sqrt(math.sin(math.radians(28.8)) / (USE * K))),   # still water: 1.06 m/s
    (-0.3, 1.0),                                                    # a head current flattens the dive: the leg's own
])
def test_needed_speed_in_still_water_and_head_current(c_along, expected):
    assert needed_speed(DIVE, c_along, K, USE, 1.0, 1.8) == pytest.approx(expected, abs=1e-4)


def test_following_current_needs_more_speed_and_the_cap_holds():
    speeds = [needed_speed(DIVE, c, K, USE, 1.0, 1.8) for c in (0.0, 0.25, 0.5, 0.75)]
    assert all(b > a for a, b in zip(speeds, speeds[1:]))
    # 1 kn along the dive: at 1.228 m/s theta_w = -28.8 - 11.3 = -40.1 deg, sin 0.644 = 0.8 * 0.534 * 1.228^2
    assert needed_speed(DIVE, 0.5, K, USE, 1.0, 1.8) == pytest.approx(1.228, abs=0.002)
    assert needed_speed(DIVE, 0.75, K, USE, 1.0, 1.2) == 1.2      # needs more than the cap: the cap


def test_needed_speed_makes_the_path_just_flyable():
    u = needed_speed(DIVE, 0.5, K, USE, 1.0, 1.8)
    theta_w = DIVE + math.asin(math.sin(DIVE) * 0.5 / u)
    assert abs(math.sin(theta_w)) == pytest.approx(USE * K * u * u, rel=1e-6)


def test_only_legs_too_steep_for_their_speed_get_a_floor():
    floors = make_steep_leg_speeds(FLOAT, POINTS, (1.0,) * 5, K, USE, 1.8)
    assert [f is not None for f in floors] == [False, True, False, True, False]
    assert make_steep_leg_speeds(FLOAT, POINTS, (1.0,) * 5, 0.0, USE, 1.8) == (None,) * 5   # no authority figure
    assert make_steep_leg_speeds(FLOAT, POINTS, (1.0,) * 5, K, 0.0, 1.8) == (None,) * 5     # SPD_PITCH_USE = 0
    # a leg already at the cap has nothing to raise
    assert make_steep_leg_speeds(FLOAT, POINTS, (1.8,) * 5, K, USE, 1.8) == (None,) * 5


@pytest.mark.parametrize("c_along", [-1.0, -0.2, 0.0, 0.13, 0.37, 0.6, 0.9, 1.2])
def test_floor_table_agrees_with_the_exact_speed_in_float_and_q16_16(c_along):
    exact = needed_speed(DIVE, c_along, K, USE, 1.0, 1.8)
    for ar in (FLOAT, FIXED):
        floor = make_steep_leg_speeds(ar, POINTS, (1.0,) * 5, K, USE, 1.8)[1]
        u, inv = steep_leg_speed(floor, ar.num(c_along), ar.num(1.0), ar.num(1.0))
        assert ar.to_float(u) == pytest.approx(exact, abs=0.01)
        assert ar.to_float(inv) == pytest.approx(1.0 / exact, abs=0.01)


def test_a_command_above_the_floor_is_kept():
    floor = make_steep_leg_speeds(FLOAT, POINTS, (1.0,) * 5, K, USE, 1.8)[1]
    assert steep_leg_speed(floor, 0.0, 1.5, 1.0 / 1.5) == (1.5, 1.0 / 1.5)


def _dive_frame(arith, changes, current_n=0.0):
    params = ParamSet.default().with_values({"SPD_CRUISE_M_S": 1.0, **changes})
    cfg = build_frame_config(Mission.from_points(POINTS), params, "nps_auv_u1p5", arith=arith)
    state = initial_frame_state(cfg)
    ar = cfg.ar
    state = dataclasses.replace(state, seq=dataclasses.replace(state.seq, leg_index=1),
                                cur=dataclasses.replace(state.cur, cn_hat_m_s=ar.num(current_n)))
    nav = dataclasses.replace(reference_nav(), north_m=250.0, east_m=0.0, depth_m=32.5, pitch_rad=DIVE, u_m_s=1.0)
    return frame_step(cfg, state, nav)[2]


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_on_the_dive_the_speed_command_is_raised_to_the_floor(arith):
    info = _dive_frame(arith, dict(load_gains("nps_auv_u1p5").params))
    assert info.leg_index == 1
    assert info.u_com_m_s == pytest.approx(needed_speed(DIVE, 0.0, K, USE, 1.0, 1.8), abs=0.01)
    off = _dive_frame(arith, {**dict(load_gains("nps_auv_u1p5").params), "SPD_PITCH_USE": 0.0})
    assert off.u_com_m_s == pytest.approx(1.0, abs=1e-4)


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_a_following_current_steepens_the_pitch_reference_by_the_path_angle_through_the_water(arith):
    base = {"SPD_PITCH_USE": 0.0}     # the leg's own speed: 1.0 m/s
    still = _dive_frame(arith, base)
    follow = _dive_frame(arith, base, current_n=0.4)
    head = _dive_frame(arith, base, current_n=-0.4)
    off = _dive_frame(arith, {**base, "GUID_V_CUR_FF": 0}, current_n=0.4)
    shift = math.asin(math.sin(DIVE) * 0.4 / 1.0)      # -11.1 deg
    assert follow.theta_com_rad - still.theta_com_rad == pytest.approx(shift, abs=2e-3)
    assert head.theta_com_rad - still.theta_com_rad == pytest.approx(-shift, abs=2e-3)
    assert off.theta_com_rad == pytest.approx(still.theta_com_rad, abs=1e-4)
