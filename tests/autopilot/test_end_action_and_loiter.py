"""End-of-mission action (MIS_END_ACT) and loitering at a waypoint (NAV_LOITER_TIME / hold time), per frame."""
import dataclasses
import math

import pytest

from autopilot.frame import build_frame_config, frame_step, initial_frame_state
from autopilot.mission import Mission, Waypoint
from autopilot.params import ParamSet
from autopilot.records import NavInput

PAPER = [(0.0, 0.0, 5.0), (300.0, 0.0, 30.0), (300.0, 300.0, 40.0), (600.0, 300.0, 40.0)]


def nav(n, e, d, heading=0.0, t_us=0):
    return NavInput(t_us=t_us, north_m=n, east_m=e, depth_m=d, roll_rad=0.0, pitch_rad=0.0, heading_rad=heading,
                    u_m_s=1.5, v_m_s=0.0, w_m_s=0.0, p_rad_s=0.0, q_rad_s=0.0, r_rad_s=0.0)


def on_last_leg(arith="float", **changes):
    cfg = build_frame_config(Mission.from_points(PAPER), ParamSet.default().with_values(changes), "nps_auv_u1p5",
                             arith)
    state = initial_frame_state(cfg)
    return cfg, dataclasses.replace(state, seq=dataclasses.replace(state.seq, leg_index=2))


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_surface_stops_the_propeller_and_sets_the_planes_to_rise(arith):
    cfg, state = on_last_leg(arith, MIS_END_ACT=1)
    cmd, state, info = frame_step(cfg, state, nav(600.5, 300.0, 40.0, t_us=0))
    assert info.mission_complete
    assert cmd.propeller_rpm == 0.0
    assert cmd.stern_plane_rad == pytest.approx(-math.radians(20.0), abs=1e-4)   # negative stern: nose up


def test_hold_keeps_the_last_course_at_cruise_speed():
    cfg, state = on_last_leg(MIS_END_ACT=0)
    cmd, _, info = frame_step(cfg, state, nav(600.5, 300.0, 40.0))
    assert info.mission_complete and cmd.propeller_rpm > 1000.0 and info.psi0_rad == pytest.approx(0.0)


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_loiter_at_the_end_turns_out_at_the_heading_limit_from_the_centre(arith):
    cfg, state = on_last_leg(arith, MIS_END_ACT=2)
    _, state, info = frame_step(cfg, state, nav(600.5, 300.0, 40.0, heading=0.3))
    assert info.mission_complete
    assert info.psi_com_rad == pytest.approx(0.3 + math.radians(45.0), abs=1e-3)


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_loiter_at_the_end_follows_its_circle_about_the_last_waypoint(arith):
    cfg, state = on_last_leg(arith, MIS_END_ACT=2, LOIT_RAD_M=40.0, GUID_CUR_FF=0)   # no crab from the jump
    _, state, info = frame_step(cfg, state, nav(598.0, 300.0, 40.0))         # captured: complete
    radius_n = 600.0 + 40.0                                                   # north of D, heading east: on course
    _, _, info = frame_step(cfg, state, nav(radius_n, 300.0, 40.0, heading=math.pi / 2, t_us=500_000))
    lead = 1.0 / cfg.gains.heading.h[0] * 1.5 / 40.0                          # the steady turn's lead only
    assert info.psi_com_rad == pytest.approx(math.pi / 2 + lead, abs=2e-3)
    _, _, info = frame_step(cfg, state, nav(radius_n + 10.0, 300.0, 40.0, heading=math.pi / 2, t_us=500_000))
    assert info.psi_com_rad == pytest.approx(math.pi / 2 + math.radians(45.0), abs=1e-3)   # 10 m out: in, limited


def test_a_loiter_waypoint_circles_for_its_time_then_flies_the_next_leg():
    wps = (Waypoint(0.0, 0.0, 5.0), Waypoint(300.0, 0.0, 10.0, loiter_s=5.0), Waypoint(300.0, 300.0, 10.0))
    cfg = build_frame_config(Mission(waypoints=wps), ParamSet.default(), "nps_auv_u1p5")
    assert cfg.turn_plans[0].wheel_over_m == 0.0       # a loiter waypoint is flown to, not passed by
    state = initial_frame_state(cfg)
    _, state, info = frame_step(cfg, state, nav(300.5, 0.0, 10.0, heading=0.0, t_us=0))
    assert info.reached_index == 1 and state.seq.loiter_left == 10
    coms = []
    for k in range(1, 11):
        _, state, info = frame_step(cfg, state, nav(299.0, 0.0, 10.0, heading=0.1 * k, t_us=k * 500_000))
        coms.append(info.psi_com_rad - 0.1 * k)
    assert all(c == pytest.approx(math.radians(45.0), abs=1e-6) for c in coms[:-1])   # at the centre: turn out
    assert state.seq.loiter_left == 0
    _, state, info = frame_step(cfg, state, nav(299.0, 0.0, 10.0, heading=1.1, t_us=11 * 500_000))
    assert info.psi_com_rad != pytest.approx(1.1 + math.radians(45.0), abs=1e-3)   # back on the leg's guidance
    assert info.leg_index == 1 and not info.mission_complete


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_a_loiter_at_the_last_waypoint_circles_for_its_time_then_completes(arith):
    wps = (Waypoint(0.0, 0.0, 5.0), Waypoint(300.0, 0.0, 10.0), Waypoint(300.0, 300.0, 10.0, loiter_s=5.0))
    cfg = build_frame_config(Mission(waypoints=wps), ParamSet.default().with_values({"MIS_END_ACT": 1}),
                             "nps_auv_u1p5", arith)
    state = initial_frame_state(cfg)
    state = dataclasses.replace(state, seq=dataclasses.replace(state.seq, leg_index=1))
    _, state, info = frame_step(cfg, state, nav(300.0, 300.5, 10.0, heading=math.pi / 2, t_us=0))
    assert info.reached_index == 2 and not info.mission_complete and state.seq.loiter_left == 10
    for k in range(1, 10):                                                     # 5 s = 10 frames with the capture's
        cmd, state, info = frame_step(cfg, state, nav(300.0, 299.0, 10.0, heading=0.1 * k, t_us=k * 500_000))
        assert cmd.propeller_rpm > 0.0 and not info.mission_complete           # circling, not surfacing
    cmd, state, info = frame_step(cfg, state, nav(300.0, 299.0, 10.0, heading=1.0, t_us=10 * 500_000))
    assert info.mission_complete and cmd.propeller_rpm == 0.0                  # then the end action: surface
