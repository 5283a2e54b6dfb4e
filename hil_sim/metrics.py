"""The scorecard of a run, computed by the bench from the plant's TRUE state.

Independent of the autopilot's own geometry and reports: waypoint capture, track errors and crab angles
are recomputed here from the 100 Hz truth log with numpy. Only the chattering and saturation figures use
the frame log (they are properties of the commands the autopilot sent).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SETTLE_AFTER_S = 60.0
REVERSAL_DEADBAND_RAD = math.radians(0.25)


@dataclass(frozen=True)
class LegFrame:
    """Geometry of one leg for scoring: origin, unit direction, right normal, up normal, length."""

    name: str
    origin: np.ndarray
    target: np.ndarray
    direction: np.ndarray
    right: np.ndarray
    up: np.ndarray
    length_m: float
    course_rad: float
    path_angle_rad: float


def leg_frames(waypoints_ned, names) -> list[LegFrame]:
    legs = []
    for i in range(len(waypoints_ned) - 1):
        a = np.asarray(waypoints_ned[i], dtype=float)
        b = np.asarray(waypoints_ned[i + 1], dtype=float)
        delta = b - a
        horizontal = math.hypot(delta[0], delta[1])
        course = math.atan2(delta[1], delta[0])
        path_angle = math.atan2(-delta[2], horizontal)
        length = float(np.linalg.norm(delta))
        right = np.array([-math.sin(course), math.cos(course), 0.0])
        up = -np.array([math.sin(path_angle) * math.cos(course), math.sin(path_angle) * math.sin(course),
                        math.cos(path_angle)])
        legs.append(LegFrame(names[i] + names[i + 1], a, b, delta / length, right, up, length, course, path_angle))
    return legs


def wrap_pi(x):
    return (np.asarray(x) + np.pi) % (2.0 * np.pi) - np.pi


def reversals_per_minute(commands_rad, duration_s: float) -> float:
    """Direction changes of a commanded actuator between frames, ignoring moves below a small deadband."""
    c = np.asarray(commands_rad, dtype=float)
    if len(c) < 3 or duration_s <= 0:
        return 0.0
    steps = np.diff(c)
    steps = steps[np.abs(steps) > REVERSAL_DEADBAND_RAD]
    if len(steps) < 2:
        return 0.0
    flips = int(np.count_nonzero(np.signbit(steps[1:]) != np.signbit(steps[:-1])))
    return flips * 60.0 / duration_s


SATURATION_TOL_RAD = 1e-4     # a Q16.16 limit differs from the float one by up to 1.5e-5 rad
CAPTURE_MODES = {0: "sphere", 1: "plane", 2: "either", "sphere": "sphere", "plane": "plane", "either": "either"}


def score_tracking(truth: dict, waypoints_ned, names, capture_radius_m: float, capture_mode="either",
                   radii_m=None, plane_offsets_m=None) -> dict:
    """Waypoints and per-leg errors from the truth log (dict of equal-length arrays, see truth_log).

    capture_mode: "sphere", "plane" or "either" (or the WP_CAPTURE parameter's 0, 1, 2). radii_m and
    plane_offsets_m (per leg: the acceptance radius of its end, and how far before its end the capture plane
    lies, the wheel-over distance) score a pass-by mission: capture is then "either" with those, except that the
    last waypoint is flown to: reached if the vehicle passes within its radius before crossing its plane (the run
    may end a few mm short of it, when the autopilot has captured it on its estimate)."""
    capture_mode = CAPTURE_MODES[capture_mode] if radii_m is None else "either"
    t = truth["t_s"]
    pos = np.column_stack([truth["north_m"], truth["east_m"], truth["depth_m"]])
    heading = truth["heading_rad"]
    pitch = truth["pitch_rad"]
    legs = leg_frames(waypoints_ned, names)
    waypoint_rows = [{"name": names[0], "reached": True, "t_s": 0.0, "miss_distance_m": None, "role": "start"}]
    leg_rows = []
    start_idx = 0
    for index, leg in enumerate(legs):
        rel = pos[start_idx:] - leg.origin
        along = rel @ leg.direction
        dist_sq = np.sum((pos[start_idx:] - leg.target) ** 2, axis=1)
        radius = capture_radius_m if radii_m is None else radii_m[index]
        inside = dist_sq <= radius**2
        passed = along >= leg.length_m - (0.0 if plane_offsets_m is None else plane_offsets_m[index])
        hit = {"sphere": inside, "plane": passed, "either": inside | passed}[capture_mode]
        flown_to = radii_m is not None and index == len(legs) - 1
        if flown_to:      # a pass-by mission flies to its last waypoint: scored up to its plane (or the log's end)
            hit = passed
        hits = np.flatnonzero(hit)
        reached = len(hits) > 0
        end_idx = start_idx + (int(hits[0]) if reached else len(along) - 1)
        seg = slice(start_idx, end_idx + 1)
        rel_seg = pos[seg] - leg.origin
        d1 = rel_seg @ leg.right
        d2 = rel_seg @ leg.up
        miss = float(np.sqrt(np.min(np.sum((pos[seg] - leg.target) ** 2, axis=1))))
        by = None
        if reached:
            by = "sphere" if bool(inside[end_idx - start_idx]) else "plane"
        if flown_to:
            reached = miss <= radius
            by = "flown to" if reached else None
            if not reached:
                end_idx = start_idx + len(along) - 1
        settled = t[seg] >= t[start_idx] + SETTLE_AFTER_S
        crab = np.degrees(wrap_pi(leg.course_rad - heading[seg]))
        pitch_corr = np.degrees(leg.path_angle_rad - pitch[seg])

        def rms(x):
            return float(np.sqrt(np.mean(x**2))) if len(x) else None

        def mean(x):
            return float(np.mean(x)) if len(x) else None

        leg_rows.append({
            "name": leg.name,
            "t_start_s": float(t[start_idx]),
            "t_end_s": float(t[end_idx]),
            "course_deg": math.degrees(leg.course_rad),
            "path_angle_deg": math.degrees(leg.path_angle_rad),
            "xtrack_rms_m": rms(d1),
            "xtrack_max_abs_m": float(np.max(np.abs(d1))),
            "vtrack_rms_m": rms(d2),
            "vtrack_max_abs_m": float(np.max(np.abs(d2))),
            "settled_xtrack_rms_m": rms(d1[settled]),
            "settled_vtrack_rms_m": rms(d2[settled]),
            "mean_heading_correction_deg": mean(crab[settled]),
            "mean_pitch_correction_deg": mean(pitch_corr[settled]),
        })
        waypoint_rows.append({"name": leg.name[-1], "reached": bool(reached),
                              "t_s": float(t[end_idx]) if reached else None, "miss_distance_m": miss,
                              "captured_by": by if reached else None})
        if not reached:
            break
        start_idx = end_idx
    for leg in legs[len(leg_rows):]:
        waypoint_rows.append({"name": leg.name[-1], "reached": False, "t_s": None, "miss_distance_m": None})
    return {
        "all_reached": all(w["reached"] for w in waypoint_rows),
        "waypoints": waypoint_rows,
        "legs": leg_rows,
    }


def score_commands(frames: dict, rudder_max_rad: float, stern_max_rad: float, rpm_max: float) -> dict:
    """Chattering and saturation from the frame log's commanded actuators."""
    t = np.asarray(frames["t_s"], dtype=float)
    duration = float(t[-1] - t[0]) if len(t) > 1 else 0.0
    rudder = np.asarray(frames["rudder_cmd_rad"], dtype=float)
    stern = np.asarray(frames["stern_cmd_rad"], dtype=float)
    rpm = np.asarray(frames["rpm_cmd"], dtype=float)
    tol = SATURATION_TOL_RAD
    saturated = ((np.abs(rudder) >= rudder_max_rad - tol) | (np.abs(stern) >= stern_max_rad - tol)
                 | (np.abs(rpm) >= rpm_max - 1e-3))
    psi_corr = np.asarray(frames.get("psi_corr_rad", []), dtype=float)
    return {
        "rudder_reversals_per_min": reversals_per_minute(rudder, duration),
        "stern_reversals_per_min": reversals_per_minute(stern, duration),
        "saturation_fraction": float(np.mean(saturated)) if len(saturated) else 0.0,
        "max_abs_heading_correction_cmd_deg": float(np.degrees(np.max(np.abs(psi_corr)))) if len(psi_corr) else None,
    }


# ---- navigation and per-leg actuator activity (additive; frames.csv nav_* columns) ----------------------

def _truth_at(truth: dict, t_s) -> np.ndarray:
    """Indices of the truth rows at the frames' times (the truth log is on the 10 ms plant grid)."""
    tt = np.asarray(truth["t_s"], dtype=float)
    idx = np.searchsorted(tt, np.asarray(t_s, dtype=float) - 1e-6)
    return np.clip(idx, 0, len(tt) - 1)


def _rms_max(x) -> dict:
    x = np.asarray(x, dtype=float)
    if len(x) == 0:
        return {"rms": None, "max": None}
    return {"rms": float(np.sqrt(np.mean(x ** 2))), "max": float(np.max(np.abs(x)))}


def score_navigation(truth: dict, frames: dict, legs: list, withheld_s: tuple | None = None) -> dict | None:
    """Navigation error (the estimate the laws flew on minus the truth, at each frame) overall and per leg,
    the control error (the autopilot's own d1 / d2: the track error of the estimate, settled RMS per leg),
    and, for a window of withheld fixes (start_s, duration_s), the error growth per 100 m travelled."""
    t = np.asarray(frames.get("t_s", []), dtype=float)
    north = np.asarray(frames.get("nav_north_m", []), dtype=float)
    if len(t) == 0 or not np.any(np.isfinite(north)):
        return None
    ok = np.isfinite(north)
    idx = _truth_at(truth, t)
    tn = np.asarray(truth["north_m"])[idx]
    te = np.asarray(truth["east_m"])[idx]
    td = np.asarray(truth["depth_m"])[idx]
    th = np.asarray(truth["heading_rad"])[idx]
    dn = north - tn
    de = np.asarray(frames["nav_east_m"], dtype=float) - te
    dd = np.asarray(frames["nav_depth_m"], dtype=float) - td
    dh = np.degrees(wrap_pi(np.asarray(frames["nav_heading_rad"], dtype=float) - th))
    horiz = np.hypot(dn, de)
    sigma = np.asarray(frames.get("nav_pos_sigma_m", np.full(len(t), np.nan)), dtype=float)
    out = {
        "horizontal_error_m": _rms_max(horiz[ok]),
        "depth_error_m": _rms_max(dd[ok]),
        "heading_error_deg": _rms_max(dh[ok]),
        "mean_pos_sigma_m": float(np.nanmean(sigma)) if np.any(np.isfinite(sigma)) else None,   # 0: ideal
        "legs": [],
    }
    d1 = np.asarray(frames["d1_m"], dtype=float)
    d2 = np.asarray(frames["d2_m"], dtype=float)
    # d1 / d2 are to the leg the autopilot flies: its frames only (a pass-by turn switches before the truth)
    flown = np.asarray(frames.get("leg_index", np.full(len(t), -1)), dtype=float)
    for k, leg in enumerate(legs):
        seg = ok & (t >= leg["t_start_s"]) & (t <= leg["t_end_s"])
        settled = seg & (t >= leg["t_start_s"] + SETTLE_AFTER_S) & ((flown == k) | (flown < 0))
        out["legs"].append({
            "name": leg["name"],
            "horizontal_error_m": _rms_max(horiz[seg]),
            "depth_error_m": _rms_max(dd[seg]),
            "heading_error_deg": _rms_max(dh[seg]),
            "control_settled_xtrack_rms_m": _rms_max(d1[settled])["rms"],
            "control_settled_vtrack_rms_m": _rms_max(d2[settled])["rms"],
        })
    if withheld_s is not None:
        start, duration = withheld_s
        window = ok & (t >= start) & (t <= start + duration)
        if np.count_nonzero(window) >= 2:
            w = np.flatnonzero(window)
            tn_w, te_w = np.asarray(truth["north_m"])[idx[w]], np.asarray(truth["east_m"])[idx[w]]
            travelled = float(np.sum(np.hypot(np.diff(tn_w), np.diff(te_w))))
            growth = float(horiz[w[-1]] - horiz[w[0]])
            out["fixes_withheld"] = {
                "start_s": start, "duration_s": duration, "travelled_m": travelled,
                "error_start_m": float(horiz[w[0]]), "error_end_m": float(horiz[w[-1]]),
                "max_error_m": float(np.max(horiz[w])),
                "growth_per_100m_m": 100.0 * growth / travelled if travelled > 0 else None,
            }
    return out


def score_leg_activity(frames: dict, legs: list, rudder_max_rad: float, stern_max_rad: float) -> list:
    """Per leg: rudder and stern-plane reversals per minute and the fraction of frames with either saturated."""
    t = np.asarray(frames.get("t_s", []), dtype=float)
    rudder = np.asarray(frames.get("rudder_cmd_rad", []), dtype=float)
    stern = np.asarray(frames.get("stern_cmd_rad", []), dtype=float)
    rows = []
    tol = SATURATION_TOL_RAD
    for leg in legs:
        seg = (t >= leg["t_start_s"]) & (t <= leg["t_end_s"])
        duration = leg["t_end_s"] - leg["t_start_s"]
        sat = (np.abs(rudder[seg]) >= rudder_max_rad - tol) | (np.abs(stern[seg]) >= stern_max_rad - tol)
        rows.append({"name": leg["name"],
                     "rudder_reversals_per_min": reversals_per_minute(rudder[seg], duration),
                     "stern_reversals_per_min": reversals_per_minute(stern[seg], duration),
                     "saturated_fraction": float(np.mean(sat)) if len(sat) else None})
    return rows
