"""COMMAND_LONG / COMMAND_INT: arm, disarm, mission start, set current, message requests -> COMMAND_ACK."""
import math

import pytest
from pymavlink.dialects.v20 import common as mavlink

from gcs_helpers import Bench

A = mavlink
ARM = A.MAV_CMD_COMPONENT_ARM_DISARM
START = A.MAV_CMD_MISSION_START


def command(cmd, p1=0.0, p2=0.0, target=(1, 1), confirmation=0):
    return A.MAVLink_command_long_message(target[0], target[1], cmd, confirmation, p1, p2, 0.0, 0.0, 0.0, 0.0, 0.0)


def ack_of(replies, cmd):
    acks = [m for m in replies if m.get_type() == "COMMAND_ACK"]
    assert len(acks) == 1 and acks[0].command == cmd, replies
    assert (acks[0].target_system, acks[0].target_component) == (255, 190)
    return acks[0].result


def texts(replies):
    return " | ".join(m.text for m in replies if m.get_type() == "STATUSTEXT")


def test_arm_then_disarm():
    bench = Bench.make(armed=False, mission_started=False)
    assert ack_of(bench.exchange(command(ARM, 1.0)), ARM) == A.MAV_RESULT_ACCEPTED and bench.service.armed
    assert ack_of(bench.exchange(command(ARM, 1.0)), ARM) == A.MAV_RESULT_ACCEPTED      # again: idempotent
    assert ack_of(bench.exchange(command(ARM, 0.0)), ARM) == A.MAV_RESULT_ACCEPTED and not bench.service.armed


def test_arming_without_a_mission_is_temporarily_rejected():
    bench = Bench.make(mission=None, armed=False)
    replies = bench.exchange(command(ARM, 1.0))
    assert ack_of(replies, ARM) == A.MAV_RESULT_TEMPORARILY_REJECTED and "no mission" in texts(replies)
    assert not bench.service.armed


def test_arming_runs_the_callers_check():
    bench = Bench.make(armed=False, arm_check=lambda: "no state stream")
    replies = bench.exchange(command(ARM, 1.0))
    assert ack_of(replies, ARM) == A.MAV_RESULT_TEMPORARILY_REJECTED and "no state stream" in texts(replies)


@pytest.mark.parametrize("p1", [0.5, 2.0, math.nan, -1.0])
def test_arm_disarm_with_a_bad_param1_is_denied(p1):
    bench = Bench.make(armed=False)
    assert ack_of(bench.exchange(command(ARM, p1)), ARM) == A.MAV_RESULT_DENIED
    assert not bench.service.armed


def test_mission_start_needs_arming_then_starts():
    bench = Bench.make(armed=False, mission_started=False)
    replies = bench.exchange(command(START))
    assert ack_of(replies, START) == A.MAV_RESULT_TEMPORARILY_REJECTED and "arm first" in texts(replies)
    assert not bench.service.mission_started
    bench.exchange(command(ARM, 1.0))
    replies = bench.exchange(command(START))
    assert ack_of(replies, START) == A.MAV_RESULT_ACCEPTED and bench.service.mission_started
    assert [m.mission_state for m in replies if m.get_type() == "MISSION_CURRENT"] == [A.MISSION_STATE_ACTIVE]
    assert bench.service.take_leg_request() is None      # from where the mission stands


def test_mission_start_at_an_item_queues_its_leg():
    bench = Bench.make()
    assert ack_of(bench.exchange(command(START, 2.0, 3.0)), START) == A.MAV_RESULT_ACCEPTED
    assert bench.service.take_leg_request() == 1          # item 2 (waypoint C) ends leg 1


@pytest.mark.parametrize("p1, p2", [(9.0, 0.0), (0.0, 2.0), (1.5, 0.0), (math.inf, 0.0)])
def test_mission_start_with_items_outside_or_partial_is_denied(p1, p2):
    bench = Bench.make()
    assert ack_of(bench.exchange(command(START, p1, p2)), START) == A.MAV_RESULT_DENIED
    assert bench.service.take_leg_request() is None


