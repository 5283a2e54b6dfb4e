"""Two real processes in lockstep, over real UDP sockets and a real pty pair: the same mission as in one
process, bit-for-bit repeatable, a complete run folder, and nothing left running afterwards."""
import socket
from concurrent.futures import ThreadPoolExecutor

import pytest
from pymavlink import mavutil

from firmware_iface.platform.frame_log import FrameLog
from hil_sim.run_hil import run_two_process
from hil_sim.run_inproc import AutopilotSetup
from hil_sim.scenario import load_scenario
from hil_sim.sensors import SensorNoise

from hil_helpers import (
    child_pids,
    inproc_metrics,
    pid_alive,
    read_json,
    tracking_differences,
    tracking_part,
    two_process,
)

pytestmark = pytest.mark.slow

# every two-process run the module compares, ("again" = a second paper-current UDP run for repeatability)
RUN_KEYS = (("paper", "udp"), ("paper", "pty"), ("paper-current", "udp"), ("paper-current", "pty"),
            ("paper-current", "udp", "again"))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Run folders of the two-process runs, made once per module: get(scenario, link[, tag]) -> (folder,
    metrics). A lockstep run keeps about one core busy (its two processes take turns), so they are started
    two at a time when the module starts."""
    with ThreadPoolExecutor(2) as pool:
        futures = {}
        for key in RUN_KEYS:
            out = tmp_path_factory.mktemp("-".join(key))
            futures[key] = (out, pool.submit(two_process, key[0], key[1], out))

        def get(*key):
            out, future = futures[key]
            return out, future.result()
        yield get


@pytest.mark.parametrize("link", ["udp", "pty"])
@pytest.mark.parametrize("scenario", ["paper", "paper-current"])
def test_two_processes_capture_the_same_waypoints_with_the_same_metrics_as_one_process(runs, scenario, link):
    out, metrics = runs(scenario, link)
    reference = inproc_metrics(scenario)
    assert metrics["link"] == link
    assert metrics["all_reached"] == reference["all_reached"]
    assert tracking_differences(metrics, reference) == []
    assert metrics["link_stats"]["messages_to_sim"] > 0 and metrics["link_stats"]["bad_crc"] == 0


@pytest.mark.parametrize("scenario", ["paper", "paper-current"])
def test_udp_and_pty_lockstep_runs_are_identical(runs, scenario):
    udp_out, udp = runs(scenario, "udp")
    pty_out, pty = runs(scenario, "pty")
    assert tracking_part(udp) == tracking_part(pty)
    assert (udp_out / "truth.csv").read_bytes() == (pty_out / "truth.csv").read_bytes()


def test_two_lockstep_runs_give_identical_metrics_and_truth(runs):
    first_out, first = runs("paper-current", "udp")
    second_out, second = runs("paper-current", "udp", "again")
    assert tracking_part(second) == tracking_part(first)
    assert (second_out / "truth.csv").read_bytes() == (first_out / "truth.csv").read_bytes()
    frames_a, frames_b = (FrameLog.from_csv(folder / "frames.csv").as_dict() for folder in (first_out, second_out))
    del frames_a["compute_us"], frames_b["compute_us"]   # execution time, the one wall-clock column
    assert frames_a == frames_b


def test_the_run_folder_holds_truth_frames_stats_and_a_readable_tlog(runs):
    out, metrics = runs("paper-current", "udp")
    for name in ("metrics.json", "truth.csv", "frames.csv", "sim_stats.json", "autopilot_stats.json",
                 "hil_sim.tlog", "params.json", "hil_run.json"):
        assert (out / name).stat().st_size > 0, name
    sim = read_json(out / "sim_stats.json")
    autopilot = read_json(out / "autopilot_stats.json")
    assert sim["stop_reason"] == "mission_complete" and autopilot["mission_complete"]
    assert sim["counters"]["frames_exchanged"] == autopilot["counters"]["frames_answered"] == metrics["frames"]
    counts: dict = {}
    log = mavutil.mavlink_connection(str(out / "hil_sim.tlog"))
    while (msg := log.recv_match()) is not None:
        counts[msg.get_type()] = counts.get(msg.get_type(), 0) + 1
    assert counts["ODOMETRY"] == sim["messages_out"]["ODOMETRY"]
    assert counts["HIL_ACTUATOR_CONTROLS"] == sim["messages_in"]["HIL_ACTUATOR_CONTROLS"]
    assert counts["HEARTBEAT"] == sim["messages_out"]["HEARTBEAT"] + sim["messages_in"]["HEARTBEAT"]


@pytest.mark.parametrize("link", ["udp", "pty"])
def test_no_child_process_outlives_a_run(runs, link):
    out, _ = runs("paper", link)
    pids = child_pids(out)
    assert len(set(pids)) == 2
    assert [pid for pid in pids if pid_alive(pid)] == []


def test_the_autopilots_udp_port_is_free_after_the_run(runs):
    out, _ = runs("paper", "udp")
    port = read_json(out / "autopilot_stats.json")["endpoint"]["url"]
    assert port == "udpin:127.0.0.1:0"
    bound = read_json(out / "hil_processes.json")["simulator"]["argv"]
    sim_url = bound[bound.index("--link") + 1]
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", int(sim_url.rsplit(":", 1)[1])))   # would raise if still held


def test_seeded_sensor_noise_is_applied_by_the_simulator_and_repeats_exactly(tmp_path):
    noise = SensorNoise(heading_sigma_rad=0.01, position_sigma_m=0.2, depth_sigma_m=0.05,
                        heading_step_rad=0.002, seed=11)
    scenario = load_scenario("paper-current")
    folders = [tmp_path / "noisy-1", tmp_path / "noisy-2", tmp_path / "clean"]
    for folder, setup in zip(folders, (AutopilotSetup(noise=noise), AutopilotSetup(noise=noise), AutopilotSetup())):
        run_two_process(scenario, setup, "udp", folder, duration_s=60.0)
    truths = [(folder / "truth.csv").read_bytes() for folder in folders]
    assert truths[0] == truths[1]
    assert truths[0] != truths[2]
    assert read_json(folders[0] / "sim_stats.json")["noise"]["seed"] == 11
