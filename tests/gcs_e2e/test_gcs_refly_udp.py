"""MISSION_START after COMPLETE over real UDP: `auv-autopilot` and `auv-sim` as two lockstep processes (neither
stops at completion), a pymavlink ground station on the autopilot's --gcs link. A three-waypoint mission is
flown to COMPLETE at D; MISSION_START from item 1 then makes the vehicle fly back to B and capture B, C and D
again, by the plant's truth (the simulator's truth.csv), and the station hears the uploaded mission's item
numbers."""
from __future__ import annotations

import math
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from mav_client import bound_port, gcs_connection, mavlink

from autopilot.geo import make_origin
from autopilot.mission import Mission
from autopilot.mission_file import format_qgc_wpl
from hil_sim.truth_log import TruthLog

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
HOME = make_origin(36.80, -121.90, 0.0)
# A, B, C, D (the paper scenario starts at (0, 30) heading north); the re-flight D -> B turns 135 deg at B
POINTS = ((0.0, 0.0, 5.0), (200.0, 0.0, 10.0), (200.0, 200.0, 10.0), (0.0, 200.0, 10.0))
SIM_S = 1000.0            # the first pass completes near 420 s, the re-flight (D -> B -> C -> D) needs about 470 s
CAPTURE_M = 50.0          # WP_RADIUS_M's default: the widest acceptance a waypoint can have here
WALL_LIMIT_S = 240.0


def start(name: str, argv: list, folder: Path) -> subprocess.Popen:
    log = open(folder / f"{name}.log", "ab")
    proc = subprocess.Popen([sys.executable, "-m", *argv], stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
    log.close()
    return proc


def wait_ready(proc, ready: Path) -> int:
    import json
    deadline = time.monotonic() + 30.0
    while not ready.exists():
        assert proc.poll() is None, "the autopilot exited at start-up"
        assert time.monotonic() < deadline, "the autopilot wrote no ready file"
        time.sleep(0.05)
    return json.loads(ready.read_text())["local_address"][1]


def first_within(truth, point, radius_m, after_s):
    """The first truth time after `after_s` within `radius_m` (3-D) of `point`, and the closest distance."""
    t, n, e, d = (truth.column(c) for c in ("t_s", "north_m", "east_m", "depth_m"))
    dist = np.sqrt((n - point[0]) ** 2 + (e - point[1]) ** 2 + (d - point[2]) ** 2)
    later = t > after_s
    inside = np.nonzero(later & (dist <= radius_m))[0]
    closest = float(dist[later].min()) if later.any() else math.inf
    return (float(t[inside[0]]) if inside.size else None), closest


def test_mission_start_after_complete_flies_back_and_captures_the_waypoints_again_by_the_truth(tmp_path):
    mission_file = tmp_path / "abc.waypoints"
    mission_file.write_text(format_qgc_wpl(Mission.from_points(POINTS), HOME))
    conn = gcs_connection("udpin:127.0.0.1:0")
    conn.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
    procs = []
    try:
        ap = start("autopilot", ["autopilot.app.cli", "--link", "udpin:127.0.0.1:0", "--lockstep",
                                 "--mission", str(mission_file), "--arm-at-start", "--store", "none",
                                 "--gcs", f"udpout:127.0.0.1:{bound_port(conn)}", "--exit-when-sim-stops",
                                 "--ready-file", str(tmp_path / "ready.json"), "--out", str(tmp_path / "ap")],
                   tmp_path)
        procs.append(ap)
        port = wait_ready(ap, tmp_path / "ready.json")
        sim = start("sim", ["hil_sim.cli_sim", "--link", f"udpout:127.0.0.1:{port}", "--scenario", "paper",
                            "--lockstep", "--duration-s", str(SIM_S), "--out", str(tmp_path / "sim")], tmp_path)
        procs.append(sim)
        deadline = time.monotonic() + WALL_LIMIT_S
        seen, reached_after, current_after, ack = [], [], [], None
        started_at_ms = None
        while sim.poll() is None and time.monotonic() < deadline:
            msg = conn.recv_match(blocking=True, timeout=0.1)
            if msg is None or msg.get_type() == "BAD_DATA":
                continue
            kind = msg.get_type()
            if kind == "MISSION_CURRENT" and msg.mission_state == mavlink.MISSION_STATE_COMPLETE and ack is None:
                conn.mav.command_long_send(1, 1, mavlink.MAV_CMD_MISSION_START, 0, 1, 0, 0, 0, 0, 0, 0)
                ack = "sent"
            elif kind == "COMMAND_ACK" and msg.command == mavlink.MAV_CMD_MISSION_START:
                ack = msg.result
            elif kind == "ATTITUDE" and ack is not None and started_at_ms is None:
                started_at_ms = msg.time_boot_ms
            elif kind == "MISSION_ITEM_REACHED":
                (reached_after if ack is not None else seen).append(msg.seq)
            elif kind == "MISSION_CURRENT" and ack is not None:
                current_after.append((msg.seq, msg.mission_state))
        assert sim.wait(timeout=30) == 0, (tmp_path / "sim.log").read_text()[-2000:]
        ap.wait(timeout=30)
    finally:
        for proc in reversed(procs):
            if proc.poll() is None:
                proc.terminate()
                proc.wait(timeout=10)
        conn.close()

    assert seen == [1, 2, 3] and ack == mavlink.MAV_RESULT_ACCEPTED
    assert reached_after == [1, 2, 3], reached_after       # B, C, D again, in the uploaded mission's items
    assert (1, mavlink.MISSION_STATE_ACTIVE) in current_after and current_after[-1][1] == \
        mavlink.MISSION_STATE_COMPLETE
    truth = TruthLog.from_csv(tmp_path / "sim" / "truth.csv")
    t_d1, _ = first_within(truth, POINTS[3], CAPTURE_M, 0.0)
    assert t_d1 is not None, "the first pass never reached D"
    t, figures = t_d1 + 30.0, []
    for name, point in (("B", POINTS[1]), ("C", POINTS[2]), ("D", POINTS[3])):
        t_in, closest = first_within(truth, point, CAPTURE_M, t)
        assert t_in is not None, f"after COMPLETE (t {t_d1:.0f} s) the vehicle came no closer than {closest:.1f} m " \
                                 f"to {name}"
        _, closest = first_within(truth, point, math.inf, t)
        figures.append(f"{name} again at {t_in:.0f} s (closest {closest:.1f} m)")
        t = t_in + 30.0
    print(f"first pass complete near D at {t_d1:.0f} s; " + "; ".join(figures))
