"""The run folder: metrics.json (scored from truth), the truth and frame logs, and a summary table."""
from __future__ import annotations

import json
import math
from pathlib import Path

from hil_sim.metrics import score_commands, score_leg_activity, score_navigation, score_tracking
from hil_sim.mission_scores import score_mission, true_wheel_over_m
from hil_sim.percentiles import summary

WAYPOINT_NAMES = "ABCDEFGHIJKLMNOPQRSTUVWXYZ"


def waypoint_names(count: int) -> list[str]:
    return [WAYPOINT_NAMES[i] if i < len(WAYPOINT_NAMES) else f"W{i}" for i in range(count)]


def _sum(a, b):
    return None if a is None or b is None else a + b


def build_metrics(record) -> dict:
    """metrics.json content for a RunRecord (see DESIGN.md, "The run folder")."""
    params = record.params
    names = waypoint_names(len(record.waypoints_ned))
    tracking = score_tracking(record.truth.as_dict(), record.waypoints_ned, names,
                              capture_radius_m=params["WP_RADIUS_M"], capture_mode=params["WP_CAPTURE"],
                              **leg_capture_kwargs(record))
    veh = record.vehicle
    commands = score_commands(record.frames.as_dict(), math.radians(params["SMC_RUD_MAX_DEG"]),
                              math.radians(params["SMC_STN_MAX_DEG"]), params["SPD_RPM_MAX"]) \
        if len(record.frames) else {}
    frames = record.frames.as_dict() if len(record.frames) else {}
    rud_max, stn_max = math.radians(params["SMC_RUD_MAX_DEG"]), math.radians(params["SMC_STN_MAX_DEG"])
    setup = record.setup
    navigation = score_navigation(record.truth.as_dict(), frames, tracking["legs"],
                                  getattr(setup, "withhold_fixes_s", None)) if frames else None
    if navigation is not None:
        navigation["counts"] = {k: v for k, v in record.firmware_counts.items()
                                if k not in ("failsafe_entries", "frames_run")}
    sensors = getattr(setup, "sensors", None)
    stats = record.executive_stats
    guidance = stats["tasks"].get("guidance", {})
    control = stats["tasks"].get("control", {})
    return {
        "scenario": record.scenario.name,
        "link": record.link,
        "arith": record.setup.arith,
        "gains": record.setup.gains,
        "sim_time_s": round(record.sim_time_s, 3),
        "wall_time_s": round(record.wall_time_s, 3),
        "realtime_factor": round(record.sim_time_s / record.wall_time_s, 1) if record.wall_time_s > 0 else None,
        "mission_complete_reported": record.mission_complete,
        **tracking,
        "frames": stats["frames"],
        "overruns": stats["overruns"],
        "skips": stats["skips"],
        "jitter_us": stats["jitter_us"],
        # guidance + control tasks: the sum of their medians and of their maxima (an upper bound of the max)
        "frame_compute_us": {"p50": _sum(guidance.get("p50_us"), control.get("p50_us")),
                             "max": _sum(guidance.get("max_us"), control.get("max_us"))},
        "task_compute_us": {name: {"p50": t.get("p50_us"), "max": t.get("max_us")}
                            for name, t in stats["tasks"].items()},
        "frame_compute_bench_us": summary(record.frames.column("compute_us")),
        **commands,
        "failsafe_entries": record.firmware_counts["failsafe_entries"],
        "sensors": sensors.name if sensors is not None else "ideal",
        "sensor_seed": getattr(setup, "sensor_seed", None) if sensors is not None else None,
        "leg_activity": score_leg_activity(frames, tracking["legs"], rud_max, stn_max) if frames else [],
        "navigation": navigation,
        "actuator_clamps": record.plant_clamps,
        "link_stats": record.link_stats,
        "executive": stats,
        "vehicle": veh.name,
        "waypoints_ned": [list(w) for w in record.waypoints_ned],
        "waypoint_names": names,
        "current": {"speed_m_s": record.scenario.current_speed_m_s,
                    "toward_deg": math.degrees(record.scenario.current_toward_rad)},
        "mission_scores": mission_scores(record, frames, tracking["all_reached"]),
    }


# Legs at least this long are survey lanes for the lane-coverage figure (docs/guidance.md, "Missions").
LANE_MIN_LENGTH_M = 200.0


def mission_scores(record, frames: dict, all_reached: bool) -> dict | None:
    """hil_sim.mission_scores.score_mission from the truth (waypoints passed within their acceptance radius,
    overshoot after each turn, leg coverage within 1 m, mission time against the ideal), plus the smallest
    coverage over the legs of LANE_MIN_LENGTH_M or more; None without turn plans or frames."""
    plans = getattr(record, "turn_plans", ())
    if not plans or not frames:
        return None
    from autopilot.mission_file import parse_qgc_wpl

    sc = record.scenario
    mission = parse_qgc_wpl(sc.mission_path.read_text()).mission
    speeds = mission.leg_speeds_m_s(record.params["SPD_CRUISE_M_S"])
    cn = sc.current_speed_m_s * math.cos(sc.current_toward_rad)
    ce = sc.current_speed_m_s * math.sin(sc.current_toward_rad)
    scores = score_mission(record.truth.as_dict(), frames, record.waypoints_ned, plans, speeds, cn, ce,
                           all_reached)
    lanes = [r["coverage"] for r in scores["legs"] if r["flown"] and r["length_m"] >= LANE_MIN_LENGTH_M]
    scores["min_lane_coverage"] = min(lanes) if lanes else None
    return scores


