"""The approach speed in the whole frame: the closing-rate law's speed command far off the track, the leg's
speed near it, off with GUID_APP_SPD = 0 and with the other heading laws; float and Q16.16."""
import dataclasses

import pytest

from autopilot.frame import build_frame_config, frame_step, initial_frame_state
from autopilot.params import ParamSet
from autopilot.reference import reference_mission, reference_nav


def first_frame(arith="float", east_m=30.0, **changes):
    cfg = build_frame_config(reference_mission(), ParamSet.default().with_values(changes), "paper_bian_wang",
                             arith=arith)
    nav = dataclasses.replace(reference_nav(), east_m=east_m)
    _, _, info = frame_step(cfg, initial_frame_state(cfg), nav)
    return info


@pytest.mark.parametrize("arith", ["float", "fixed"])
@pytest.mark.parametrize("east_m, expected", [(30.0, 1.8), (-12.0, 1.8), (7.5, 1.65), (3.0, 1.5), (0.0, 1.5)])
def test_the_default_law_commands_the_approach_speed_far_off_the_track(arith, east_m, expected):
    assert first_frame(arith, east_m).u_com_m_s == pytest.approx(expected, abs=2e-3)


@pytest.mark.parametrize("changes", [{"GUID_APP_SPD": 0.0}, {"GUID_LAW": 0}, {"GUID_LAW": 1}, {"GUID_LAW": 2}])
def test_off_or_with_another_heading_law_the_leg_speed_is_kept(changes):
    assert first_frame(**changes).u_com_m_s == pytest.approx(1.5, abs=1e-9)


def test_the_approach_speed_is_bounded_by_the_speed_limit():
    assert first_frame(GUID_APP_SPD=2.5).u_com_m_s == pytest.approx(1.8, abs=1e-9)       # SPD_MAX_M_S
    assert first_frame(GUID_APP_SPD=1.2).u_com_m_s == pytest.approx(1.5, abs=1e-9)       # never below the leg's


def first_command(arith, **changes):
    """The first frame's command with the run's gains (designed at 1.5 m/s, speed-scheduled), 30 m right of AB
    and 1 m below its start: rudder at its limit, the planes not."""
    cfg = build_frame_config(reference_mission(), ParamSet.default().with_values(changes), "nps_auv_u1p5",
                             arith=arith)
    nav = dataclasses.replace(reference_nav(), east_m=30.0, depth_m=6.0)
    command, _, info = frame_step(cfg, initial_frame_state(cfg), nav)
    return command, info


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_the_fin_schedule_follows_the_legs_speed_not_the_approach_speed(arith):
    """The vehicle takes tens of seconds to reach the approach speed: scheduling the planes on that command
    weakened them by (1.5/1.8)^2 while it still flew at 1.5 m/s (REMUS 100 chattered its planes)."""
    boosted, boosted_info = first_command(arith)
    plain, plain_info = first_command(arith, GUID_APP_SPD=0.0)
    assert boosted_info.u_com_m_s > plain_info.u_com_m_s
    assert abs(plain.stern_plane_rad) < 0.3                    # inside its 20 deg limit: the schedule shows
    assert boosted.stern_plane_rad == plain.stern_plane_rad
