"""What goes wrong between the two processes has a defined, bounded outcome: a silent autopilot, a
stream that stops in lockstep, a child that dies, a bad file, Ctrl-C. Never a hang, never an orphan."""
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from hil_helpers import child_pids, events, pid_alive, read_json, run_cli, two_process, wait_for_file
from hil_sim.processes import HilRunError
from hil_sim.run_hil import run_two_process
from hil_sim.run_inproc import AutopilotSetup
from hil_sim.scenario import load_scenario

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("peer", ["bound_but_silent", "nobody_listening"])
def test_a_silent_autopilot_in_lockstep_stops_the_simulator_with_a_clear_error_within_its_timeout(tmp_path, peer):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
        if peer == "nobody_listening":
            sock.close()
        t0 = time.monotonic()
        done = run_cli("hil_sim.cli_sim", "--link", f"udpout:127.0.0.1:{port}", "--lockstep",
                       "--lockstep-timeout-s", "2", "--out", str(tmp_path), timeout_s=30)
        elapsed = time.monotonic() - t0
    assert done.returncode == 3
    assert "autopilot silent in lockstep: no answer to t_k = 0 µs after 2 s" in done.stderr
    assert 2.0 <= elapsed < 15.0
    sim = read_json(tmp_path / "sim_stats.json")
    assert sim["stop_reason"] == "lockstep_timeout" and sim["steps"] == 0
    assert 5 <= sim["counters"]["resends"] <= 10      # one every 200 ms of the 2 s


def test_a_lockstep_stream_that_stops_is_reported_as_failsafe_and_the_run_resumes_unchanged(tmp_path):
    clean_dir, muted_dir = tmp_path / "clean", tmp_path / "muted"
    clean = two_process("paper-current", "udp", clean_dir, duration_s=40.0)
    muted = two_process("paper-current", "udp", muted_dir, duration_s=40.0,
                        sim_args=("--mute-at-s", "20", "--mute-for-s", "2.5"))
    sim = read_json(muted_dir / "sim_stats.json")
    autopilot = read_json(muted_dir / "autopilot_stats.json")
    (mute_start,), (mute_end,) = events(sim, "mute_start"), events(sim, "mute_end")
    (enter,), (leave,) = events(autopilot, "failsafe_enter"), events(autopilot, "failsafe_exit")
    # the link timeout (1.5 s) runs from the last message sent, which precedes mute_start by a frame's plant steps
    engaged_after_s = (enter["wall_ns"] - mute_start["last_send_wall_ns"]) / 1e9
    assert 1.5 <= engaged_after_s <= 1.5 + 0.5
    assert 0.0 <= (leave["wall_ns"] - mute_end["wall_ns"]) / 1e9 <= 0.5
    assert sim["autopilot_mode_last"] == "MISSION"
    # the pause was wall time only: the simulated run is the clean one, bit for bit
    assert (muted_dir / "truth.csv").read_bytes() == (clean_dir / "truth.csv").read_bytes()
    assert muted["legs"] == clean["legs"]


def test_an_autopilot_killed_mid_run_ends_the_run_at_once_with_its_log_and_stops_the_simulator(tmp_path):
    def kill_autopilot_soon():
        wait_for_file(tmp_path / "hil_processes.json")
        time.sleep(0.5)
        os.kill(read_json(tmp_path / "hil_processes.json")["autopilot"]["pid"], signal.SIGKILL)

    killer = threading.Thread(target=kill_autopilot_soon)
    killer.start()
    t0 = time.monotonic()
    with pytest.raises(HilRunError, match="autopilot exited with status -9"):
        run_two_process(load_scenario("paper"), AutopilotSetup(), "udp", tmp_path)
    killer.join()
    assert time.monotonic() - t0 < 8.0          # not the simulator's 10 s lockstep timeout
    assert [pid for pid in child_pids(tmp_path) if pid_alive(pid)] == []


def test_a_bad_gains_file_fails_the_run_before_the_simulator_starts_naming_it(tmp_path):
    with pytest.raises(HilRunError, match="no_such_gains"):
        run_two_process(load_scenario("paper"), AutopilotSetup(gains="no_such_gains"), "udp", tmp_path)
    assert not (tmp_path / "hil_processes.json").exists()


def wait_for_log(path, text: str, timeout_s: float = 30.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not (path.exists() and text in path.read_text(errors="replace")):
        assert time.monotonic() < deadline, f"{path} never said {text!r}"
        time.sleep(0.02)


def _as_from_a_terminal() -> None:
    """The child starts with SIGINT at its default and unblocked, as a shell's foreground job does (a process
    inherits an ignored SIGINT: a suite started in the background, `nohup make test &`, ignores it)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _signal_masks(pid: int) -> str:
    try:
        lines = Path(f"/proc/{pid}/status").read_text().splitlines()
    except OSError:
        return "?"
    return " ".join(line for line in lines if line.startswith(("SigBlk", "SigIgn")))


def test_ctrl_c_stops_both_children_and_leaves_no_orphans(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "hil_sim.cli_hil", "run", "--scenario", "paper-current",
                             "--link", "pty", "--realtime", "--out", str(tmp_path)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_as_from_a_terminal)
    masks = "?"
    try:
        wait_for_file(tmp_path / "hil_processes.json")
        # both children past start-up (their stop handlers are installed before they log these lines)
        wait_for_log(tmp_path / "sim.log", "simulating ")
        wait_for_log(tmp_path / "autopilot.log", "state stream started")
        pids = child_pids(tmp_path)
        assert all(pid_alive(pid) for pid in pids)
        masks = _signal_masks(proc.pid)
        proc.send_signal(signal.SIGINT)
        # the stop path is at most 5 s per child (SIGTERM, then SIGKILL) and 2 s for the cable: 12 s
        try:
            _, stderr = proc.communicate(timeout=20)
        except subprocess.TimeoutExpired as exc:
            raise AssertionError(f"the bench did not stop within 20 s of SIGINT (its signal masks: {masks})") from exc
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr
    assert [pid for pid in pids if pid_alive(pid)] == []
    assert (tmp_path / "sim_stats.json").exists() and (tmp_path / "autopilot_stats.json").exists()


def test_children_stop_by_themselves_when_the_bench_process_is_killed(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "hil_sim.cli_hil", "run", "--scenario", "paper",
                             "--link", "udp", "--realtime", "--out", str(tmp_path)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        wait_for_file(tmp_path / "hil_processes.json")
        pids = child_pids(tmp_path)
        proc.kill()                      # SIGKILL: no finally runs in the parent
        proc.wait()
        deadline = time.monotonic() + 10.0
        while any(pid_alive(pid) for pid in pids) and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert [pid for pid in pids if pid_alive(pid)] == []
    assert read_json(tmp_path / "sim_stats.json")["stop_reason"] == "stop_requested"
