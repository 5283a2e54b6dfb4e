"""Real-time sensor mode end to end: two real processes on the wall clock over real UDP sockets.

The simulator sends each sample when it falls due (not batched at the boundaries as in lockstep), the
autopilot navigates on its own clock, and the estimate it flies on is as good as lockstep's on the same
samples. Timing bounds are loose (the machine is shared): medians and wide margins, never microseconds.
"""
import dataclasses
import json
import statistics

import pytest
from pymavlink import mavutil

from firmware_iface.hil_contract import SIMULATOR_COMPONENT_ID
from hil_sim.run_folder import build_metrics
from hil_sim.run_hil import run_two_process
from hil_sim.run_inproc import AutopilotSetup
from hil_sim.scenario import load_scenario
from hil_sim.sensor_presets import SURVEY

pytestmark = pytest.mark.slow

DURATION_S = 12.0


def _sent_times(tlog):
    """(wall s, message) of what the simulator sent, from its .tlog (it also records what it received)."""
    conn = mavutil.mavlink_connection(str(tlog), dialect="common")
    out = []
    while (msg := conn.recv_match()) is not None:
        if msg.get_srcComponent() == SIMULATOR_COMPONENT_ID:
            out.append((msg._timestamp, msg))
    return out


def test_realtime_sensor_run_sends_samples_as_they_fall_due_and_navigates_like_lockstep(tmp_path):
    scenario = dataclasses.replace(load_scenario("paper-current"), time_limit_s=DURATION_S)
    setup = AutopilotSetup(sensors=SURVEY, sensor_seed=1)
    rt = run_two_process(scenario, setup, link="udp", out_dir=tmp_path / "rt", realtime=True,
                         scenario_ref="paper-current")
    ls = run_two_process(scenario, setup, link="udp", out_dir=tmp_path / "ls", realtime=False,
                         scenario_ref="paper-current")
    ap = json.loads((tmp_path / "rt" / "autopilot_stats.json").read_text())
    sim = json.loads((tmp_path / "rt" / "sim_stats.json").read_text())
    assert ap["mode"] == "realtime" and sim["mode"] == "realtime" and sim["sensors"]["suite"] == "survey"
    nav = ap["navigation"]
    assert nav["sensor_refused"] == {} and nav["sensor_samples_dropped"] == 0
    assert nav["nav_failsafe_frames"] == 0 and ap["failsafe"]["firmware_entries"] == 0
    # 20 Hz AHRS, 10 Hz depth over 12 s (a sample lost on loopback is allowed, not a batch)
    assert nav["sensor_decoded"]["ATTITUDE"] >= 0.95 * 20 * DURATION_S
    assert nav["sensor_decoded"]["SCALED_PRESSURE"] >= 0.95 * 10 * DURATION_S
    assert nav["fixes_accepted"] >= 5
    assert nav["realtime"]["samples_offered"] >= 0.95 * 35 * DURATION_S
    # every step with a due sample sent on its own (at 20 Hz AHRS: at least 20 per second)
    assert sim["counters"]["sample_sends"] >= 0.95 * 20 * DURATION_S - 2 * DURATION_S

    # On the wire: ATTITUDE about every 50 ms of wall time (lockstep would send each window's in one burst);
    # a USBL fix leaves its latency (0.3 s) after its measurement time.
    sent = _sent_times(tmp_path / "rt" / "hil_sim.tlog")
    att = [t for t, m in sent if m.get_type() == "ATTITUDE"]
    assert 0.035 <= statistics.median(b - a for a, b in zip(att, att[1:])) <= 0.065
    boundaries = [(t, m.time_usec) for t, m in sent if m.get_type() == "ODOMETRY" and m.quality == 0]
    wall0, sim0_us = boundaries[0]
    delays = [t - (wall0 + (m.time_usec - sim0_us) / 1e6) for t, m in sent
              if m.get_type() == "GPS_INPUT" and m.gps_id == 0]
    assert len(delays) >= 4 and 0.2 <= statistics.median(delays) <= 0.5

    # The answers carry the estimate's time on the simulator's clock: the control latency the simulator
    # measures is the autopilot's compute and the link, not a sample period or an offset between clocks.
    assert sim["control_latency_us"]["count"] >= 18
    assert 0 <= sim["control_latency_us"]["p50"] <= 50_000

    # Same samples, same filter: the navigation error (estimate - truth at the frames' times) as lockstep's.
    m_rt, m_ls = build_metrics(rt)["navigation"], build_metrics(ls)["navigation"]
    assert m_rt["horizontal_error_m"]["rms"] == pytest.approx(m_ls["horizontal_error_m"]["rms"], abs=0.15)
    assert m_rt["depth_error_m"]["rms"] == pytest.approx(m_ls["depth_error_m"]["rms"], abs=0.03)
    assert m_rt["heading_error_deg"]["rms"] == pytest.approx(m_ls["heading_error_deg"]["rms"], abs=0.1)


def test_link_loss_in_realtime_sensor_mode_fails_safe_after_the_sensor_timeout_and_recovers(tmp_path):
    scenario = dataclasses.replace(load_scenario("paper-current"), time_limit_s=8.0)
    mute_at_s, mute_for_s = 2.0, 2.5
    run_two_process(scenario, AutopilotSetup(sensors=SURVEY), link="udp", out_dir=tmp_path, realtime=True,
                    scenario_ref="paper-current",
                    sim_args=("--mute-at-s", str(mute_at_s), "--mute-for-s", str(mute_for_s)))
    ap = json.loads((tmp_path / "autopilot_stats.json").read_text())
    sim = json.loads((tmp_path / "sim_stats.json").read_text())
    (mute_start,) = [e for e in sim["events"] if e["event"] == "mute_start"]
    (mute_end,) = [e for e in sim["events"] if e["event"] == "mute_end"]
    (enter,) = [e for e in ap["events"] if e["event"] == "failsafe_enter"]
    (leave,) = [e for e in ap["events"] if e["event"] == "failsafe_exit"]
    assert ap["failsafe"]["firmware_entries"] == 1 and ap["failsafe"]["firmware_exits"] == 1
    assert sim["counters"]["samples_muted"] > 0
    # no AHRS sample for NAV_SENS_TOUT_S (1.5 s) -> ahrs_lost at the next frame (CLOCK_MONOTONIC is system-wide)
    engaged_after_s = (enter["wall_ns"] - mute_start["wall_ns"]) / 1e9
    assert 1.5 - 0.06 <= engaged_after_s <= 1.5 + 0.5 + 0.3
    left_after_s = (leave["wall_ns"] - mute_end["wall_ns"]) / 1e9
    assert 0.0 <= left_after_s <= 0.5 + 0.3
