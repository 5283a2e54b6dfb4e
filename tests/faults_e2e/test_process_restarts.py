"""A peer killed (SIGKILL) and restarted mid-mission, in real time, with the processes started by hand:
the autopilot fails safe within FS_TIMEOUT + one frame and recovers on the new simulator's stream
without a restart of its own; the simulator holds the last command for COMMAND_HOLD, then planes
neutral and propeller stopped, and hands control back to a restarted autopilot."""
import csv
import json
import signal
import socket
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

FS_TIMEOUT_S = 1.5
FRAME_S = 0.5
COMMAND_HOLD_S = 1.5
AUTOPILOT_SILENCE_S = 3.0   # hil_sim.server_config.AUTOPILOT_SILENCE_NS
DRIVE_AFTER_S = 3.0    # how long the restarted autopilot drives before the simulator is stopped
NEW_STREAM_S = 3.5     # the second simulator's run: about seven frames on the new stream
SLACK_S = 1.0          # a shared, noisy machine: generous bounds on every wall-clock interval
MISSION = "hil_sim/scenarios/paper.waypoints"
ROOT = Path(__file__).resolve().parents[2]


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class Children:
    """Processes this test started; every one is killed (by its pid) and reaped on the way out."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.procs: list[subprocess.Popen] = []

    def start(self, name: str, *argv: str) -> subprocess.Popen:
        log = open(self.folder / f"{name}.log", "wb")
        proc = subprocess.Popen([sys.executable, "-m", *argv], stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
        log.close()
        self.procs.append(proc)
        return proc

    def cleanup(self) -> None:
        for proc in self.procs:
            if proc.poll() is None:
                proc.kill()
            proc.wait(timeout=10)


@contextmanager
def children(folder: Path):
    kids = Children(folder)
    try:
        yield kids
    finally:
        kids.cleanup()


def _autopilot(kids, name, port, out: Path, ready: Path, *extra: str):
    return kids.start(name, "autopilot.app.cli", "--link", f"udpin:127.0.0.1:{port}", "--mission", MISSION,
                      "--realtime", "--no-rt", "--gcs", "none", "--out", str(out), "--ready-file", str(ready), *extra)


def _simulator(kids, name, port, out: Path, session: int, duration_s: float):
    return kids.start(name, "hil_sim.cli_sim", "--link", f"udpout:127.0.0.1:{port}", "--realtime", "--no-rt",
                      "--scenario", "paper", "--out", str(out), "--duration-s", str(duration_s),
                      "--session", str(session))


def _wait_file(path: Path, timeout_s: float = 30.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not path.exists():
        assert time.monotonic() < deadline, f"{path} did not appear"
        time.sleep(0.05)


def _wait_log(kids, name: str, text: str, timeout_s: float = 30.0) -> int:
    """Waits until the child `name`'s log holds `text` (its processes log each event as it happens);
    returns time.monotonic_ns() when it was seen."""
    path = kids.folder / f"{name}.log"
    deadline = time.monotonic() + timeout_s
    while text not in path.read_text(errors="replace"):
        assert time.monotonic() < deadline, f"{name} never logged {text!r}:\n{path.read_text(errors='replace')}"
        time.sleep(0.02)
    return time.monotonic_ns()


def _events(stats: dict, name: str) -> list[dict]:
    return [e for e in stats["events"] if e["event"] == name]


def _read(path: Path) -> dict:
    return json.loads(path.read_text())


def test_a_killed_simulator_makes_the_autopilot_fail_safe_and_a_new_one_is_followed_without_a_restart(tmp_path):
    port = _free_udp_port()
    ap_out = tmp_path / "ap"
    with children(tmp_path) as kids:
        # --exit-when-sim-stops: the autopilot ends when the second simulator ends its run (a STANDBY heartbeat)
        autopilot = _autopilot(kids, "autopilot", port, ap_out, tmp_path / "ready.json", "--exit-when-sim-stops")
        _wait_file(tmp_path / "ready.json")
        first = _simulator(kids, "sim1", port, tmp_path / "sim1", session=11, duration_s=60)
        _wait_log(kids, "autopilot", "state stream started (session 11")
        time.sleep(2 * FRAME_S)                      # two frames answered on the first stream
        first.send_signal(signal.SIGKILL)
        killed_ns = time.monotonic_ns()
        first.wait(timeout=10)
        _wait_log(kids, "autopilot", "FAILSAFE: no valid state sample")
        assert autopilot.poll() is None, "the autopilot must survive its simulator's death"
        restarted_ns = time.monotonic_ns()
        second = _simulator(kids, "sim2", port, tmp_path / "sim2", session=12, duration_s=NEW_STREAM_S)
        assert second.wait(timeout=60) == 0
        assert autopilot.wait(timeout=15) == 0
    stats = _read(ap_out / "autopilot_stats.json")
    (enter,), (leave,) = _events(stats, "failsafe_enter"), _events(stats, "failsafe_exit")
    (new_stream,) = _events(stats, "new_stream")
    engaged_s = (enter["wall_ns"] - killed_ns) / 1e9
    assert FS_TIMEOUT_S - 0.1 <= engaged_s <= FS_TIMEOUT_S + FRAME_S + SLACK_S
    assert new_stream["session"] == 12 and stats["session"] == 12
    assert restarted_ns < new_stream["wall_ns"] <= leave["wall_ns"]
    assert (leave["wall_ns"] - new_stream["wall_ns"]) / 1e9 <= FRAME_S + SLACK_S
    assert stats["failsafe"]["active"] is False
    assert stats["counters"]["new_streams"] == 1
    with open(ap_out / "frames.csv") as f:
        t_s = [float(row["t_s"]) for row in csv.DictReader(f)]
    reset = next(i for i in range(1, len(t_s)) if t_s[i] < t_s[i - 1])  # the new stream's time starts at 0
    assert t_s[reset] < 1.0 and len(t_s) - reset >= 6                   # ... and frames run on it again
    print(f"\nsimulator killed: failsafe after {engaged_s:.2f} s, left "
          f"{(leave['wall_ns'] - new_stream['wall_ns']) / 1e9:.2f} s after the new stream (session 12), "
          f"{len(t_s) - reset} frames on it")


def test_a_killed_autopilot_gets_the_command_hold_then_the_safe_action_and_a_restarted_one_gets_control(tmp_path):
    port = _free_udp_port()
    sim_out = tmp_path / "sim"
    with children(tmp_path) as kids:
        first = _autopilot(kids, "ap1", port, tmp_path / "ap1", tmp_path / "ready1.json")
        _wait_file(tmp_path / "ready1.json")
        sim = _simulator(kids, "sim", port, sim_out, session=21, duration_s=60)
        _wait_log(kids, "ap1", "state stream started (session 21")
        time.sleep(2 * FRAME_S)                      # two frames answered: the simulator holds a command
        first.send_signal(signal.SIGKILL)
        killed_ns = time.monotonic_ns()
        first.wait(timeout=10)
        _wait_log(kids, "sim", "no valid actuator command for")
        # the simulator counts a new autopilot after more than AUTOPILOT_SILENCE_S of heartbeat silence
        time.sleep(max(0.0, killed_ns / 1e9 + AUTOPILOT_SILENCE_S + 0.3 - time.monotonic()))
        restarted_ns = time.monotonic_ns()
        _autopilot(kids, "ap2", port, tmp_path / "ap2", tmp_path / "ready2.json")
        _wait_log(kids, "sim", "valid actuator commands again")
        time.sleep(DRIVE_AFTER_S)                    # the new autopilot drives for a while before the stop
        sim.send_signal(signal.SIGTERM)
        assert sim.wait(timeout=15) == 128 + signal.SIGTERM   # the run folder is written all the same
    stats = _read(sim_out / "sim_stats.json")
    (expired,), (recovered,) = _events(stats, "command_hold_expired"), _events(stats, "command_hold_recovered")
    held_s = (expired["wall_ns"] - killed_ns) / 1e9
    assert COMMAND_HOLD_S - 0.6 <= held_s <= COMMAND_HOLD_S + SLACK_S   # from the last answer, ≤ 0.5 s before
    assert stats["counters"]["hold_expiries"] == 1 and stats["counters"]["hold_recoveries"] == 1
    assert stats["counters"]["safe_steps"] > 0
    assert restarted_ns < recovered["wall_ns"]
    assert stats["counters"]["autopilot_appearances"] == 2
    with open(sim_out / "truth.csv") as f:
        rows = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    safe = [r for r in rows if expired["sim_t_us"] / 1e6 <= r["t_s"] < recovered["sim_t_us"] / 1e6]
    last_safe = safe[-1]
    # the documented safe action, reached before control came back: planes neutral, propeller stopped
    assert abs(last_safe["rudder_rad"]) < 1e-3 and abs(last_safe["stern_plane_rad"]) < 1e-3
    assert abs(last_safe["propeller_rpm"]) < 1.0
    after = [r for r in rows if r["t_s"] > recovered["sim_t_us"] / 1e6 + DRIVE_AFTER_S - 1.0]
    assert after and max(r["propeller_rpm"] for r in after) > 500.0     # the new autopilot drives again
    print(f"\nautopilot killed: hold expired {held_s:.2f} s later, {stats['counters']['safe_steps']} safe "
          f"steps, control back {(recovered['wall_ns'] - restarted_ns) / 1e9:.2f} s after the restart")
