"""Mission download, clear, current item and item-reached as a state machine."""
import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.geo import geodetic_to_ned
from firmware_iface.gcs_mission import MissionProtocol
from gcs_helpers import (FAST, GCS_ID, HOME, OTHER_POINTS, PAPER, PAPER_POINTS, ack_msg, count_msg, decoded, messages,
                         mission_items, notes, types)

A = mavlink


def machine(mission=PAPER, **kwargs):
    return MissionProtocol(HOME, mission, system_id=1, component_id=1, config=FAST, **kwargs)


def request(seq, legacy=False, mission_type=0):
    cls = A.MAVLink_mission_request_message if legacy else A.MAVLink_mission_request_int_message
    return cls(target_system=1, target_component=1, seq=seq, mission_type=mission_type)


def request_list(mission_type=0):
    return A.MAVLink_mission_request_list_message(target_system=1, target_component=1, mission_type=mission_type)


def download(proto, legacy=False, now_us=0, src=GCS_ID):
    out = proto.handle(decoded(request_list(), src), now_us)
    count = messages(out)[0].count
    items = [messages(proto.handle(decoded(request(i, legacy), src), now_us))[0] for i in range(count)]
    proto.handle(decoded(ack_msg(A.MAV_MISSION_ACCEPTED), src), now_us)
    return items


def points_of(items):
    out = []
    for it in items:
        scale = 1e-7 if it.get_type() == "MISSION_ITEM_INT" else 1.0
        assert it.frame == (A.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT if scale < 1.0 else A.MAV_FRAME_GLOBAL_RELATIVE_ALT)
        out.append(geodetic_to_ned(HOME, it.x * scale, it.y * scale, it.z + HOME.alt_m))
    return out


def test_download_returns_the_waypoints_from_item_0_with_depth_as_negative_altitude():
    proto = machine()
    items = download(proto)
    assert [it.seq for it in items] == [0, 1, 2, 3]
    assert [it.current for it in items] == [1, 0, 0, 0]
    assert items[0].x == 368_000_000 and items[0].y == -1_219_000_000          # A sits at home, 5 m down
    assert [it.z for it in items] == [-5.0, -30.0, -40.0, -40.0]
    for got, want in zip(points_of(items), PAPER_POINTS):
        assert max(abs(a - b) for a, b in zip(got, want)) < 0.02
    assert all(it.target_system == GCS_ID[0] and it.target_component == GCS_ID[1] for it in items)
    assert proto.counters["downloads_completed"] == 1


def test_a_legacy_request_gets_a_legacy_item_in_float_degrees():
    proto = machine()
    items = download(proto, legacy=True)
    assert {it.get_type() for it in items} == {"MISSION_ITEM"}
    assert {it.frame for it in items} == {A.MAV_FRAME_GLOBAL_RELATIVE_ALT}
    assert items[0].x == pytest.approx(36.8) and items[0].y == pytest.approx(-121.9)


def test_a_request_past_the_end_gets_invalid_sequence():
    proto = machine()
    proto.handle(decoded(request_list()), 0)
    out = proto.handle(decoded(request(4)), 0)
    assert types(out) == ["MISSION_ACK"] and messages(out)[0].type == A.MAV_MISSION_INVALID_SEQUENCE


def test_a_download_is_served_from_its_snapshot_while_an_upload_lands():
    proto = machine()
    downloader = (250, 1)
    out = proto.handle(decoded(request_list(), downloader), 0)
    assert messages(out)[0].count == 4
    items = mission_items(OTHER_POINTS)                      # another station replaces the mission meanwhile
    proto.handle(decoded(count_msg(len(items))), 0)
    for item in items:
        proto.handle(decoded(item), 0)
    assert proto.take_update() is not None
    got = [messages(proto.handle(decoded(request(i), downloader), 0))[0] for i in range(4)]
    assert [it.z for it in got] == [-5.0, -30.0, -40.0, -40.0]     # all of the old mission, none of the new
    fresh = download(proto)
    assert len(fresh) == 3


