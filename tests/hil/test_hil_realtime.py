"""Real time over real UDP: pacing, jitter reported, link loss -> failsafe -> recovery, command hold.

Timing bounds are generous (the machine is shared and its hypervisor stops it for up to ~250 ms): the
contract's figures are checked with a margin, never to the microsecond.
"""
import math
import socket

import numpy as np
import pytest

from hil_helpers import events, pid_alive, child_pids, read_json, run_cli, two_process
from hil_sim.truth_log import TruthLog

pytestmark = pytest.mark.slow

FS_TIMEOUT_S = 1.5
FRAME_S = 0.5
MARGIN_S = 0.3


def test_a_short_realtime_run_is_paced_within_two_percent_and_reports_step_and_frame_jitter(tmp_path):
    metrics = two_process("paper-current", "udp", tmp_path, realtime=True, duration_s=6.0)
    sim = read_json(tmp_path / "sim_stats.json")
    autopilot = read_json(tmp_path / "autopilot_stats.json")
    assert sim["stop_reason"] == "duration" and sim["sim_time_s"] == pytest.approx(6.0)
    assert abs(sim["pacing"]["error_fraction"]) <= 0.02
    assert sim["pacing"]["wall_s"] == pytest.approx(6.0, rel=0.02)
    for stats in (sim["step_jitter_us"], autopilot["executive"]["jitter_us"]):
        assert all(math.isfinite(stats[k]) and stats[k] >= 0 for k in ("p50", "p99", "max"))
        assert stats["p50"] <= stats["p99"] <= stats["max"]
    assert sim["step_jitter_us"]["count"] == 601
    # 2 Hz on the autopilot's own clock. Its frames are released at k * 0.5 s after its first sample; the
    # simulator's last sample and its stop heartbeat go out 6 s after the first one, within a fraction of a
    # millisecond of the autopilot's release at 6.0 s. Whether that release runs before the heartbeat is read
    # is a race, and the stop is checked before each sleep, so one more frame (6.5 s) may run: releases
    # 0 .. 6.0 s are 13, plus at most one. A late first sample (a stall at start) can cost one at the low end.
    # A drifting or double-speed clock lands far outside 11 .. 14.
    executive = autopilot["executive"]
    releases = executive["frames"] + executive["skips"]
    assert 11 <= releases <= 14
    assert metrics["link_stats"]["mode"] == "realtime" and metrics["jitter_us"] == executive["jitter_us"]
    assert sim["control_latency_us"]["count"] >= 10
    assert [pid for pid in child_pids(tmp_path) if pid_alive(pid)] == []


def test_link_loss_in_real_time_fails_safe_within_timeout_plus_a_frame_and_tracking_resumes(tmp_path):
    mute_at_s, mute_for_s = 2.0, 3.0
    two_process("paper-current", "udp", tmp_path, realtime=True, duration_s=8.0,
                sim_args=("--mute-at-s", str(mute_at_s), "--mute-for-s", str(mute_for_s)))
    sim = read_json(tmp_path / "sim_stats.json")
    autopilot = read_json(tmp_path / "autopilot_stats.json")
    (mute_start,), (mute_end,) = events(sim, "mute_start"), events(sim, "mute_end")
    (enter,), (leave,) = events(autopilot, "failsafe_enter"), events(autopilot, "failsafe_exit")
    assert autopilot["failsafe"]["entries"] == 1 and autopilot["failsafe"]["exits"] == 1
    # the last sample before the mute left up to 50 ms (20 Hz) before it; CLOCK_MONOTONIC is system-wide
    engaged_after_s = (enter["wall_ns"] - mute_start["wall_ns"]) / 1e9
    assert FS_TIMEOUT_S - 0.06 <= engaged_after_s <= FS_TIMEOUT_S + FRAME_S + MARGIN_S
    left_after_s = (leave["wall_ns"] - mute_end["wall_ns"]) / 1e9
    assert 0.0 <= left_after_s <= FRAME_S + MARGIN_S
    # what the vehicle did: propeller run down while in failsafe, driven again after it
    truth = TruthLog.from_csv(tmp_path / "truth.csv").as_dict()
    t, rpm = truth["t_s"], truth["propeller_rpm"]
    enter_t = mute_at_s + engaged_after_s
    leave_t = mute_at_s + mute_for_s + left_after_s
    in_failsafe = (t > enter_t + 0.3) & (t < leave_t)
    after = t > leave_t + 1.5
    assert rpm[in_failsafe].min() < 0.5 * rpm[t < mute_at_s].mean()
    assert rpm[after].mean() > 0.8 * rpm[t < mute_at_s].mean()
    frames = np.genfromtxt(tmp_path / "frames.csv", delimiter=",", names=True, dtype=None, encoding=None)
    assert (frames["rpm_cmd"][frames["t_s"] > mute_at_s + mute_for_s + 0.1] > 0).all()


def test_the_simulator_holds_the_last_command_then_stops_the_propeller_when_the_autopilot_is_silent(tmp_path):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as silent:
        silent.bind(("127.0.0.1", 0))
        port = silent.getsockname()[1]
        done = run_cli("hil_sim.cli_sim", "--link", f"udpout:127.0.0.1:{port}", "--realtime", "--duration-s", "3",
                       "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    sim = read_json(tmp_path / "sim_stats.json")
    (expired,) = events(sim, "command_hold_expired")
    assert sim["counters"]["hold_expiries"] == 1
    assert expired["sim_t_us"] == pytest.approx(1_500_000, abs=100_000)
    assert "planes neutral, propeller stopped" in done.stderr
    truth = TruthLog.from_csv(tmp_path / "truth.csv").as_dict()
    t, rpm = truth["t_s"], truth["propeller_rpm"]
    assert rpm[t < 1.4].min() > 0.9 * rpm[0]          # held
    assert rpm[-1] < 0.2 * rpm[0]                      # then stopped
