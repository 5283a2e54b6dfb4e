"""The whole control frame: signs on the reference start, leg switching, the end of the mission, refusals."""
import dataclasses
import math
import statistics
import time

import pytest

import autopilot.frame as frame_mod
from autopilot.frame import NavInputError, build_frame_config, frame_step, initial_frame_state
from autopilot.params import ParamSet
from autopilot.reference import REFERENCE_WAYPOINTS_NED, reference_mission, reference_nav
from autopilot.reference import reference_frame_setup as _default_setup

PAPER_LAW = {"GUID_LAW": 0}    # these cases test the paper's multi-mode law (the LOS law: test_los_guidance.py)


def reference_frame_setup(arith="float", gains="paper_bian_wang"):
    cfg = build_frame_config(reference_mission(), ParamSet.default().with_values(PAPER_LAW), gains, arith=arith)
    return cfg, initial_frame_state(cfg), reference_nav()


def test_the_default_reference_frame_runs_the_los_law():
    cfg, state, nav = _default_setup()
    _, _, info = frame_step(cfg, state, nav)
    assert cfg.los is not None and info.psi_corr_rad == pytest.approx(math.radians(45.0), abs=1e-4)

B, C, D = REFERENCE_WAYPOINTS_NED[1:]


def nav_at(north, east, depth, heading=0.0, **kw):
    return dataclasses.replace(reference_nav(), north_m=north, east_m=east, depth_m=depth, heading_rad=heading, **kw)


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_reference_start_turns_left_toward_the_track_and_pitches_down(arith):
    cfg, state, nav = reference_frame_setup(arith)
    cmd, state, info = frame_step(cfg, state, nav)
    # 30 m right of AB: proportional mode, psi' at its +45 deg limit, command left of the course
    assert info.d1_m == pytest.approx(30.0, abs=1e-3) and info.guid_h_mode == "P"
    assert info.psi_corr_rad == pytest.approx(math.radians(45.0), abs=1e-4) and info.psi_corr_saturated
    assert info.psi_com_rad < info.psi0_rad
    assert cmd.rudder_rad > 0.0            # positive rudder turns this vehicle to port
    # 4 m above AB (depth 1 m at A's 5 m): PID mode, theta_com below the path angle, planes nose-down
    assert info.d2_m == pytest.approx(4.0 * math.cos(math.atan2(25, 300)), abs=1e-3) and info.guid_v_mode == "PID"
    assert info.theta_com_rad < info.theta0_rad
    assert cmd.stern_plane_rad > 0.0       # positive stern plane pitches this vehicle nose-down
    assert cmd.propeller_rpm == pytest.approx(795.8 * 1.5, abs=0.01)
    assert info.reached_index == -1 and not info.mission_complete and info.leg_index == 0


def test_left_of_track_and_below_the_path_give_the_opposite_commands():
    cfg, state, _ = reference_frame_setup()
    cmd, _, info = frame_step(cfg, state, nav_at(100.0, -3.0, 25.0))
    assert info.d1_m < 0 and info.psi_com_rad > info.psi0_rad and cmd.rudder_rad < 0
    assert info.d2_m < 0 and info.theta_com_rad > info.theta0_rad and cmd.stern_plane_rad < 0


def setup_with(**changes):
    changes = {"WP_TURN_MODE": 0, **PAPER_LAW, **changes}    # the pass-through sphere / plane capture
    cfg = build_frame_config(reference_mission(), ParamSet.default().with_values(changes), "paper_bian_wang")
    return cfg, initial_frame_state(cfg)


def test_capturing_b_switches_to_bc_in_the_same_frame():
    cfg, state = setup_with(WP_RADIUS_M=10.0)
    _, state, info = frame_step(cfg, state, nav_at(289.0, 1.0, 29.0))      # 11.1 m from B
    assert info.reached_index == -1 and info.leg_index == 0
    cmd, state, info = frame_step(cfg, state, nav_at(295.0, 1.0, 29.5))   # 5.1 m from B
    assert info.reached_index == 1 and info.leg_index == 1
    assert info.psi0_rad == pytest.approx(math.pi / 2)
    # guidance starts the new leg afresh: no derivative from the old leg's errors
    assert state.guid_h.integ_m_s == pytest.approx(info.d1_m * 0.5)
    assert info.d1_m == pytest.approx(5.0, abs=1e-6)   # 5 m south of an eastbound leg: its right

def test_plane_capture_switches_legs_when_the_sphere_is_missed():
    cfg, state = setup_with(WP_CAPTURE=1, WP_RADIUS_M=10.0)
    _, state, info = frame_step(cfg, state, nav_at(302.0, 40.0, 30.0))
    assert info.reached_index == 1 and state.seq.leg_index == 1


def test_sphere_only_capture_ignores_the_plane():
    cfg, state = setup_with(WP_CAPTURE=0, WP_RADIUS_M=10.0)
    _, state, info = frame_step(cfg, state, nav_at(302.0, 40.0, 30.0))
    assert info.reached_index == -1 and state.seq.leg_index == 0


