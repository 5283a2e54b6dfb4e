"""Serial bandwidth budget: real frame sizes, 10 bits a byte, refusals that say what to lower."""
import pytest
from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.bandwidth import (
    AUTOPILOT_TO_SIM,
    SIM_TO_AUTOPILOT,
    BandwidthError,
    Stream,
    budget,
    check_budget,
    hil_streams,
)


def test_frame_sizes_are_the_full_encoded_mavlink2_frames():
    sizes = {s.name: s.frame_bytes for s in hil_streams()}
    header_and_crc = 10 + 2
    assert sizes["ODOMETRY"] == header_and_crc + mavlink.MAVLink_odometry_message.unpacker.size
    assert sizes["HIL_STATE_QUATERNION"] == header_and_crc + mavlink.MAVLink_hil_state_quaternion_message.unpacker.size
    assert (sizes["HIL_ACTUATOR_CONTROLS"]
            == header_and_crc + mavlink.MAVLink_hil_actuator_controls_message.unpacker.size)
    assert sizes["HEARTBEAT (autopilot)"] == sizes["HEARTBEAT (simulator)"] == header_and_crc + 9
    assert sizes["ODOMETRY"] == 245


def test_signing_adds_thirteen_bytes_to_every_frame():
    plain = {s.name: s.frame_bytes for s in hil_streams()}
    signed = {s.name: s.frame_bytes for s in hil_streams(signed=True)}
    assert all(signed[name] == plain[name] + 13 for name in plain)


def test_a_byte_costs_ten_bits_on_an_8n1_line():
    report = budget([Stream("X", SIM_TO_AUTOPILOT, 100, 10.0)], 10_000)
    assert report.line_bytes_per_s == 1000
    assert report.directions[0].fraction == pytest.approx(1.0)


def test_the_full_real_time_loop_fits_at_115200_baud():
    report = check_budget(hil_streams(), 115200)
    loads = {d.direction: d for d in report.directions}
    assert loads[SIM_TO_AUTOPILOT].bytes_per_s == pytest.approx(20 * 245 + 20 * 76 + 21)
    assert loads[SIM_TO_AUTOPILOT].fraction < 0.80
    assert loads[AUTOPILOT_TO_SIM].bytes_per_s == pytest.approx(2 * 93 + 21)


def test_a_20_hz_state_stream_at_57600_is_refused_with_what_to_lower():
    with pytest.raises(BandwidthError) as excinfo:
        check_budget(hil_streams(), 57600)
    message = str(excinfo.value)
    assert "sim->autopilot" in message and "57600" in message and "80%" in message
    assert "lower the ODOMETRY rate from 20 Hz to at most 12.5 Hz" in message
    assert "115200" in message


def test_at_9600_even_a_2_hz_stream_needs_every_stream_lowered():
    with pytest.raises(BandwidthError) as excinfo:
        check_budget(hil_streams(state_rate_hz=10.0, global_rate_hz=10.0), 9600)
    assert "scale every sim->autopilot stream down" in str(excinfo.value)


def test_lockstep_one_sample_per_frame_fits_even_at_9600():
    report = check_budget(hil_streams(state_rate_hz=2.0, global_rate_hz=2.0), 9600)
    assert report.worst_fraction < 0.80


def test_suggested_rate_really_fits():
    with pytest.raises(BandwidthError):
        check_budget(hil_streams(state_rate_hz=20.0, global_rate_hz=20.0), 57600)
    check_budget(hil_streams(state_rate_hz=12.5, global_rate_hz=20.0), 57600)
    with pytest.raises(BandwidthError):
        check_budget(hil_streams(state_rate_hz=12.6, global_rate_hz=20.0), 57600)


def test_zero_rate_leaves_a_stream_out_and_bad_rates_are_refused():
    names = {s.name for s in hil_streams(global_rate_hz=0.0)}
    assert "HIL_STATE_QUATERNION" not in names
    with pytest.raises(ValueError, match="state_rate_hz"):
        hil_streams(state_rate_hz=-1.0)
    with pytest.raises(ValueError, match="baud"):
        budget(hil_streams(), 0)


def test_budget_table_renders_one_row_per_stream():
    table = check_budget(hil_streams(), 115200).to_markdown()
    assert table.count("| sim->autopilot |") == 4 and table.count("| autopilot->sim |") == 3


def test_lockstep_over_a_real_line_is_capped_by_the_baud_rate():
    from firmware_iface.bandwidth import lockstep_speed_limit

    # 245 B ODOMETRY + 76 B HIL_STATE_QUATERNION per 0.5 s simulated, against 80 % of 11520 B/s
    assert lockstep_speed_limit(115200) == pytest.approx(0.8 * 11520 / (321 * 2))
    assert lockstep_speed_limit(115200, with_global_state=False) == pytest.approx(0.8 * 11520 / (245 * 2))
    assert lockstep_speed_limit(115200) < 100 < lockstep_speed_limit(921600)
