"""Modes: the HEARTBEAT's PX4 layout and every client's way of asking for a mode (tables of request -> mode)."""
import math

import pytest
from gcs_helpers import Bench
from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.gcs_modes import (
    mode_from_do_set_mode,
    mode_from_set_mode,
    mode_from_standard,
)
from firmware_iface.gcs_telemetry import extended_sys_state_message
from firmware_iface.hil_commands import (
    AutopilotMode,
    autopilot_heartbeat,
    autopilot_mode_of,
    custom_mode_of,
)

A = mavlink
M = AutopilotMode
CUSTOM, ARMED = A.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, A.MAV_MODE_FLAG_SAFETY_ARMED


@pytest.mark.parametrize("mode, main, sub", [(M.STANDBY, 4, 1), (M.MISSION, 4, 4), (M.HOLD, 4, 3),
                                             (M.FAILSAFE, 4, 5), (M.SURFACE, 4, 5), (M.COMPLETE, 4, 4)])
def test_custom_mode_is_px4s_main_and_sub_mode_with_the_contract_number_in_the_low_byte(mode, main, sub):
    value = custom_mode_of(mode)
    assert (value >> 16 & 0xFF, value >> 24 & 0xFF, value & 0xFFFF) == (main, sub, int(mode))
    assert autopilot_mode_of(autopilot_heartbeat(mode, armed=False).custom_mode) == mode


@pytest.mark.parametrize("params, mode", [
    ((CUSTOM | ARMED, 4, 4), M.MISSION),             # MAVSDK start_mission (armed)
    ((CUSTOM, 4, 3), M.HOLD),                        # MAVSDK pause_mission / hold
    ((CUSTOM | ARMED | 32, 4, 5), M.SURFACE),        # MAVSDK return_to_launch, HIL flag set
    ((CUSTOM, 3, 0), M.MISSION),                     # MAVProxy "mode AUTO" (ArduSub's number)
    ((CUSTOM, 16, 0), M.HOLD), ((CUSTOM, 2, 0), M.HOLD), ((CUSTOM, 9, 0), M.SURFACE),
    ((CUSTOM, float(custom_mode_of(M.HOLD)), 0), M.HOLD),          # a whole custom_mode in param2
])
def test_do_set_mode_in_each_clients_form(params, mode):
    assert mode_from_do_set_mode(params) == (mode, None)


@pytest.mark.parametrize("params, text", [
    ((0, 4, 4), "CUSTOM_MODE_ENABLED"), ((CUSTOM, 4, 2), "PX4 mode 4/2"), ((CUSTOM, 1, 0), "custom mode 1"),
    ((CUSTOM, 3, 7), "PX4 mode 3/7"), ((CUSTOM, math.nan, 0), "whole numbers"), ((CUSTOM, -1, 0), "whole numbers"),
])
def test_a_mode_the_vehicle_has_not_is_refused_with_a_reason(params, text):
    mode, reason = mode_from_do_set_mode(params)
    assert mode is None and text in reason


@pytest.mark.parametrize("base, custom, mode", [(CUSTOM, custom_mode_of(M.MISSION), M.MISSION),
                                                (CUSTOM | ARMED, 16, M.HOLD), (0, 3, None)])
def test_set_mode_message(base, custom, mode):
    assert mode_from_set_mode(base, custom)[0] == mode


@pytest.mark.parametrize("standard, mode", [(A.MAV_STANDARD_MODE_MISSION, M.MISSION),
                                            (A.MAV_STANDARD_MODE_CRUISE, M.HOLD),
                                            (A.MAV_STANDARD_MODE_SAFE_RECOVERY, M.SURFACE),
                                            (A.MAV_STANDARD_MODE_POSITION_HOLD, None),
                                            (A.MAV_STANDARD_MODE_LAND, None)])
def test_standard_modes(standard, mode):
    assert mode_from_standard(float(standard))[0] == mode


@pytest.mark.parametrize("mode, landed", [(M.MISSION, A.MAV_LANDED_STATE_IN_AIR), (M.HOLD, A.MAV_LANDED_STATE_IN_AIR),
                                          (M.STANDBY, A.MAV_LANDED_STATE_ON_GROUND),
                                          (M.SURFACE, A.MAV_LANDED_STATE_ON_GROUND),
                                          (M.FAILSAFE, A.MAV_LANDED_STATE_ON_GROUND),
                                          (M.COMPLETE, A.MAV_LANDED_STATE_ON_GROUND)])
def test_landed_state_says_under_way_while_the_laws_steer(mode, landed):
    assert extended_sys_state_message(mode).landed_state == landed


def command(cmd, *p):
    p = list(p) + [0.0] * (7 - len(p))
    return A.MAVLink_command_long_message(1, 1, cmd, 0, *p)


def ack(replies, cmd):
    return [m.result for m in replies if m.get_type() == "COMMAND_ACK" and m.command == cmd][0]


def test_mission_mode_needs_a_mission_and_starts_it_even_while_disarmed():
    bench = Bench.make(mission=None, armed=False, mission_started=False)
    replies = bench.exchange(command(A.MAV_CMD_DO_SET_MODE, CUSTOM, 4, 4))
    assert ack(replies, A.MAV_CMD_DO_SET_MODE) == A.MAV_RESULT_TEMPORARILY_REJECTED
    bench = Bench.make(armed=False, mission_started=False)
    replies = bench.exchange(command(A.MAV_CMD_DO_SET_MODE, CUSTOM, 4, 4))
    assert ack(replies, A.MAV_CMD_DO_SET_MODE) == A.MAV_RESULT_ACCEPTED
    assert bench.service.mission_started and bench.service.mode_request == M.MISSION and not bench.service.armed


def test_hold_and_surface_are_selected_and_a_refused_set_mode_message_is_told():
    bench = Bench.make()
    bench.exchange(command(A.MAV_CMD_DO_SET_STANDARD_MODE, A.MAV_STANDARD_MODE_CRUISE))
    assert bench.service.mode_request == M.HOLD
    replies = bench.exchange(A.MAVLink_set_mode_message(1, CUSTOM, 9))
    assert bench.service.mode_request == M.SURFACE and "mode SURFACE selected" in [m.text for m in replies]
    replies = bench.exchange(A.MAVLink_set_mode_message(1, CUSTOM, 1))
    assert bench.service.mode_request == M.SURFACE and any("custom mode 1" in m.text for m in replies)


@pytest.mark.parametrize("p, result", [((0, 0, 0, 0, 36.8, -121.9, 0.0), A.MAV_RESULT_ACCEPTED),
                                       ((0, 0, 0, 0, 36.801, -121.9, 0.0), A.MAV_RESULT_DENIED),
                                       ((1, 0, 0, 0, 0, 0, 0), A.MAV_RESULT_DENIED),
                                       ((0, 0, 0, 0, math.nan, 0, 0), A.MAV_RESULT_DENIED)])
def test_set_home_accepts_only_the_vehicles_own_home(p, result):
    bench = Bench.make()
    assert ack(bench.exchange(command(A.MAV_CMD_DO_SET_HOME, *p)), A.MAV_CMD_DO_SET_HOME) == result
