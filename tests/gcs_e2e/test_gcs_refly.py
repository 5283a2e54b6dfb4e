"""MISSION_START (and set current) after COMPLETE re-flies the uploaded mission from the item asked for, on the
GcsBridge frame by frame: a transit from where the vehicle is, nothing "captured" behind it, and the ground
station told in the uploaded mission's item numbers (MISSION_CURRENT, MISSION_ITEM_REACHED)."""
from __future__ import annotations

import math

import pytest
from pymavlink.dialects.v20 import common as mavlink
from test_gcs_bridge import Rig


START = mavlink.MAV_CMD_MISSION_START
SET_CURRENT = mavlink.MAV_CMD_DO_SET_MISSION_CURRENT
CUSTOM = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
AT_D = dict(north_m=600.0, east_m=300.0, depth_m=40.0, heading_rad=0.0)
AT_B = dict(north_m=300.0, east_m=0.0, depth_m=30.0, heading_rad=math.pi)
AT_A = dict(north_m=0.0, east_m=0.0, depth_m=5.0, heading_rad=math.pi)


def of(replies, kind):
    return [m for m in replies if m.get_type() == kind]


def texts(replies):
    return "".join(m.text for m in of(replies, "STATUSTEXT"))     # MAVLink 2 chunks joined


def command(rig, cmd, p1, **at):
    """COMMAND_LONG, then one frame at `at` (the change is prepared, then committed before the next)."""
    rig.gcs.send(mavlink.MAVLink_command_long_message(1, 1, cmd, 0, p1, 0, 0, 0, 0, 0, 0))
    rig.frame(**at)
    rig.frame(**at)
    return rig.gcs.poll()


def frames(rig, n, **at):
    replies = []
    for _ in range(n):
        rig.frame(**at)
        replies += rig.gcs.poll()
    return replies


def completed_rig():
    """The paper mission flown to COMPLETE (steered to its last leg, then a frame at D)."""
    rig = Rig()
    rig.frame()
    command(rig, SET_CURRENT, 3.0)
    replies = frames(rig, 2, **AT_D)
    assert rig.edge.firmware.last_info.mission_complete and rig.edge.mission_complete
    assert of(replies, "MISSION_CURRENT")[-1].mission_state == mavlink.MISSION_STATE_COMPLETE
    return rig


def test_mission_start_at_item_1_after_complete_flies_a_transit_to_b_and_reports_uploaded_items():
    rig = completed_rig()
    replies = command(rig, START, 1.0, **AT_D)
    ack = of(replies, "COMMAND_ACK")[0]
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED and "re-flown from item 1" in texts(replies)
    fw = rig.edge.firmware
    assert fw.cfg.mission.waypoints[1].as_tuple() == (300.0, 0.0, 30.0) and fw.leg_offset == 0
    replies += frames(rig, 10, **AT_D)                   # 5 s at D: nothing completes, nothing is reached
    assert not fw.last_info.mission_complete and not rig.edge.mission_complete
    assert not of(replies, "MISSION_ITEM_REACHED")
    assert {(m.seq, m.mission_state) for m in of(replies, "MISSION_CURRENT")} == {(1, mavlink.MISSION_STATE_ACTIVE)}
    replies = frames(rig, 2, **AT_B)
    assert [m.seq for m in of(replies, "MISSION_ITEM_REACHED")] == [1]
    assert of(replies, "MISSION_CURRENT")[-1].seq == 2


def test_mission_start_at_item_2_maps_the_legs_back_with_the_offset():
    rig = completed_rig()
    command(rig, START, 2.0, **AT_D)
    fw = rig.edge.firmware
    assert fw.leg_offset == 1 and fw.cfg.mission.waypoints[1].as_tuple() == (300.0, 300.0, 40.0)
    replies = frames(rig, 2, north_m=300.0, east_m=300.0, depth_m=40.0)
    assert [m.seq for m in of(replies, "MISSION_ITEM_REACHED")] == [2]
    assert of(replies, "MISSION_CURRENT")[-1].seq == 3
    nav = of(replies, "NAV_CONTROLLER_OUTPUT")
    assert not nav or nav[-1].wp_dist < 400                # the target is D of the uploaded mission


def test_mission_start_from_item_0_after_complete_re_flies_the_whole_mission_from_a():
    rig = completed_rig()
    replies = command(rig, START, 0.0, **AT_D)
    assert "re-flown from item 0" in texts(replies)
    fw = rig.edge.firmware
    assert fw.leg_offset == -1 and fw.cfg.mission.waypoints[1].as_tuple() == (0.0, 0.0, 5.0)
    replies = frames(rig, 3, **AT_D)
    assert of(replies, "MISSION_CURRENT")[-1].seq == 0
    replies = frames(rig, 2, **AT_A)
    assert [m.seq for m in of(replies, "MISSION_ITEM_REACHED")] == [0]
    assert of(replies, "MISSION_CURRENT")[-1].seq == 1


def test_set_current_after_complete_re_flies_too():
    rig = completed_rig()
    replies = command(rig, SET_CURRENT, 2.0, **AT_D)
    assert of(replies, "COMMAND_ACK")[0].result == mavlink.MAV_RESULT_ACCEPTED
    assert rig.edge.firmware.leg_offset == 1 and not rig.edge.firmware.last_info.mission_complete


@pytest.mark.parametrize("item", [4.0, 9.0, 65535.0])
def test_mission_start_at_an_item_outside_the_mission_is_denied_with_a_note_and_changes_nothing(item):
    rig = completed_rig()
    replies = command(rig, START, item, **AT_D)
    assert of(replies, "COMMAND_ACK")[0].result == mavlink.MAV_RESULT_DENIED
    assert f"item {int(item)} is not an item of the mission (0..3)" in texts(replies)
    assert rig.edge.firmware.last_info.mission_complete and rig.edge.firmware.leg_offset == 0


def test_a_refly_from_the_last_waypoint_when_there_is_refused_with_the_reason():
    rig = completed_rig()
    replies = command(rig, START, 3.0, **AT_D)
    assert "mission start not applied" in texts(replies) + texts(frames(rig, 1, **AT_D))
    assert rig.bridge.counters["reflights_refused"] == 1


def test_hold_during_a_refly_resumes_the_refly_in_uploaded_items():
    rig = completed_rig()
    command(rig, START, 2.0, **AT_D)
    rig.gcs.send(mavlink.MAVLink_command_long_message(1, 1, mavlink.MAV_CMD_DO_SET_MODE, 0, CUSTOM, 4, 3,
                                                      0, 0, 0, 0))          # pause (HOLD)
    frames(rig, 3, north_m=500.0, east_m=300.0, depth_m=40.0, heading_rad=math.pi)
    assert rig.bridge.holding
    rig.gcs.send(mavlink.MAVLink_command_long_message(1, 1, mavlink.MAV_CMD_DO_SET_MODE, 0, CUSTOM, 4, 4,
                                                      0, 0, 0, 0))          # resume
    replies = frames(rig, 3, north_m=500.0, east_m=300.0, depth_m=40.0, heading_rad=math.pi)
    fw = rig.edge.firmware
    assert not rig.bridge.holding and fw.leg_offset == 1 and len(fw.uploaded_mission.waypoints) == 4
    assert fw.cfg.mission.waypoints[1].as_tuple() == (300.0, 300.0, 40.0)
    assert of(replies, "MISSION_CURRENT")[-1].seq == 2
