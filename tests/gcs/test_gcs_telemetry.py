"""Telemetry builders (field by field), STATUSTEXT chunking, and the rate scheduler."""
import math

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.mission import Waypoint
from firmware_iface.gcs_common import statustext_messages
from firmware_iface.gcs_telemetry import (CAPABILITIES, RATE_TABLE, RateScheduler, TelemetryRate, attitude_message,
                                          autopilot_version_message, global_position_int_message,
                                          home_position_message, local_position_ned_message,
                                          nav_controller_output_message, sys_status_message, time_boot_ms,
                                          timing_messages, velocity_ned_m_s, vfr_hud_message)
from gcs_helpers import COMMAND, HOME, TIMING, decoded, frame_info, nav_sample

A = mavlink


def wire(msg):
    """Through pack and decode, so every field is what a ground station reads (and pack cannot fail)."""
    return decoded(msg, (1, 1))


def test_velocity_rotation_of_a_level_vehicle_heading_east():
    vn, ve, vd = velocity_ned_m_s(nav_sample(roll_rad=0.0, pitch_rad=0.0, heading_rad=math.pi / 2, u_m_s=2.0,
                                             v_m_s=0.5, w_m_s=0.1))
    assert (vn, ve, vd) == pytest.approx((-0.5, 2.0, 0.1))


def test_velocity_rotation_of_a_nose_down_vehicle_adds_descent():
    _, _, vd = velocity_ned_m_s(nav_sample(roll_rad=0.0, pitch_rad=-0.1, heading_rad=0.0, u_m_s=1.5, v_m_s=0.0,
                                           w_m_s=0.0))
    assert vd == pytest.approx(1.5 * math.sin(0.1))


def test_attitude_carries_angles_and_rates_with_yaw_wrapped():
    msg = wire(attitude_message(1234, nav_sample(heading_rad=4.0)))
    assert msg.time_boot_ms == 1234
    assert (msg.roll, msg.pitch, msg.yaw) == pytest.approx((0.02, -0.05, 4.0 - 2 * math.pi), abs=1e-6)
    assert (msg.rollspeed, msg.pitchspeed, msg.yawspeed) == pytest.approx((0.001, -0.002, 0.01), abs=1e-7)


def test_global_position_has_depth_as_negative_relative_altitude():
    msg = wire(global_position_int_message(10, nav_sample(north_m=0.0, east_m=0.0, depth_m=12.345), HOME))
    assert (msg.lat, msg.lon) == (368_000_000, -1_219_000_000)
    assert msg.relative_alt == -12345 and msg.alt == -12345
    assert msg.hdg == round(math.degrees(0.3) * 100)


def test_global_position_north_of_home_is_north_in_degrees():
    msg = wire(global_position_int_message(10, nav_sample(north_m=111.0, east_m=0.0), HOME))
    assert msg.lat - 368_000_000 == pytest.approx(111.0 / HOME.m_per_deg_lat * 1e7, abs=1)


def test_local_position_is_ned_with_depth_down():
    msg = wire(local_position_ned_message(10, nav_sample()))
    assert (msg.x, msg.y, msg.z) == pytest.approx((100.0, 20.0, 12.0))


def test_vfr_hud_reports_speed_through_water_heading_throttle_and_altitude():
    msg = wire(vfr_hud_message(nav_sample(heading_rad=-0.1), COMMAND, HOME, 1500.0))
    assert msg.airspeed == pytest.approx(1.5) and msg.heading == 354
    assert msg.throttle == 50 and msg.alt == pytest.approx(-12.0)


def test_nav_controller_output_maps_the_paper_quantities():
    info = frame_info(d1_m=20.0, d2_m=-1.5, psi_com_rad=-0.5, psi0_rad=math.pi / 2, theta_com_rad=-0.1)
    msg = wire(nav_controller_output_message(nav_sample(), info, Waypoint(100.0, 320.0, 12.0)))
    assert msg.xtrack_error == pytest.approx(20.0) and msg.alt_error == pytest.approx(-1.5)
    assert msg.nav_bearing == round(360 - math.degrees(0.5)) and msg.target_bearing == 90
    assert msg.nav_pitch == pytest.approx(math.degrees(-0.1), abs=1e-4)
    assert msg.wp_dist == 300 and msg.aspd_error == pytest.approx(0.0)


def test_wp_dist_saturates_instead_of_failing_to_pack():
    msg = wire(nav_controller_output_message(nav_sample(), frame_info(), Waypoint(100_000.0, 0.0, 0.0)))
    assert msg.wp_dist == 65535


def test_builders_survive_non_finite_records():
    bad = nav_sample(north_m=math.nan, heading_rad=math.inf, u_m_s=math.nan)
    for msg in (attitude_message(0, bad), global_position_int_message(0, bad, HOME), local_position_ned_message(0, bad),
                vfr_hud_message(bad, COMMAND, HOME, 1500.0),
                nav_controller_output_message(bad, frame_info(psi_com_rad=math.nan), None)):
        wire(msg)
    assert wire(global_position_int_message(0, bad, HOME)).hdg == 65535


