"""HOLD and SURFACE on the GcsBridge, frame by frame: HOLD flies a straight track along the heading at the depth
it had, leaving it resumes the mission on its leg; SURFACE commands planes neutral and propeller stopped."""
import math

import pytest
from gcs_helpers import nav_sample
from pymavlink.dialects.v20 import common as mavlink
from test_gcs_bridge import Rig

from autopilot.app.gcs_link import HOLD_TRACK_M, hold_track
from autopilot.mission import MAX_OFFSET_M
from autopilot.records import NEUTRAL_STOP
from firmware_iface.hil_commands import AutopilotMode

CUSTOM = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED


ON_BC = dict(north_m=310.0, east_m=20.0, depth_m=30.0, heading_rad=math.pi / 2)     # on leg 1 (B -> C), heading east


def set_mode(rig, main, sub):
    """DO_SET_MODE from the station, then two frames on leg 1 (the change is prepared and committed)."""
    rig.gcs.send(mavlink.MAVLink_command_long_message(1, 1, mavlink.MAV_CMD_DO_SET_MODE, 0, CUSTOM, main, sub,
                                                      0, 0, 0, 0))
    rig.frame(**ON_BC)
    out = rig.frame(**ON_BC)
    return out, rig.gcs.poll()


@pytest.mark.parametrize("north, east, heading_deg, length", [
    (100.0, 50.0, 90.0, HOLD_TRACK_M), (0.0, MAX_OFFSET_M - 1000.0, 90.0, 1000.0),
    (0.0, 0.0, 180.0, HOLD_TRACK_M)])
def test_the_hold_track_runs_along_the_heading_at_the_depth_and_stays_in_the_area(north, east, heading_deg, length):
    nav = nav_sample(north_m=north, east_m=east, depth_m=12.0, heading_rad=math.radians(heading_deg))
    start, end = hold_track(nav)
    assert start == (north, east, 12.0) and end[2] == 12.0
    assert math.hypot(end[0] - north, end[1] - east) == pytest.approx(length)
    assert math.degrees(math.atan2(end[1] - east, end[0] - north)) % 360 == pytest.approx(heading_deg % 360)


def test_no_hold_track_at_the_edge_of_the_area_or_without_a_position():
    assert hold_track(nav_sample(east_m=MAX_OFFSET_M - 10.0, heading_rad=math.pi / 2)) is None
    assert hold_track(nav_sample(north_m=math.nan)) is None


def test_hold_then_resume_then_surface():
    rig = Rig()
    rig.frame()
    rig.frame(**ON_BC)
    assert rig.edge.firmware.last_info.leg_index == 1
    mission_cfg = rig.edge.cfg
    out, replies = set_mode(rig, 4, 3)                             # MAVSDK's pause_mission
    held = rig.edge.cfg.mission.waypoints
    assert (held[0].north_m, held[0].east_m, held[0].depth_m) == pytest.approx((310.0, 20.0, 30.0))
    assert held[1].east_m == pytest.approx(20.0 + HOLD_TRACK_M) and held[1].depth_m == pytest.approx(30.0)
    assert rig.bridge.selected_mode() == AutopilotMode.HOLD and rig.bridge.holding
    assert out != NEUTRAL_STOP and rig.edge.firmware.last_info.leg_index == 0     # the hold track's one leg
    assert any("HOLD: heading 90 deg, depth 30.0 m" in m.text for m in replies if m.get_type() == "STATUSTEXT")
    out, replies = set_mode(rig, 4, 4)                             # start_mission again
    assert rig.edge.cfg.mission is mission_cfg.mission and rig.edge.firmware.last_info.leg_index == 1
    assert rig.bridge.selected_mode() == AutopilotMode.MISSION and not rig.bridge.holding
    assert not [m for m in replies if m.get_type() == "MISSION_ITEM_REACHED"]     # nothing captured meanwhile
    out, _ = set_mode(rig, 4, 5)                                   # return_to_launch: surface here
    assert out == NEUTRAL_STOP and rig.bridge.selected_mode() == AutopilotMode.SURFACE
    assert rig.service.armed
