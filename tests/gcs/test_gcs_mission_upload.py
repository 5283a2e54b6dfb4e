"""Mission upload as a state machine: every bad input gets its ACK or re-request, and the mission in force
is never lost or half-replaced."""
import math

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.mission import MAX_WAYPOINTS
from firmware_iface.gcs_mission import MissionProtocol
from gcs_helpers import (FAST, GCS_ID, HOME, OTHER, OTHER_POINTS, PAPER, ack_msg, count_msg, decoded, home_item,
                         messages, mission_items, notes, types, waypoint_item)

A = mavlink


def machine(mission=PAPER, **kwargs):
    return MissionProtocol(HOME, mission, system_id=1, component_id=1, config=FAST, **kwargs)


def upload(proto, items, now_us=0, src=GCS_ID):
    """Drive a well-behaved upload: COUNT, then each requested item. Returns every output."""
    out = proto.handle(decoded(count_msg(len(items)), src), now_us)
    log = list(out)
    while True:
        requests = [m for m in messages(out) if m.get_type() in ("MISSION_REQUEST_INT", "MISSION_REQUEST")]
        if not requests:
            return log
        out = proto.handle(decoded(items[requests[-1].seq], src), now_us)
        log += out


def acks(out):
    return [m.type for m in messages(out) if m.get_type() == "MISSION_ACK"]


def assert_points_close(mission, points, tol_m=0.02):
    assert len(mission.waypoints) == len(points)
    for wp, p in zip(mission.waypoints, points):
        assert max(abs(a - b) for a, b in zip(wp.as_tuple(), p)) < tol_m


def test_a_good_upload_requests_every_item_in_order_and_hands_the_mission_over():
    proto = machine()
    out = upload(proto, mission_items(OTHER_POINTS))
    requested = [m.seq for m in messages(out) if m.get_type() == "MISSION_REQUEST_INT"]
    assert requested == [0, 1, 2, 3]
    assert acks(out) == [A.MAV_MISSION_ACCEPTED]
    update = proto.take_update()
    assert_points_close(update.mission, OTHER_POINTS)
    assert update.item_count == 4 and update.source == GCS_ID
    assert proto.take_update() is None
    assert proto.mission is update.mission


def _nan_z(items):
    items[2] = waypoint_item(2, (300.0, 0.0, 30.0), z=math.nan)


def _legacy_nan_lat(items):
    items[2] = waypoint_item(2, (300.0, 0.0, 30.0), legacy=True, x=math.nan)


def _legacy_inf_lon(items):
    items[2] = waypoint_item(2, (300.0, 0.0, 30.0), legacy=True, y=math.inf)


def _lat_out_of_range(items):
    items[1] = waypoint_item(1, (0.0, 0.0, 5.0), x=910_000_000)


def _unsupported_command(items):
    items[2] = waypoint_item(2, (300.0, 0.0, 30.0), command=A.MAV_CMD_NAV_LOITER_UNLIM)


def _terrain_frame(items):
    items[3] = waypoint_item(3, (300.0, 300.0, 40.0), frame=A.MAV_FRAME_GLOBAL_TERRAIN_ALT)


def _local_frame(items):
    items[3] = waypoint_item(3, (300.0, 300.0, 40.0), frame=A.MAV_FRAME_LOCAL_NED)


def _hold_time(items):
    items[2] = waypoint_item(2, (300.0, 0.0, 30.0), param1=-5.0)    # a negative hold (a hold is flown)


def _no_autocontinue(items):
    items[2] = waypoint_item(2, (300.0, 0.0, 30.0), autocontinue=0)


def _above_surface(items):
    items[2] = waypoint_item(2, (300.0, 0.0, -3.0))


def _far_north(items):
    items[2] = waypoint_item(2, (20_000.0, 0.0, 30.0))


def _far_east(items):
    items[2] = waypoint_item(2, (300.0, -20_000.0, 30.0))


def _zero_length_leg(items):
    items[3] = waypoint_item(3, (300.0, 0.0, 30.0))      # same point as item 2


def _steep_leg(items):
    items[2] = waypoint_item(2, (10.0, 0.0, 60.0))