def test_an_abandoned_download_is_forgotten_after_its_timeout():
    proto = machine()
    proto.handle(decoded(request_list()), 0)
    proto.tick(FAST.download_timeout_us)
    assert proto.counters["downloads_abandoned"] == 1


def test_no_mission_downloads_as_no_items_and_fence_lists_are_empty():
    proto = machine(mission=None)
    assert download(proto) == []
    out = proto.handle(decoded(request_list(A.MAV_MISSION_TYPE_FENCE)), 0)
    assert messages(out)[0].count == 0 and messages(out)[0].mission_type == A.MAV_MISSION_TYPE_FENCE


def test_clear_is_refused_while_the_guard_objects_and_the_mission_stays():
    proto = machine(clear_guard=lambda: "vehicle armed, disarm first")
    out = proto.handle(decoded(A.MAVLink_mission_clear_all_message(1, 1, 0)), 0)
    assert messages(out)[0].type == A.MAV_MISSION_DENIED
    assert "armed" in notes(out)[0].text
    assert proto.mission is PAPER and proto.take_update() is None


@pytest.mark.parametrize("how", ["clear_all", "count_0", "home_only"])
def test_clear_hands_over_no_mission(how):
    proto = machine()
    if how == "clear_all":
        out = proto.handle(decoded(A.MAVLink_mission_clear_all_message(1, 1, A.MAV_MISSION_TYPE_ALL)), 0)
    elif how == "count_0":
        out = proto.handle(decoded(count_msg(0)), 0)
    else:
        proto.handle(decoded(count_msg(1)), 0)
        out = proto.handle(decoded(mission_items([])[0]), 0)
    assert [m.type for m in messages(out) if m.get_type() == "MISSION_ACK"] == [A.MAV_MISSION_ACCEPTED]
    update = proto.take_update()
    assert update.mission is None and update.item_count == 0
    assert proto.mission is None and proto.item_count == 0


def test_set_current_steers_to_the_item_and_queues_the_leg():
    proto = machine()
    out = proto.handle(decoded(A.MAVLink_mission_set_current_message(1, 1, 3)), 0)
    assert types(out) == ["MISSION_CURRENT"] and messages(out)[0].seq == 3 and messages(out)[0].total == 4
    assert proto.take_leg_request() == 2
    assert proto.take_leg_request() is None


@pytest.mark.parametrize("seq, leg", [(0, 0), (1, 0), (3, 2)])
def test_set_current_maps_items_to_legs(seq, leg):
    proto = machine()
    assert proto.request_current(seq) is None
    assert proto.take_leg_request() == leg


@pytest.mark.parametrize("seq", [4, 5, 400])
def test_set_current_outside_the_mission_is_refused(seq):
    proto = machine()
    out = proto.handle(decoded(A.MAVLink_mission_set_current_message(1, 1, seq)), 0)
    assert "set current refused" in notes(out)[0].text
    assert messages(out)[0].seq == 1                      # unchanged: still steering to item 1
    assert proto.take_leg_request() is None and proto.refused["set_current"] == 1


def test_mission_current_follows_the_frames_and_says_complete():
    proto = machine(run_state=lambda: A.MISSION_STATE_ACTIVE)
    assert proto.observe_progress(0, False) == []
    out = proto.observe_progress(1, False)
    assert [(m.seq, m.mission_state) for m in out] == [(2, A.MISSION_STATE_ACTIVE)]
    assert proto.observe_progress(1, False) == []
    out = proto.observe_progress(2, True)
    assert [(m.seq, m.total, m.mission_state) for m in out] == [(3, 4, A.MISSION_STATE_COMPLETE)]


def test_mission_current_without_a_mission_says_so():
    msg = machine(mission=None).mission_current_message()
    assert (msg.seq, msg.total, msg.mission_state) == (0, 0xFFFF, A.MISSION_STATE_NO_MISSION)


def test_item_reached_numbers_the_item_which_is_the_waypoint():
    assert machine().item_reached_message(2).seq == 2
