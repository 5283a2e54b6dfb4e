"""Scores of a mission flown with turns, from the plant's TRUE state (numpy; independent of the autopilot's
own track errors). The legs are cut where the autopilot made the next leg active (frames.csv leg_index), so
each leg is scored over the time it was flown:

- passed: the closest the vehicle came to each waypoint (while its leg or the next was active) is within its
  acceptance radius (for a pass-by turn, grown by the forward shift of the wheel-over point in the TRUE
  current, as the autopilot grows it with its estimate);
- overshoot_m: after a turn, how far the vehicle went beyond the new leg's line on the outside of the turn
  (the side it did not come from), over the whole time the leg was active;
- coverage: the fraction of the leg's length (1 m bins along it) where the vehicle was within 1 m of the line
  (3-D distance) while the leg was active;
- settled_xtrack_rms_m: cross-track RMS from SETTLE_AFTER_S after the leg became active to its end;
- time_ratio: mission time / the ideal, the sum over legs of the horizontal length over the ground speed
  along the leg of a vehicle holding it at the leg's speed through the water with the crab held,
  sqrt(U^2 - c_across^2) + c_along (inf if the current across is not below U).
"""
from __future__ import annotations

import math

import numpy as np

from hil_sim.metrics import SETTLE_AFTER_S, leg_frames

COVERAGE_TOLERANCE_M = 1.0


def true_wheel_over_m(plan, cn_m_s: float, ce_m_s: float, speed_m_s: float) -> float:
    """A TurnPlan's wheel-over distance in the TRUE current (cn, ce) (the autopilot moves it with its estimate
    of the same): the current terms and the crab change, clamped as the sequencer clamps them."""
    if not plan.turn_deg:
        return 0.0
    u = max(speed_m_s, 0.1)
    # the leg's own right normal is the next leg's rotated back by the turn
    turn = math.radians(plan.turn_deg)
    rn_in = plan.next_right_n * math.cos(turn) + plan.next_right_e * math.sin(turn)
    re_in = -plan.next_right_n * math.sin(turn) + plan.next_right_e * math.cos(turn)
    crab_in = math.asin(max(-0.7, min(0.7, -(cn_m_s * rn_in + ce_m_s * re_in) / u)))
    crab_out = math.asin(max(-0.7, min(0.7, -(cn_m_s * plan.next_right_n + ce_m_s * plan.next_right_e) / u)))
    wo = plan.wheel_over_m + plan.k_n_s * cn_m_s + plan.k_e_s * ce_m_s + plan.k_dpsi_m_rad * (crab_out - crab_in)
    return min(max(wo, 0.0), plan.wheel_over_max_m)


def ideal_time_s(waypoints_ned, speeds_m_s, current_n_m_s: float, current_e_m_s: float) -> float:
    """The ideal mission time (s): see the module docstring."""
    total = 0.0
    for i in range(len(waypoints_ned) - 1):
        a, b = waypoints_ned[i], waypoints_ned[i + 1]
        dn, de = b[0] - a[0], b[1] - a[1]
        h = math.hypot(dn, de)
        tn, te = dn / h, de / h
        along = current_n_m_s * tn + current_e_m_s * te
        across = -current_n_m_s * te + current_e_m_s * tn
        u = speeds_m_s[i]
        if abs(across) >= u:
            return math.inf
        ground = math.sqrt(u * u - across * across) + along
        if ground <= 0.0:
            return math.inf
        total += h / ground
    return total