def leg_capture_kwargs(record) -> dict:
    """score_tracking's per-leg capture (radius, wheel-over) when the run's turn plan is pass-by or has
    per-waypoint radii (record.turn_plans, from the autopilot's configuration), else nothing."""
    plans = getattr(record, "turn_plans", None)
    if not plans or not (record.params["WP_TURN_MODE"] == 1 or any(p.accept_radius_m > 0 for p in plans)):
        return {}
    sc = record.scenario
    cn = sc.current_speed_m_s * math.cos(sc.current_toward_rad)
    ce = sc.current_speed_m_s * math.sin(sc.current_toward_rad)
    # the wheel-over distance in the TRUE current (the autopilot moves it with its estimate of the same)
    offsets = [true_wheel_over_m(p, cn, ce, record.params["SPD_CRUISE_M_S"]) for p in plans]
    return {"radii_m": [p.accept_radius_m for p in plans], "plane_offsets_m": offsets}


def write_run_folder(record, out_dir: Path) -> dict:
    out_dir.mkdir(parents=True, exist_ok=True)
    metrics = build_metrics(record)
    (out_dir / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    record.truth.write_csv(out_dir / "truth.csv")
    record.frames.write_csv(out_dir / "frames.csv")
    (out_dir / "params.json").write_text(json.dumps(record.params.as_dict(), indent=2) + "\n")
    return metrics


def _f(x, fmt="{:.2f}") -> str:
    return "-" if x is None else fmt.format(x)


def summary_table(metrics: dict) -> str:
    """A short human summary of one run."""
    lines = [
        f"scenario {metrics['scenario']}  link {metrics['link']}  arith {metrics['arith']}  gains {metrics['gains']}",
        f"sim {metrics['sim_time_s']:.1f} s in {metrics['wall_time_s']:.2f} s wall "
        f"({metrics['realtime_factor']}x real time); all waypoints reached: {metrics['all_reached']}",
        "waypoint  reached   t_s     closest_m  by  (closest approach on the leg; a pass-by waypoint is taken at "
        "its wheel-over plane)",
    ]
    for w in metrics["waypoints"]:
        if w.get("role") == "start":
            continue
        lines.append(f"  {w['name']:<7} {str(w['reached']):<8} {_f(w['t_s'], '{:7.1f}')}  "
                     f"{_f(w['miss_distance_m']):>9}  {w.get('captured_by') or '-'}")
    lines.append("leg  xtrack_rms  settled_x  vtrack_rms  settled_v  crab_deg  pitch_corr_deg")
    for leg in metrics["legs"]:
        lines.append(f"  {leg['name']:<4} {_f(leg['xtrack_rms_m']):>9} {_f(leg['settled_xtrack_rms_m']):>10} "
                     f"{_f(leg['vtrack_rms_m']):>11} {_f(leg['settled_vtrack_rms_m']):>10} "
                     f"{_f(leg['mean_heading_correction_deg']):>9} {_f(leg['mean_pitch_correction_deg']):>14}")
    nav = metrics.get("navigation")
    if nav is not None and metrics.get("sensors", "ideal") != "ideal":
        lines.append(f"sensors {metrics['sensors']} (seed {metrics['sensor_seed']})  nav error horizontal rms/max "
                     f"{_f(nav['horizontal_error_m']['rms'])}/{_f(nav['horizontal_error_m']['max'])} m  depth "
                     f"{_f(nav['depth_error_m']['rms'], '{:.3f}')} m  "
                     f"heading {_f(nav['heading_error_deg']['rms'])} deg")
        withheld = nav.get("fixes_withheld")
        if withheld is not None:
            lines.append(f"fixes withheld {withheld['duration_s']:.0f} s from {withheld['start_s']:.0f} s: "
                         f"{withheld['travelled_m']:.0f} m travelled, error {withheld['error_start_m']:.2f} -> "
                         f"{withheld['error_end_m']:.2f} m ({_f(withheld['growth_per_100m_m'])} m per 100 m)")
    for leg in metrics.get("leg_activity", []):
        lines.append(f"  {leg['name']:<4} rudder/stern reversals/min {leg['rudder_reversals_per_min']:.1f}/"
                     f"{leg['stern_reversals_per_min']:.1f}  saturated {100 * (leg['saturated_fraction'] or 0):.0f} %")
    lines.append(f"frames {metrics['frames']}  overruns {metrics['overruns']}  frame compute p50/max "
                 f"{_f(metrics['frame_compute_us']['p50'], '{:.0f}')}/"
                 f"{_f(metrics['frame_compute_us']['max'], '{:.0f}')} µs"
                 f"  rudder reversals/min {_f(metrics.get('rudder_reversals_per_min'), '{:.1f}')}"
                 f"  stern reversals/min {_f(metrics.get('stern_reversals_per_min'), '{:.1f}')}")
    return "\n".join(lines)