def _home_unsupported(items):
    items[0] = home_item(command=A.MAV_CMD_NAV_TAKEOFF)


def _home_nan(items):
    items[0] = home_item(z=math.nan)


BAD_UPLOADS = [
    # (case, change to the paper mission's items, expected MISSION_ACK, text the note must hold)
    ("non-finite altitude", _nan_z, A.MAV_MISSION_INVALID_PARAM7, "item 2"),
    ("legacy NaN latitude", _legacy_nan_lat, A.MAV_MISSION_INVALID_PARAM5_X, "item 2: latitude"),
    ("legacy infinite longitude", _legacy_inf_lon, A.MAV_MISSION_INVALID_PARAM6_Y, "item 2: longitude"),
    ("latitude beyond 90", _lat_out_of_range, A.MAV_MISSION_INVALID_PARAM5_X, "item 1"),
    ("loiter command", _unsupported_command, A.MAV_MISSION_UNSUPPORTED, "command 17"),
    ("terrain frame", _terrain_frame, A.MAV_MISSION_UNSUPPORTED_FRAME, "frame 10"),
    ("local frame", _local_frame, A.MAV_MISSION_UNSUPPORTED_FRAME, "frame 1"),
    ("hold time", _hold_time, A.MAV_MISSION_INVALID_PARAM1, "hold time"),
    ("autocontinue 0", _no_autocontinue, A.MAV_MISSION_INVALID, "autocontinue"),
    ("above the surface", _above_surface, A.MAV_MISSION_INVALID_PARAM7, "above the surface"),
    ("20 km north", _far_north, A.MAV_MISSION_INVALID_PARAM5_X, "north"),
    ("20 km west", _far_east, A.MAV_MISSION_INVALID_PARAM6_Y, "east"),
    ("zero-length leg", _zero_length_leg, A.MAV_MISSION_INVALID, "leg 1"),
    ("leg steeper than 45 deg", _steep_leg, A.MAV_MISSION_INVALID, "path angle"),
    ("home as takeoff", _home_unsupported, A.MAV_MISSION_UNSUPPORTED, "item 0"),
    ("home altitude NaN", _home_nan, A.MAV_MISSION_INVALID_PARAM7, "item 0"),
]


@pytest.mark.parametrize("case, change, code, text", BAD_UPLOADS, ids=[c[0] for c in BAD_UPLOADS])
def test_a_bad_item_is_refused_with_its_code_and_the_mission_in_force_stays(case, change, code, text):
    proto = machine(OTHER)
    items = mission_items([wp.as_tuple() for wp in PAPER.waypoints])
    change(items)
    out = upload(proto, items)
    assert acks(out) == [code]
    assert any(text in n.text and "previous mission kept" in n.text for n in notes(out)), notes(out)
    assert proto.mission is OTHER
    assert proto.take_update() is None
    assert not proto.uploading
    assert proto.refused[mavlink.enums["MAV_MISSION_RESULT"][code].name] == 1


def test_one_waypoint_is_not_a_mission():
    proto = machine()
    out = upload(proto, mission_items([(10.0, 0.0, 5.0)]))
    assert acks(out) == [A.MAV_MISSION_INVALID]
    assert proto.mission is PAPER


def test_more_items_than_the_limit_get_no_space_at_once():
    proto = machine()
    out = proto.handle(decoded(count_msg(MAX_WAYPOINTS + 2)), 0)
    assert types(out) == ["MISSION_ACK"] and acks(out) == [A.MAV_MISSION_NO_SPACE]
    assert not proto.uploading and proto.mission is PAPER


def test_the_limit_itself_is_accepted():
    proto = machine()
    points = [(10.0 * i, 0.0, 5.0) for i in range(MAX_WAYPOINTS)]
    out = upload(proto, mission_items(points))
    assert acks(out) == [A.MAV_MISSION_ACCEPTED]
    assert len(proto.take_update().mission.waypoints) == MAX_WAYPOINTS


