"""A small synthetic run folder, written the way `auv-hil run` writes one, for the report tests.

The vehicle glides along the paper's legs A-B-C-D at 2 m/s with a known decaying cross-track offset d1 and
vertical offset d2, so the report's recomputed errors can be checked against what was put in. metrics.json
is scored by the bench's own scorer (hil_sim.metrics.score_tracking) from that truth.
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from autopilot.params import ParamSet
from firmware_iface.platform.frame_log import FRAME_COLUMNS
from hil_sim.metrics import leg_frames, score_tracking
from hil_sim.run_folder import waypoint_names
from hil_sim.truth_log import TRUTH_COLUMNS

PAPER_WAYPOINTS_NED = ((0.0, 0.0, 5.0), (300.0, 0.0, 30.0), (300.0, 300.0, 40.0), (600.0, 300.0, 40.0))
SPEED_M_S = 2.0
TRUTH_RATE_HZ = 10
D1_START_M = 20.0
D2_START_M = 3.0
DECAY_S = 20.0
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def synthetic_d1_m(t_leg_s):
    return D1_START_M * np.exp(-np.asarray(t_leg_s) / DECAY_S)


def synthetic_d2_m(t_leg_s):
    return D2_START_M * np.exp(-np.asarray(t_leg_s) / DECAY_S)


def _trajectory(current_m_s: float, toward_rad: float, cruise_m_s: float):
    names = waypoint_names(len(PAPER_WAYPOINTS_NED))
    rows, frames = [], []
    t0 = 0.0
    for k, leg in enumerate(leg_frames(PAPER_WAYPOINTS_NED, names)):
        duration_s = leg.length_m / SPEED_M_S
        # The steady crab that cancels the cross-leg current: psi' = asin(Vc sin(beta - chi) / U).
        crab_rad = math.asin(current_m_s * math.sin(toward_rad - leg.course_rad) / cruise_m_s)
        t_leg = np.arange(0.0, duration_s, 1.0 / TRUTH_RATE_HZ)
        d1, d2 = synthetic_d1_m(t_leg), synthetic_d2_m(t_leg)
        pos = (leg.origin + np.outer(SPEED_M_S * t_leg, leg.direction) + np.outer(d1, leg.right)
               + np.outer(d2, leg.up))
        heading = leg.course_rad - crab_rad + 0.02 * np.sin(0.3 * t_leg)
        pitch = np.full_like(t_leg, leg.path_angle_rad)
        rudder = 0.1 * np.sin(0.2 * t_leg)
        stern = 0.05 * np.sin(0.1 * t_leg)
        for i, tl in enumerate(t_leg):
            t = t0 + tl
            rows.append([t, *pos[i], 0.0, pitch[i], heading[i], SPEED_M_S, 0.0, 0.0, 0.0, 0.0, 0.0,
                         SPEED_M_S, 0.0, 0.0, 0.0, 0.0, 0.0, rudder[i], stern[i], 1200.0])
            if i % (TRUTH_RATE_HZ // 2) == 0:  # 2 Hz control frames
                psi_corr = 0.3 * math.exp(-tl / DECAY_S) + crab_rad
                theta_corr = 0.05 * math.exp(-tl / DECAY_S)
                row = dict(t_s=t, frame_index=len(frames), leg_index=k, d1_m=d1[i], d2_m=d2[i],
                           along_m=SPEED_M_S * tl, psi0_rad=leg.course_rad, theta0_rad=leg.path_angle_rad,
                           psi_corr_rad=psi_corr, theta_corr_rad=theta_corr,
                           psi_com_rad=leg.course_rad - psi_corr, theta_com_rad=leg.path_angle_rad - theta_corr,
                           guid_h_mode="P" if abs(d1[i]) > 5 else "PID", guid_v_mode="PID",
                           rudder_cmd_rad=rudder[i], stern_cmd_rad=stern[i], rpm_cmd=1200.0, reached_index=k - 1,
                           compute_us=30.0)
                frames.append([row.get(name, 0.0) for name in FRAME_COLUMNS])
        t0 += duration_s
    return np.array(rows), frames


def write_synthetic_run(folder: Path, scenario: str = "paper", current_kn: float = 0.0,
                        current_toward_deg: float = 20.0, stop_at_s: float | None = None) -> Path:
    """Write metrics.json, truth.csv, frames.csv and params.json of a synthetic run into folder.
    stop_at_s: end the run early (s), as a run that failed before capturing every waypoint would."""
    folder.mkdir(parents=True, exist_ok=True)
    current_m_s = current_kn * 1852.0 / 3600.0
    cruise = 1.5
    truth, frames = _trajectory(current_m_s, math.radians(current_toward_deg), cruise)
    if stop_at_s is not None:
        truth = truth[truth[:, 0] <= stop_at_s]
        frames = [row for row in frames if row[0] <= stop_at_s]
    truth = np.vectorize(lambda v: float(f"{v:.7g}"))(truth)   # scored as truth.csv stores it (7 digits)
    np.savetxt(folder / "truth.csv", truth, delimiter=",", header=",".join(TRUTH_COLUMNS), comments="",
               fmt="%.7g")
    with open(folder / "frames.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(FRAME_COLUMNS)
        writer.writerows(frames)
    truth_dict = {name: truth[:, i] for i, name in enumerate(TRUTH_COLUMNS)}
    names = waypoint_names(len(PAPER_WAYPOINTS_NED))
    metrics = {
        "scenario": scenario, "link": "inproc", "sim_time_s": float(truth[-1, 0]), "wall_time_s": 1.0,
        "realtime_factor": float(truth[-1, 0]), "rudder_reversals_per_min": 1.0,
        "stern_reversals_per_min": 0.5, "saturation_fraction": 0.0,
        **score_tracking(truth_dict, PAPER_WAYPOINTS_NED, names, capture_radius_m=30.0, capture_mode="either"),
        "current": {"speed_m_s": current_m_s, "toward_deg": current_toward_deg},
    }
    (folder / "metrics.json").write_text(json.dumps(metrics, indent=2))
    params = ParamSet.default().with_value("SPD_CRUISE_M_S", cruise).as_dict()
    (folder / "params.json").write_text(json.dumps(params, indent=2))
    return folder


def png_size(path: Path) -> tuple[int, int]:
    """(width, height) in pixels from a PNG's IHDR chunk; ValueError when the file is not a PNG."""
    head = path.read_bytes()[:24]
    if head[:8] != PNG_SIGNATURE or head[12:16] != b"IHDR":
        raise ValueError(f"{path} is not a PNG")
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