def score_mission(truth: dict, frames: dict, waypoints_ned, turn_plans, speeds_m_s, current_n_m_s: float,
                  current_e_m_s: float, complete: bool) -> dict:
    """Per-leg and per-waypoint scores (see the module docstring). truth: the truth log's columns; frames:
    the frame log's columns; turn_plans: the autopilot's TurnPlan per leg (acceptance radius, turn angle)."""
    t = np.asarray(truth["t_s"], dtype=float)
    pos = np.column_stack([truth["north_m"], truth["east_m"], truth["depth_m"]])
    names = [f"W{i}" for i in range(len(waypoints_ned))]
    legs = leg_frames(waypoints_ned, names)
    ft = np.asarray(frames["t_s"], dtype=float)
    fleg = np.asarray(frames["leg_index"], dtype=int)
    starts = [0.0]
    for k in range(1, len(legs)):
        idx = np.flatnonzero(fleg >= k)
        starts.append(float(ft[idx[0]]) if len(idx) else math.inf)
    end_t = float(t[-1])
    rows = []
    for k, leg in enumerate(legs):
        t0 = starts[k]
        t1 = starts[k + 1] if k + 1 < len(legs) else end_t
        seg = (t >= t0) & (t <= t1)
        # the waypoint is passed while its leg or the next one is active (a pass-by or keyhole turn passes it
        # early in the next leg); a later pass near it does not count
        t2 = starts[k + 2] if k + 2 < len(legs) else end_t
        after = (t >= t0) & (t <= t2)
        row = {"leg": k, "length_m": leg.length_m, "flown": bool(np.any(seg)) and math.isfinite(t0)}
        dist_wp = np.sqrt(np.sum((pos[after] - leg.target) ** 2, axis=1)) if np.any(after) else np.array([np.inf])
        row["closest_m"] = float(np.min(dist_wp))
        plan = turn_plans[k]
        shift = 0.0
        if plan.turn_deg:
            wo = true_wheel_over_m(plan, current_n_m_s, current_e_m_s, speeds_m_s[k])
            shift = max(0.0, wo - plan.wheel_over_m)
            if plan.accept_radius_m <= plan.wheel_over_m:
                shift = max(0.0, min(plan.accept_radius_m + shift, wo) - plan.accept_radius_m)
        row["accept_radius_m"] = plan.accept_radius_m + shift   # the sphere grows with the wheel-over shift
        row["passed"] = bool(row["closest_m"] <= row["accept_radius_m"])
        if not row["flown"]:
            rows.append(row)
            continue
        rel = pos[seg] - leg.origin
        d1 = rel @ leg.right
        along = rel @ leg.direction
        dist_line = np.sqrt(np.maximum(np.sum(rel ** 2, axis=1) - along ** 2, 0.0))
        bins = max(int(leg.length_m), 1)
        inside = (along >= 0.0) & (along < leg.length_m) & (dist_line <= COVERAGE_TOLERANCE_M)
        covered = np.unique(np.floor(along[inside] * bins / leg.length_m).astype(int))
        row["coverage"] = float(len(covered) / bins)
        settled = t[seg] >= t0 + SETTLE_AFTER_S
        row["settled_xtrack_rms_m"] = float(np.sqrt(np.mean(d1[settled] ** 2))) if np.any(settled) else None
        row["xtrack_max_abs_m"] = float(np.max(np.abs(d1)))
        turn = turn_plans[k - 1].turn_deg if k > 0 else 0.0
        row["turn_in_deg"] = turn
        row["overshoot_m"] = float(max(0.0, np.max(-math.copysign(1.0, turn) * d1))) if k > 0 and turn else None
        rows.append(row)
    ideal = ideal_time_s(waypoints_ned, speeds_m_s, current_n_m_s, current_e_m_s)
    flown = [r for r in rows if r["flown"]]
    settled = [r["settled_xtrack_rms_m"] for r in flown if r["settled_xtrack_rms_m"] is not None]
    overshoots = [r["overshoot_m"] for r in flown if r.get("overshoot_m") is not None]
    return {
        "complete": bool(complete),
        "all_passed": all(r["passed"] for r in rows),
        "mission_time_s": end_t if complete else None,
        "ideal_time_s": ideal,
        "time_ratio": (end_t / ideal) if complete and math.isfinite(ideal) else None,
        "worst_settled_xtrack_m": max(settled) if settled else None,
        "worst_overshoot_m": max(overshoots) if overshoots else 0.0,
        "min_coverage": min(r["coverage"] for r in flown) if flown else 0.0,
        "legs": rows,
    }