def test_an_item_beyond_the_expected_one_ends_the_upload_with_invalid_sequence():
    proto = machine()
    items = mission_items(OTHER_POINTS)
    proto.handle(decoded(count_msg(4)), 0)
    proto.handle(decoded(items[0]), 0)
    out = proto.handle(decoded(items[2]), 0)          # item 1 was requested
    assert acks(out) == [A.MAV_MISSION_INVALID_SEQUENCE]
    assert proto.mission is PAPER and not proto.uploading and proto.take_update() is None


def test_an_item_past_the_count_is_out_of_sequence():
    proto = machine()
    proto.handle(decoded(count_msg(1)), 0)
    out = proto.handle(decoded(waypoint_item(5, (0.0, 0.0, 5.0))), 0)
    assert acks(out) == [A.MAV_MISSION_INVALID_SEQUENCE]


def test_a_duplicate_item_is_answered_with_the_current_request_and_the_upload_goes_on():
    proto = machine()
    items = mission_items(OTHER_POINTS)
    proto.handle(decoded(count_msg(4)), 0)
    proto.handle(decoded(items[0]), 0)
    proto.handle(decoded(items[1]), 0)
    out = proto.handle(decoded(items[1]), 0)          # the ground station retransmitted item 1
    assert types(out) == ["MISSION_REQUEST_INT"] and messages(out)[0].seq == 2
    assert acks(proto.handle(decoded(items[2]), 0) + proto.handle(decoded(items[3]), 0)) == [A.MAV_MISSION_ACCEPTED]
    assert proto.counters["duplicate_items"] == 1
    assert_points_close(proto.take_update().mission, OTHER_POINTS)


def test_an_upload_abandoned_half_way_is_re_requested_then_cancelled_and_the_mission_stays():
    proto = machine()
    items = mission_items(OTHER_POINTS)
    proto.handle(decoded(count_msg(4)), 0)
    proto.handle(decoded(items[0]), 0)
    proto.handle(decoded(items[1]), 0)
    sent, t = [], 0
    for _ in range(FAST.max_retries + 1):
        t += FAST.item_timeout_us
        assert proto.tick(t - 1) == []                 # nothing before the timeout
        sent += proto.tick(t)
    assert [m.seq for m in messages(sent) if m.get_type() == "MISSION_REQUEST_INT"] == [2] * FAST.max_retries
    assert acks(sent) == [A.MAV_MISSION_OPERATION_CANCELLED]
    assert any("timed out" in n.text for n in notes(sent))
    assert proto.mission is PAPER and not proto.uploading and proto.take_update() is None
    assert proto.counters["re_requests"] == FAST.max_retries and proto.counters["upload_timeouts"] == 1


def test_an_answered_re_request_restarts_the_retry_budget():
    proto = machine()
    items = mission_items(OTHER_POINTS)
    t = 0
    proto.handle(decoded(count_msg(4)), t)
    for seq in range(4):
        for _ in range(FAST.max_retries):             # every item needs all its retries, yet the upload lives
            t += FAST.item_timeout_us
            assert acks(proto.tick(t)) == []
        out = proto.handle(decoded(items[seq]), t)
    assert acks(out) == [A.MAV_MISSION_ACCEPTED]


def test_the_ground_station_cancelling_mid_upload_leaves_the_mission():
    proto = machine()
    items = mission_items(OTHER_POINTS)
    proto.handle(decoded(count_msg(4)), 0)
    proto.handle(decoded(items[0]), 0)
    out = proto.handle(decoded(ack_msg(A.MAV_MISSION_OPERATION_CANCELLED)), 0)
    assert messages(out) == [] and "cancelled by the ground station" in notes(out)[0].text
    assert proto.mission is PAPER and not proto.uploading
    assert proto.tick(10 * FAST.item_timeout_us) == []     # nothing more is requested


def test_a_repeated_count_from_the_same_sender_restarts_the_upload():
    proto = machine()
    items = mission_items(OTHER_POINTS)
    proto.handle(decoded(count_msg(4)), 0)
    proto.handle(decoded(items[0]), 0)
    out = proto.handle(decoded(count_msg(4)), 0)
    assert types(out) == ["MISSION_REQUEST_INT"] and messages(out)[0].seq == 0
    assert acks(upload(proto, items)) == [A.MAV_MISSION_ACCEPTED]
    assert proto.counters["upload_restarts"] >= 1


