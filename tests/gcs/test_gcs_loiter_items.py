"""NAV_LOITER_TIME param3 (the circle's radius, its sign the direction) over the mission protocol and in the mission
file; and the item numbers MISSION_CURRENT / MISSION_ITEM_REACHED use when DO_CHANGE_SPEED items sit between."""
import math

import pytest
from gcs_helpers import FAST, HOME, PAPER, count_msg, decoded, messages, notes, waypoint_item
from pymavlink.dialects.v20 import common as mavlink

from autopilot.mission import Mission, Waypoint
from autopilot.mission_file import format_qgc_wpl, parse_qgc_wpl
from firmware_iface.gcs_mission import MissionProtocol
from firmware_iface.gcs_mission_items import items_of_mission

A = mavlink
POINTS = ((0.0, 0.0, 10.0), (200.0, 0.0, 10.0), (200.0, 200.0, 20.0))


def upload(proto, items):
    out = proto.handle(decoded(count_msg(len(items))), 0)
    for item in items:
        out += proto.handle(decoded(item), 0)
    return out


def loiter_items(param3):
    return [waypoint_item(0, POINTS[0]),
            waypoint_item(1, POINTS[1], command=A.MAV_CMD_NAV_LOITER_TIME, param1=120.0, param3=param3),
            waypoint_item(2, POINTS[2])]


@pytest.mark.parametrize("param3, radius", [(35.0, 35.0), (-25.0, -25.0), (0.0, 0.0), (math.nan, 0.0)])
def test_loiter_time_param3_is_the_circles_radius_and_comes_back_in_a_download(param3, radius):
    proto = MissionProtocol(HOME, PAPER, system_id=1, component_id=1, config=FAST)
    out = upload(proto, loiter_items(param3))
    assert [m.type for m in messages(out) if m.get_type() == "MISSION_ACK"] == [A.MAV_MISSION_ACCEPTED]
    mission = proto.take_update().mission
    assert mission.waypoints[1].loiter_radius_m == radius and mission.waypoints[1].loiter_s == 120.0
    item = items_of_mission(mission, HOME)[1]
    assert (item.command, item.param1, item.param3) == (A.MAV_CMD_NAV_LOITER_TIME, 120.0, radius)


@pytest.mark.parametrize("param3", [600.0, -501.0, math.inf])
def test_a_loiter_radius_out_of_range_is_refused_with_invalid_param3(param3):
    proto = MissionProtocol(HOME, PAPER, system_id=1, component_id=1, config=FAST)
    out = upload(proto, loiter_items(param3)[:2])             # the upload ends at the bad item
    assert [m.type for m in messages(out) if m.get_type() == "MISSION_ACK"] == [A.MAV_MISSION_INVALID_PARAM3]
    assert any("param3 (loiter radius)" in n.text for n in notes(out)) and proto.take_update() is None


def test_the_mission_file_keeps_the_loiter_radius():
    m = Mission(waypoints=(Waypoint(*POINTS[0]), Waypoint(*POINTS[1], loiter_s=60.0, loiter_radius_m=-30.0),
                           Waypoint(*POINTS[2])))
    back = parse_qgc_wpl(format_qgc_wpl(m, HOME)).mission
    assert back.waypoints[1].loiter_radius_m == -30.0 and back.waypoints[1].loiter_s == 60.0


def test_item_numbers_count_the_speed_items():
    speedy = Mission(waypoints=(Waypoint(*POINTS[0], speed_m_s=1.2), Waypoint(*POINTS[1]), Waypoint(*POINTS[2])))
    proto = MissionProtocol(HOME, speedy, system_id=1, component_id=1, config=FAST)
    # items: 0 waypoint 0, 1 DO_CHANGE_SPEED, 2 waypoint 1, 3 waypoint 2
    assert [i.command for i in items_of_mission(speedy, HOME)] == [16, 178, 16, 16]
    assert proto.item_reached_message(1).seq == 2 and proto.item_reached_message(2).seq == 3
    assert proto.observe_progress(1, False)[0].seq == 3        # on leg 1, steering to waypoint 2 = item 3
    assert proto.request_current(1) is None and proto.take_waypoint_request() == 1   # the speed item: waypoint 1
    assert proto.request_current(3) is None and proto.take_leg_request() == 1
    assert "not an item of the mission (0..3)" in proto.request_current(4)
