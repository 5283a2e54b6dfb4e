"""Shared helpers for the two-process HIL tests: cached runs, metric comparison, process checks."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

from hil_sim.run_folder import build_metrics, write_run_folder
from hil_sim.run_hil import run_two_process
from hil_sim.run_inproc import AutopilotSetup, run_inproc
from hil_sim.scenario import load_scenario

# The wire carries float32 (ODOMETRY) and the simulator's truth.csv keeps 7 significant digits, i.e.
# 1e-4 m at 600 m; the closed loop may amplify the input differences a little. So lengths must agree
# within 1 mm (10x the log's resolution), angles within 1e-3 deg, capture times within one plant step,
# command statistics within a small fraction.
LENGTH_TOL_M = 1e-3
# The miss distance at a capture is a distance to the waypoint, so it also holds the along-track position,
# which no law feeds back: a float32 difference in the surge speed (1.2e-7 m/s at 1.5 m/s) integrates over
# the whole mission. Measured: 1.6e-3 m at D of paper after 550 s (track errors: 4e-4 m at most).
MISS_TOL_M = 5e-3
ANGLE_TOL_DEG = 1e-3
TIME_TOL_S = 0.01 + 1e-9
REVERSALS_TOL_PER_MIN = 0.5
SATURATION_TOL = 0.005

TRACKING_LENGTH_KEYS = ("xtrack_rms_m", "xtrack_max_abs_m", "vtrack_rms_m", "vtrack_max_abs_m",
                        "settled_xtrack_rms_m", "settled_vtrack_rms_m")
TRACKING_ANGLE_KEYS = ("mean_heading_correction_deg", "mean_pitch_correction_deg")

_INPROC: dict[str, dict] = {}


def inproc_metrics(scenario_name: str) -> dict:
    """metrics of the in-process run of a scenario (computed once per test session)."""
    if scenario_name not in _INPROC:
        _INPROC[scenario_name] = build_metrics(run_inproc(load_scenario(scenario_name), AutopilotSetup()))
    return _INPROC[scenario_name]


def two_process(scenario_name: str, link: str, out: Path, **kwargs) -> dict:
    """Run two processes, write the run folder, return metrics.json's content."""
    record = run_two_process(load_scenario(scenario_name), AutopilotSetup(), link=link, out_dir=out, **kwargs)
    return write_run_folder(record, out)


def tracking_differences(a: dict, b: dict) -> list[str]:
    """Every difference between two metrics dicts beyond the stated tolerances, as text."""
    problems = []
    if [w["reached"] for w in a["waypoints"]] != [w["reached"] for w in b["waypoints"]]:
        problems.append(f"waypoints reached differ: {a['waypoints']} vs {b['waypoints']}")
    for wa, wb in zip(a["waypoints"], b["waypoints"]):
        if (wa["t_s"] is None) != (wb["t_s"] is None) or \
                (wa["t_s"] is not None and abs(wa["t_s"] - wb["t_s"]) > TIME_TOL_S):
            problems.append(f"waypoint {wa['name']} captured at {wa['t_s']} vs {wb['t_s']} s")
        if wa["miss_distance_m"] is not None and abs(wa["miss_distance_m"] - wb["miss_distance_m"]) > MISS_TOL_M:
            problems.append(f"waypoint {wa['name']} miss {wa['miss_distance_m']} vs {wb['miss_distance_m']} m")
    if len(a["legs"]) != len(b["legs"]):
        problems.append(f"{len(a['legs'])} legs vs {len(b['legs'])}")
    for la, lb in zip(a["legs"], b["legs"]):
        for keys, tol in ((TRACKING_LENGTH_KEYS, LENGTH_TOL_M), (TRACKING_ANGLE_KEYS, ANGLE_TOL_DEG)):
            for key in keys:
                va, vb = la[key], lb[key]
                if (va is None) != (vb is None) or (va is not None and abs(va - vb) > tol):
                    problems.append(f"leg {la['name']} {key}: {va} vs {vb}")
    for key, tol in (("rudder_reversals_per_min", REVERSALS_TOL_PER_MIN), ("stern_reversals_per_min",
                                                                            REVERSALS_TOL_PER_MIN),
                     ("saturation_fraction", SATURATION_TOL)):
        if abs(a[key] - b[key]) > tol:
            problems.append(f"{key}: {a[key]} vs {b[key]}")
    if abs(a["sim_time_s"] - b["sim_time_s"]) > TIME_TOL_S:
        problems.append(f"sim_time_s {a['sim_time_s']} vs {b['sim_time_s']}")
    return problems


def tracking_part(metrics: dict) -> dict:
    """The keys of metrics.json that come from the truth and the commands (not from wall-clock timing)."""
    keep = ("all_reached", "waypoints", "legs", "sim_time_s", "rudder_reversals_per_min",
            "stern_reversals_per_min", "saturation_fraction", "max_abs_heading_correction_cmd_deg",
            "frames", "failsafe_entries", "actuator_clamps")
    return {k: metrics[k] for k in keep}


def pid_alive(pid: int) -> bool:
    """True if a process with this pid exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            state = fh.read().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


def child_pids(out: Path) -> list[int]:
    info = json.loads((out / "hil_processes.json").read_text())
    return [info["autopilot"]["pid"], info["simulator"]["pid"]]


def wait_for_file(path: Path, timeout_s: float = 30.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not path.exists():
        if time.monotonic() > deadline:
            raise AssertionError(f"{path} did not appear within {timeout_s} s")
        time.sleep(0.02)


def events(stats: dict, name: str) -> list[dict]:
    return [e for e in stats["events"] if e["event"] == name]


def read_json(path: Path) -> dict:
    return json.loads(path.read_text())


def run_cli(module: str, *args: str, timeout_s: float = 60.0) -> subprocess.CompletedProcess:
    """`python -m module args...` as a child process; its exit status, stdout and stderr."""
    return subprocess.run([sys.executable, "-m", module, *args], capture_output=True, text=True,
                          timeout=timeout_s, env=dict(os.environ))
