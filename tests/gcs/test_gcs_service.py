"""GcsService: identity, telemetry at the table's rates, events, pending changes, refusals counted."""
import json
from collections import Counter

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.params import ParamSet
from firmware_iface.codec import MavEndpoint
from firmware_iface.gcs_service import GcsService
from firmware_iface.hil_commands import AutopilotMode, autopilot_mode_of, custom_mode_of
from firmware_iface.hil_contract import DEFAULT_HOME
from firmware_iface.links_memory import memory_pair
from gcs_helpers import (COMMAND, HOME, OTHER_POINTS, PAPER, TIMING, Bench, count_msg, frame_info, mission_items,
                         nav_sample)

A = mavlink


def fly(bench, seconds, frame_us=500_000, nav=True, info=True):
    """Run `seconds` of 2 Hz frames (poll + publish); return the message counts the station received."""
    received = []
    for _ in range(int(seconds * 1e6 / frame_us)):
        bench.now_us += frame_us
        bench.service.poll(bench.now_us)
        bench.service.publish(bench.now_us, nav_sample() if nav else None, frame_info() if info else None, COMMAND,
                              TIMING)
        received += bench.gcs.poll()
    return received


def test_heartbeat_says_submarine_generic_autopilot_with_mode_and_arming():
    bench = Bench.make(armed=True, mode=AutopilotMode.MISSION)
    beats = [m for m in fly(bench, 2) if m.get_type() == "HEARTBEAT"]
    assert len(beats) == 2
    beat = beats[0]
    assert (beat.type, beat.autopilot) == (A.MAV_TYPE_SUBMARINE, A.MAV_AUTOPILOT_GENERIC)
    assert beat.custom_mode == custom_mode_of(AutopilotMode.MISSION) and beat.base_mode & A.MAV_MODE_FLAG_SAFETY_ARMED
    assert (beat.custom_mode >> 16 & 0xFF, beat.custom_mode >> 24) == (4, 4)      # PX4's AUTO / MISSION
    assert autopilot_mode_of(beat.custom_mode) == AutopilotMode.MISSION
    assert beat.base_mode & A.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED


def test_a_mode_change_sends_a_heartbeat_and_a_statustext_at_once():
    bench = Bench.make()
    bench.service.notify_mode(AutopilotMode.FAILSAFE)
    got = bench.gcs.poll()
    assert [autopilot_mode_of(m.custom_mode) for m in got if m.get_type() == "HEARTBEAT"] == [AutopilotMode.FAILSAFE]
    assert [m.landed_state for m in got if m.get_type() == "EXTENDED_SYS_STATE"] == [A.MAV_LANDED_STATE_ON_GROUND]
    assert [m.text for m in got if m.get_type() == "STATUSTEXT"] == ["mode FAILSAFE"]
    bench.service.notify_mode(AutopilotMode.FAILSAFE)
    assert bench.gcs.poll() == []                          # no repeat without a change


def test_telemetry_follows_the_rate_table():
    bench = Bench.make()
    counts = Counter(m.get_type() for m in fly(bench, 10))
    for name in ("ATTITUDE", "GLOBAL_POSITION_INT", "LOCAL_POSITION_NED", "VFR_HUD", "NAV_CONTROLLER_OUTPUT"):
        assert counts[name] == 20, name
    for name in ("HEARTBEAT", "SYS_STATUS", "MISSION_CURRENT"):
        assert counts[name] == 10, name
    assert counts["NAMED_VALUE_FLOAT"] == 5 * 10 and counts["NAMED_VALUE_INT"] == 3 * 10
    assert counts["HOME_POSITION"] == 2


def test_without_a_state_stream_only_housekeeping_goes_out():
    bench = Bench.make()
    counts = Counter(m.get_type() for m in fly(bench, 4, nav=False, info=False))
    assert counts["HEARTBEAT"] == 4 and counts["SYS_STATUS"] == 4
    assert counts["ATTITUDE"] == counts["GLOBAL_POSITION_INT"] == counts["NAV_CONTROLLER_OUTPUT"] == 0


def test_a_failsafe_frame_without_info_sends_no_navigation_output():
    bench = Bench.make()
    counts = Counter(m.get_type() for m in fly(bench, 2, info=False))
    assert counts["ATTITUDE"] == 4 and counts["NAV_CONTROLLER_OUTPUT"] == 0