def test_mission_start_without_a_mission_is_temporarily_rejected():
    bench = Bench.make(mission=None, armed=True, mission_started=False)
    assert ack_of(bench.exchange(command(START)), START) == A.MAV_RESULT_TEMPORARILY_REJECTED


@pytest.mark.parametrize("seq, result, leg", [(3.0, A.MAV_RESULT_ACCEPTED, 2), (0.0, A.MAV_RESULT_ACCEPTED, 0),
                                              (4.0, A.MAV_RESULT_DENIED, None), (7.0, A.MAV_RESULT_DENIED, None),
                                              (2.5, A.MAV_RESULT_DENIED, None)])
def test_do_set_mission_current(seq, result, leg):
    bench = Bench.make()
    cmd = A.MAV_CMD_DO_SET_MISSION_CURRENT
    assert ack_of(bench.exchange(command(cmd, seq)), cmd) == result
    assert bench.service.take_leg_request() == leg


@pytest.mark.parametrize("cmd, p1, reply", [
    (A.MAV_CMD_REQUEST_MESSAGE, float(A.MAVLINK_MSG_ID_AUTOPILOT_VERSION), "AUTOPILOT_VERSION"),
    (A.MAV_CMD_REQUEST_MESSAGE, float(A.MAVLINK_MSG_ID_HOME_POSITION), "HOME_POSITION"),
    (A.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, 1.0, "AUTOPILOT_VERSION"),
    (A.MAV_CMD_GET_HOME_POSITION, 0.0, "HOME_POSITION"),
])
def test_message_requests_are_acked_then_answered(cmd, p1, reply):
    bench = Bench.make()
    bench.gcs.send(command(cmd, p1))
    replies = bench.step()
    kinds = [m.get_type() for m in replies]
    assert kinds.index("COMMAND_ACK") < kinds.index(reply)
    assert ack_of(replies, cmd) == A.MAV_RESULT_ACCEPTED


def test_a_message_that_cannot_be_requested_is_denied():
    bench = Bench.make()
    cmd = A.MAV_CMD_REQUEST_MESSAGE
    assert ack_of(bench.exchange(command(cmd, 33.0)), cmd) == A.MAV_RESULT_DENIED


def test_an_unknown_command_is_unsupported():
    bench = Bench.make()
    replies = bench.exchange(command(A.MAV_CMD_DO_SET_SERVO, 1.0))
    assert ack_of(replies, A.MAV_CMD_DO_SET_SERVO) == A.MAV_RESULT_UNSUPPORTED
    assert "not supported" in texts(replies)


def test_command_int_arms_as_command_long_does():
    bench = Bench.make(armed=False)
    msg = A.MAVLink_command_int_message(1, 1, 0, ARM, 0, 0, 1.0, 0.0, 0.0, 0.0, 0, 0, 0.0)
    assert ack_of(bench.exchange(msg), ARM) == A.MAV_RESULT_ACCEPTED and bench.service.armed


def test_a_command_for_another_system_is_ignored_and_counted():
    bench = Bench.make(armed=False)
    assert bench.exchange(command(ARM, 1.0, target=(7, 1))) == []
    assert not bench.service.armed and bench.service.refused["not_for_us"] == 1


def test_refused_commands_are_counted_by_command_and_result():
    bench = Bench.make(mission=None, armed=False)
    bench.exchange(command(ARM, 1.0))
    bench.exchange(command(A.MAV_CMD_DO_SET_SERVO))
    assert bench.service.stats()["refused"]["commands"] == {
        "MAV_CMD_COMPONENT_ARM_DISARM:MAV_RESULT_TEMPORARILY_REJECTED": 1,
        "MAV_CMD_DO_SET_SERVO:MAV_RESULT_UNSUPPORTED": 1}