def test_after_the_last_waypoint_the_final_course_is_held_at_the_final_depth():
    cfg, state = setup_with(WP_RADIUS_M=10.0)
    state = dataclasses.replace(state, seq=dataclasses.replace(state.seq, leg_index=2))
    _, state, info = frame_step(cfg, state, nav_at(598.0, 300.0, 40.0))
    assert info.reached_index == 3 and info.mission_complete
    cmd, state, info = frame_step(cfg, state, nav_at(640.0, 305.0, 38.0))
    assert info.mission_complete and info.reached_index == -1
    assert info.psi0_rad == pytest.approx(0.0) and info.theta0_rad == 0.0
    assert info.d1_m == pytest.approx(5.0) and info.d2_m == pytest.approx(2.0)
    assert info.u_com_m_s == 1.5 and cmd.propeller_rpm > 0


def test_each_law_runs_exactly_once_per_frame_even_when_a_leg_switches(monkeypatch):
    calls = {}

    def counting(name, fn):
        def wrapper(*args, **kwargs):
            calls[name] = calls.get(name, 0) + 1
            return fn(*args, **kwargs)
        return wrapper

    for name in ("guidance_step", "smc_heading_step", "smc_pitch_step", "speed_step", "sequencer_step"):
        monkeypatch.setattr(frame_mod, name, counting(name, getattr(frame_mod, name)))
    cfg, state = setup_with(WP_RADIUS_M=10.0)
    _, _, info = frame_step(cfg, state, nav_at(299.0, 0.0, 30.0))
    assert info.reached_index == 1
    assert calls == {"sequencer_step": 1, "guidance_step": 2, "smc_heading_step": 1, "smc_pitch_step": 1,
                     "speed_step": 1}


def test_frame_period_is_a_parameter():
    params = ParamSet.default().with_values({"FRAME_PERIOD_MS": 250, **PAPER_LAW})
    cfg = build_frame_config(reference_mission(), params, "paper_bian_wang")
    assert cfg.frame_period_us == 250_000
    state = initial_frame_state(cfg)
    _, state, _ = frame_step(cfg, state, nav_at(100.0, 2.0, 13.0))
    _, state, _ = frame_step(cfg, state, nav_at(100.0, 2.05, 13.0))
    assert cfg.guid_h.inv_dt_s == 4.0
    assert state.guid_h.integ_m_s == pytest.approx((2.0 + 2.05) * 0.25)


def test_the_frame_is_a_pure_function_of_config_state_and_input():
    cfg, state, nav = reference_frame_setup()
    first = frame_step(cfg, state, nav)
    second = frame_step(cfg, state, nav)
    assert first == second
    assert state == initial_frame_state(cfg)


@pytest.mark.parametrize("field, value", [("north_m", math.nan), ("r_rad_s", math.inf), ("heading_rad", 10.0)])
def test_non_finite_or_absurd_navigation_is_refused_naming_the_field(field, value):
    cfg, state, nav = reference_frame_setup()
    with pytest.raises(NavInputError, match=field):
        frame_step(cfg, state, dataclasses.replace(nav, **{field: value}))


def test_fixed_mode_counts_saturation_events_and_clears_them_from_the_state():
    cfg, state, nav = reference_frame_setup("fixed")
    _, state, info = frame_step(cfg, state, nav)
    assert info.sat_events == 0
    far = nav_at(50000.0, 30.0, 1.0)           # beyond the Q16.16 range of +-32768 m
    _, state, info = frame_step(cfg, state, far)
    assert info.sat_events > 0 and info.sat_events_total == info.sat_events
    assert not any(getattr(state.guid_h, f.name).sat for f in dataclasses.fields(state.guid_h)
                   if hasattr(getattr(state.guid_h, f.name), "sat"))
    total = info.sat_events_total
    _, state, info = frame_step(cfg, state, nav_at(10.0, 1.0, 6.0))
    assert info.sat_events_total >= total


def test_float_mode_reports_no_saturation_events():
    cfg, state, _ = reference_frame_setup("float")
    _, _, info = frame_step(cfg, state, nav_at(50000.0, 30.0, 1.0))
    assert info.sat_events == 0 and info.arith == "float"


def test_paper_gains_and_any_gains_object_are_accepted():
    from autopilot.gains import load_gains
    g = load_gains("paper_bian_wang")
    cfg = build_frame_config(reference_mission(), ParamSet.default(), g, arith="fixed")
    assert cfg.gains is g and cfg.arith == "fixed"
    with pytest.raises(TypeError):
        build_frame_config([(0, 0, 5), (10, 0, 5)], ParamSet.default(), g)


def test_float_frame_is_well_under_a_millisecond():
    cfg, state, nav = reference_frame_setup()
    times = []
    for _ in range(300):
        t0 = time.perf_counter()
        frame_step(cfg, state, nav)
        times.append(time.perf_counter() - t0)
    assert statistics.median(times) < 1e-3   # measured ~20 us; generous for a shared machine