def test_waypoint_reached_is_announced_as_item_reached_and_text():
    bench = Bench.make()
    bench.service.notify_waypoint_reached(1)
    got = bench.gcs.poll()
    assert [m.seq for m in got if m.get_type() == "MISSION_ITEM_REACHED"] == [1]
    assert [m.text for m in got if m.get_type() == "STATUSTEXT"] == ["reached waypoint 1 (item 1)"]
    bench.service.notify_waypoint_reached(-1)              # FrameInfo.reached_index of an ordinary frame
    assert bench.gcs.poll() == []


def test_failsafe_is_announced_once_and_marks_health_and_mission_state():
    bench = Bench.make()
    bench.service.notify_failsafe(True, "no state sample for 1.5 s")
    bench.service.notify_failsafe(True, "again")
    got = bench.gcs.poll()
    texts = [(m.severity, m.text) for m in got if m.get_type() == "STATUSTEXT"]
    assert texts == [(A.MAV_SEVERITY_CRITICAL, "FAILSAFE: no state sample for 1.5 s")]
    later = fly(bench, 1)
    status = [m for m in later if m.get_type() == "SYS_STATUS"][0]
    assert status.onboard_control_sensors_health == 0
    assert [m.mission_state for m in later if m.get_type() == "MISSION_CURRENT"] == [A.MISSION_STATE_PAUSED]
    bench.service.notify_failsafe(False)
    assert [m.text for m in bench.gcs.poll() if m.get_type() == "STATUSTEXT"] == ["failsafe cleared"]


def test_mission_current_is_sent_when_the_frame_moves_to_the_next_leg():
    bench = Bench.make()
    bench.service.publish(bench.now_us, nav_sample(), frame_info(leg_index=0), COMMAND)
    bench.gcs.poll()
    bench.now_us += 1000
    bench.service.publish(bench.now_us, nav_sample(), frame_info(leg_index=1), COMMAND)
    current = [m for m in bench.gcs.poll() if m.get_type() == "MISSION_CURRENT"]
    assert [(m.seq, m.mission_state) for m in current] == [(2, A.MISSION_STATE_ACTIVE)]


def _upload(bench, points):
    items = mission_items(points)
    replies = bench.exchange(count_msg(len(items)))
    while True:
        requests = [m for m in replies if m.get_type() == "MISSION_REQUEST_INT"]
        acks = [m for m in replies if m.get_type() == "MISSION_ACK"]
        if acks:
            return acks[0].type
        replies = bench.exchange(items[requests[-1].seq])


def test_an_uploaded_mission_waits_for_the_autopilot_and_then_drives_wp_dist():
    bench = Bench.make()
    assert _upload(bench, OTHER_POINTS) == A.MAV_MISSION_ACCEPTED
    nav = nav_sample(north_m=200.0, east_m=0.0, depth_m=10.0)
    bench.service.publish(bench.now_us + 600_000, nav, frame_info(leg_index=0), COMMAND)
    before = [m.wp_dist for m in bench.gcs.poll() if m.get_type() == "NAV_CONTROLLER_OUTPUT"]
    update = bench.service.take_mission_change()
    assert len(update.mission.waypoints) == 3 and bench.service.take_mission_change() is None
    bench.service.publish(bench.now_us + 1_200_000, nav, frame_info(leg_index=0), COMMAND)
    after = [m.wp_dist for m in bench.gcs.poll() if m.get_type() == "NAV_CONTROLLER_OUTPUT"]
    assert before == [round(((300 - 200) ** 2 + 20 ** 2) ** 0.5)]   # still the paper mission's B
    assert after == [0]                                              # the new mission's item 2 is here


def test_clear_is_denied_while_armed_and_accepted_once_disarmed():
    bench = Bench.make(armed=True)
    clear = A.MAVLink_mission_clear_all_message(1, 1, 0)
    assert [m.type for m in bench.exchange(clear) if m.get_type() == "MISSION_ACK"] == [A.MAV_MISSION_DENIED]
    assert bench.service.mission is not None and bench.service.take_mission_change() is None
    bench.exchange(A.MAVLink_command_long_message(1, 1, A.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 0, 0, 0, 0, 0, 0))
    assert [m.type for m in bench.exchange(clear) if m.get_type() == "MISSION_ACK"] == [A.MAV_MISSION_ACCEPTED]
    assert bench.service.take_mission_change().mission is None