def test_sys_status_health_follows_failsafe_and_has_no_battery():
    ok = wire(sys_status_message(healthy=True, load_permille=400.0, drop_rate_cpercent=12.0, errors_comm=3,
                                 refused_inputs=70_000))
    assert ok.onboard_control_sensors_health == ok.onboard_control_sensors_present != 0
    assert ok.onboard_control_sensors_present & A.MAV_SYS_STATUS_SENSOR_EXTERNAL_GROUND_TRUTH
    assert (ok.load, ok.drop_rate_comm, ok.errors_comm, ok.errors_count1) == (400, 12, 3, 65535)
    assert (ok.voltage_battery, ok.current_battery, ok.battery_remaining) == (65535, -1, -1)
    bad = wire(sys_status_message(healthy=False, load_permille=0, drop_rate_cpercent=0, errors_comm=0,
                                  refused_inputs=0))
    assert bad.onboard_control_sensors_health == 0


def test_executive_timing_goes_out_as_named_values():
    out = [wire(m) for m in timing_messages(5, TIMING)]
    values = {m.name: m.value for m in out}
    assert values == {"EX_JIT_P50": 12.0, "EX_JIT_P99": 80.0, "EX_JIT_MAX": 150.0, "EX_CPU_P50": 200.0,
                      "EX_CPU_MAX": 900.0, "EX_FRAMES": 40, "EX_OVERRUN": 1, "EX_SKIPS": 0}
    assert all(len(name) <= 10 for name in values)


def test_home_position_and_autopilot_version():
    home = wire(home_position_message(HOME, 7))
    assert (home.latitude, home.longitude, home.altitude) == (368_000_000, -1_219_000_000, 0)
    version = wire(autopilot_version_message())
    assert version.capabilities == CAPABILITIES
    assert version.capabilities & A.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE     # all REAL32: both coincide
    assert not version.capabilities & A.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST
    assert version.capabilities & A.MAV_PROTOCOL_CAPABILITY_MISSION_INT


def test_time_boot_wraps_like_the_uint32_field():
    assert time_boot_ms(5_000_000, 1_000_000) == 4000
    assert time_boot_ms((1 << 32) * 1000 + 3000, 0) == 3


@pytest.mark.parametrize("length, chunks", [(10, 1), (50, 1), (51, 2), (100, 3), (120, 3), (199, 4), (500, 4)])
def test_statustext_chunks_reassemble_to_the_text(length, chunks):
    text = "".join(chr(ord("a") + i % 26) for i in range(length))
    out = [wire(m) for m in statustext_messages(A.MAV_SEVERITY_ERROR, text, 7)]
    assert len(out) == chunks
    joined = "".join(m.text for m in out)
    assert joined == text if length < 200 else joined.endswith("...") and len(joined) == 199
    if chunks > 1:
        assert {m.id for m in out} == {7} and [m.chunk_seq for m in out] == list(range(chunks))
    else:
        assert out[0].id == 0


def test_statustext_replaces_non_ascii():
    assert wire(statustext_messages(6, "ψ' = 28°", 1)[0]).text == "?' = 28?"


def _run(scheduler, times):
    counts = {}
    for t in times:
        for name in scheduler.due(t):
            counts[name] = counts.get(name, 0) + 1
    return counts


def test_rates_at_2_hz_frames_with_jitter_meet_every_2_hz_row():
    times = [k * 500_000 + (-400 if k % 2 else 300) for k in range(1, 41)]     # 20 s of jittered frames
    counts = _run(RateScheduler(), times)
    assert counts["ATTITUDE"] == 40 and counts["NAV_CONTROLLER_OUTPUT"] == 40
    assert counts["HEARTBEAT"] == 20 and counts["SYS_STATUS"] == 20
    assert counts["HOME_POSITION"] in (4, 5)          # 19.5 s at one per 5 s


def test_rates_hold_when_called_far_faster_than_real_time():
    counts = _run(RateScheduler(), range(0, 10_000_000, 2_000))      # called every 2 ms for 10 s
    assert counts["ATTITUDE"] == pytest.approx(20, abs=1) and counts["HEARTBEAT"] == pytest.approx(10, abs=1)


def test_a_gap_sends_a_late_row_once_without_a_burst():
    sched = RateScheduler([TelemetryRate("X", 1_000_000, "")])
    assert sched.due(0) == ["X"]
    assert sched.due(10_000_000) == ["X"]
    assert sched.due(10_000_001) == []
    assert sched.due(11_000_000) == ["X"]


def test_every_rate_row_is_named_once_and_positive():
    names = [r.name for r in RATE_TABLE]
    assert len(names) == len(set(names)) and all(r.period_us > 0 for r in RATE_TABLE)