def test_a_second_ground_station_is_denied_while_an_upload_runs():
    proto = machine()
    items = mission_items(OTHER_POINTS)
    proto.handle(decoded(count_msg(4)), 0)
    other = (254, 1)
    out = proto.handle(decoded(count_msg(3), other), 0)
    assert acks(out) == [A.MAV_MISSION_DENIED] and messages(out)[0].target_system == 254
    out = proto.handle(decoded(items[0], other), 0)
    assert acks(out) == [A.MAV_MISSION_DENIED]
    for seq in range(4):
        out = proto.handle(decoded(items[seq]), 0)
    assert acks(out) == [A.MAV_MISSION_ACCEPTED]


def test_an_item_outside_any_upload_is_refused():
    proto = machine()
    out = proto.handle(decoded(waypoint_item(1, (0.0, 0.0, 5.0))), 0)
    assert acks(out) == [A.MAV_MISSION_ERROR]
    assert proto.mission is PAPER


def test_a_lost_final_ack_is_repeated_when_the_last_item_comes_again():
    proto = machine()
    items = mission_items(OTHER_POINTS)
    upload(proto, items)
    assert proto.take_update() is not None
    out = proto.handle(decoded(items[-1]), 10)
    assert acks(out) == [A.MAV_MISSION_ACCEPTED]
    assert proto.take_update() is None                  # the mission is not handed over twice
    assert proto.counters["re_acks"] == 1


def test_the_last_item_long_after_the_ack_is_a_stray_item():
    proto = machine()
    items = mission_items(OTHER_POINTS)
    upload(proto, items)
    out = proto.handle(decoded(items[-1]), FAST.ack_memory_us + 1)
    assert acks(out) == [A.MAV_MISSION_ERROR]


def test_a_legacy_client_is_answered_with_legacy_requests():
    proto = machine()
    out = upload(proto, mission_items(OTHER_POINTS, legacy=True))
    assert types(out)[:2] == ["MISSION_REQUEST_INT", "MISSION_REQUEST"]
    assert set(types(out)[1:-1]) == {"MISSION_REQUEST"}
    assert acks(out) == [A.MAV_MISSION_ACCEPTED]
    assert_points_close(proto.take_update().mission, OTHER_POINTS, tol_m=1.0)   # float32 degrees: < 1 m


def test_absolute_frames_take_altitude_on_home_datum():
    proto = machine()
    items = mission_items(OTHER_POINTS)
    items[2] = waypoint_item(2, OTHER_POINTS[1], frame=A.MAV_FRAME_GLOBAL_INT)
    items[3] = waypoint_item(3, OTHER_POINTS[2], frame=A.MAV_FRAME_GLOBAL)
    assert acks(upload(proto, items)) == [A.MAV_MISSION_ACCEPTED]
    assert_points_close(proto.take_update().mission, OTHER_POINTS)


def test_a_home_item_away_from_the_vehicle_home_is_noted_and_ignored():
    proto = machine()
    items = mission_items(OTHER_POINTS)
    items[0] = home_item(x=round(36.81 * 1e7))         # about 1.1 km north
    out = upload(proto, items)
    assert acks(out) == [A.MAV_MISSION_ACCEPTED]
    assert any("item 0 (home)" in n.text for n in notes(out))
    assert_points_close(proto.take_update().mission, OTHER_POINTS)


def test_fence_and_rally_uploads_are_unsupported():
    proto = machine()
    out = proto.handle(decoded(count_msg(3, mission_type=A.MAV_MISSION_TYPE_FENCE)), 0)
    assert acks(out) == [A.MAV_MISSION_UNSUPPORTED] and messages(out)[0].mission_type == A.MAV_MISSION_TYPE_FENCE


def test_partial_writes_are_refused_so_no_mission_is_half_replaced():
    proto = machine()
    msg = mavlink.MAVLink_mission_write_partial_list_message(1, 1, 2, 3, 0)
    assert acks(proto.handle(decoded(msg), 0)) == [A.MAV_MISSION_UNSUPPORTED]
    assert proto.mission is PAPER
