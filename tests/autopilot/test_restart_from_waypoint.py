"""MISSION_START from any item after COMPLETE re-flies from there: the firmware's restart_from_waypoint."""
import pytest

from autopilot.firmware import Firmware
from autopilot.frame import build_frame_config
from autopilot.mission import Mission
from autopilot.params import ParamSet
from autopilot.records import NavInput

PAPER = [(0.0, 0.0, 5.0), (300.0, 0.0, 30.0), (300.0, 300.0, 40.0), (600.0, 300.0, 40.0)]


def nav(n, e, d, t_us):
    return NavInput(t_us=t_us, north_m=n, east_m=e, depth_m=d, roll_rad=0.0, pitch_rad=0.0, heading_rad=0.0,
                    u_m_s=1.5, v_m_s=0.0, w_m_s=0.0, p_rad_s=0.0, q_rad_s=0.0, r_rad_s=0.0)


def frame(fw, sample):
    fw.offer_input(sample)
    fw.latch_inputs(0, sample.t_us * 1000)
    fw.guidance_control(0, sample.t_us * 1000)
    return fw.last_info


def completed_firmware():
    fw = Firmware(build_frame_config(Mission.from_points(PAPER), ParamSet.default(), "nps_auv_u1p5"))
    fw.state = fw.state.__class__(**{**fw.state.__dict__, "seq": fw.state.seq.__class__(2, False)})
    info = frame(fw, nav(600.5, 300.0, 40.0, 0))
    assert info.mission_complete
    return fw


def test_restart_from_the_first_item_flies_a_transit_to_it_instead_of_completing_at_once():
    fw = completed_firmware()
    fw.restart_from_waypoint(1)                       # item 2 (B)
    assert fw.cfg.mission.waypoints[1].as_tuple() == PAPER[1] and len(fw.cfg.mission.waypoints) == 4
    assert fw.leg_offset == 0 and fw.uploaded_mission.waypoints[0].as_tuple() == PAPER[0]
    for k in range(1, 11):                            # 5 s near D: nothing is captured
        info = frame(fw, nav(598.0 - k, 300.0, 40.0, k * 500_000))
        assert not info.mission_complete and info.reached_index == -1 and info.leg_index == 0


def test_restart_again_uses_the_uploaded_mission_and_refuses_a_bad_index():
    fw = completed_firmware()
    fw.restart_from_waypoint(2)
    fw.restart_from_waypoint(0)
    assert fw.cfg.mission.waypoints[1].as_tuple() == PAPER[0] and fw.leg_offset == -1
    with pytest.raises(ValueError, match="waypoint 9 is not a waypoint"):
        fw.restart_from_waypoint(9)


def test_restart_at_the_last_waypoint_when_already_there_has_nothing_to_fly():
    fw = completed_firmware()
    frame(fw, nav(600.0, 300.0, 40.0, 500_000))
    with pytest.raises(ValueError, match="nothing to re-fly"):
        fw.restart_from_waypoint(3)