def test_a_parameter_set_is_pending_for_the_autopilot():
    bench = Bench.make()
    replies = bench.exchange(A.MAVLink_param_set_message(1, 1, b"WP_RADIUS_M", 12.5, A.MAV_PARAM_TYPE_REAL32))
    assert [(m.param_id, m.param_value) for m in replies if m.get_type() == "PARAM_VALUE"] == [("WP_RADIUS_M", 12.5)]
    assert bench.service.take_param_change()["WP_RADIUS_M"] == 12.5
    assert bench.service.take_param_change() is None


def test_set_params_from_the_autopilot_is_broadcast():
    bench = Bench.make()
    bench.service.set_params(ParamSet.default().with_value("SPD_KP", 700.0))
    assert [m.param_id for m in bench.gcs.poll() if m.get_type() == "PARAM_VALUE"] == ["SPD_KP"]
    assert bench.service.params["SPD_KP"] == 700.0


def test_the_accept_hook_refuses_and_counts_by_reason():
    bench = Bench.make(armed=False, accept=lambda msg: None if msg.get_srcSystem() == 200 else "sysid_not_allowed")
    cmd = A.MAVLink_command_long_message(1, 1, A.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
    assert bench.exchange(cmd) == []
    assert not bench.service.armed
    assert bench.service.stats()["refused"]["link"] == {"sysid_not_allowed": 1}


def test_frames_refused_by_the_endpoint_filter_count_as_refused_inputs():
    bench = Bench.make(armed=False)
    bench.service.endpoint.frame_filter = lambda header, frame: "signing.unsigned"
    bench.exchange(A.MAVLink_command_long_message(1, 1, A.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0))
    stats = bench.service.stats()
    assert not bench.service.armed
    assert stats["refused"]["frames"] == {"signing.unsigned": 1} and stats["refused_total"] == 1


def test_a_handler_fault_is_counted_and_never_escapes(monkeypatch):
    bench = Bench.make()

    def broken(msg, now_us):
        raise RuntimeError("bug")

    monkeypatch.setattr(bench.service.parameters, "handle", broken)
    bench.exchange(A.MAVLink_param_request_list_message(1, 1))
    assert bench.service.counters["handler_exceptions"] == 1 and "bug" in bench.service.last_error


def test_unserved_messages_are_counted_by_type_and_heartbeats_by_sender():
    bench = Bench.make()
    bench.exchange(A.MAVLink_heartbeat_message(A.MAV_TYPE_GCS, A.MAV_AUTOPILOT_INVALID, 0, 0, 0, 3))
    bench.exchange(A.MAVLink_request_data_stream_message(1, 1, 0, 4, 1))
    stats = bench.service.stats()
    assert stats["ignored"] == {"REQUEST_DATA_STREAM": 1} and stats["gcs_heartbeats"] == {"255/190": 1}


def test_stats_are_json_and_total_every_refusal():
    bench = Bench.make()
    bench.exchange(A.MAVLink_param_set_message(1, 1, b"NOPE", 1.0, 9))
    bench.exchange(count_msg(500))
    stats = bench.service.stats()
    json.dumps(stats)
    assert stats["refused_total"] == 2
    assert stats["refused"]["params"] == {"unknown_name": 1}
    assert stats["refused"]["mission"] == {"MAV_MISSION_NO_SPACE": 1}
    assert stats["counters"].get("handler_exceptions", 0) == 0


@pytest.mark.parametrize("home", [HOME, DEFAULT_HOME], ids=["geo_origin", "hil_contract_home"])
def test_home_may_be_given_as_geo_origin_or_hil_contract_home(home):
    a, _ = memory_pair()
    service = GcsService(MavEndpoint(a, 1, 1), ParamSet.default(), PAPER, home)
    assert (service.home.lat_deg, service.home.lon_deg) == (36.80, -121.90)
    assert service.home.m_per_deg_lat == pytest.approx(HOME.m_per_deg_lat)
