"""Fly one campaign case and score it from the plant's truth exactly as `auv-hil run` does.

`run_case(case)` is what every executor calls (in this process, a pool worker or a Dask worker): a pure
function of the case, so the numbers do not depend on where it ran. A case that raises or passes its
wall-clock limit comes back with status "error" or "timeout" and the error text; it never raises.
"""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

from hil_sim.campaign.cases import Case

TRACK_EVERY_STEPS = 100           # tracks kept for the plots: one point per simulated second


def _setup(case: Case):
    from hil_sim.campaign.sensor_presets import sensor_suite
    from hil_sim.run_inproc import AutopilotSetup

    return AutopilotSetup(gains=case.gains, arith=case.arith, param_overrides=case.params,
                          sensors=sensor_suite(case.sensors), sensor_seed=case.seed)


def _vehicle(case: Case):
    from hil_sim.campaign.model_error import perturb_vehicle
    from hil_sim.vehicle import load_vehicle

    return perturb_vehicle(load_vehicle(case.vehicle), case.model_error_pct, case.seed)


def case_scenario(case: Case):
    from hil_sim.scenario import load_scenario

    return case.scenario(load_scenario(case.scenario_ref))


def fly_inproc(case: Case, keep_full_truth: bool = False, wall_limit_s: float | None = None):
    """The RunRecord of the case flown in this process."""
    from hil_sim.campaign.scoring_truth import ScoringTruthLog
    from hil_sim.run_inproc import run_inproc

    return run_inproc(case_scenario(case), _setup(case), vehicle=_vehicle(case),
                      truth_log=None if keep_full_truth else ScoringTruthLog, wall_limit_s=wall_limit_s)


def _scenario_toml(case: Case, scenario, vehicle_ref: str) -> str:
    return "\n".join([
        f"name = {scenario.name!r}",
        f"description = {('campaign case ' + case.case)!r}",
        f"vehicle = {vehicle_ref!r}",
        f"mission = {str(scenario.mission_path)!r}",
        f"speed_command_m_s = {case.cruise_m_s!r}",
        f"time_limit_s = {case.time_limit_s!r}",
        "[home]", f"lat_deg = {scenario.home_lat_deg!r}", f"lon_deg = {scenario.home_lon_deg!r}",
        "[start]", f"north_m = {case.start_north_m!r}", f"east_m = {case.start_east_m!r}",
        f"depth_m = {case.start_depth_m!r}", f"heading_deg = {case.start_heading_deg!r}",
        f"u_m_s = {case.start_u_m_s!r}",
        "[current]", f"speed_kn = {case.current_kn!r}", f"toward_deg = {case.current_toward_deg!r}",
        f"vertical_m_s = {scenario.current_vertical_m_s!r}", ""])


def fly_udp(case: Case, run_dir: Path, wall_limit_s: float | None = None):
    """The RunRecord of the case flown by auv-sim and auv-autopilot over real UDP sockets (lockstep)."""
    from hil_sim.campaign.model_error import write_vehicle_file
    from hil_sim.run_hil import run_two_process
    from hil_sim.scenario import load_scenario

    run_dir.mkdir(parents=True, exist_ok=True)
    vehicle_ref = case.vehicle
    if case.model_error_pct != 0:
        vehicle_ref = str(write_vehicle_file(_vehicle(case), run_dir / "vehicle.toml"))
    path = run_dir / "scenario.toml"
    path.write_text(_scenario_toml(case, case_scenario(case), vehicle_ref))
    scenario = load_scenario(str(path))
    return run_two_process(scenario, _setup(case), link="udp", out_dir=run_dir, scenario_ref=str(path),
                           run_timeout_s=wall_limit_s)


def _worst(values):
    present = [v for v in values if v is not None]
    return max(present) if present else None


def result_from_metrics(metrics: dict) -> dict:
    """The results.csv measurements of one case from its metrics.json content."""
    waypoints = [w for w in metrics["waypoints"] if w.get("role") != "start"]
    reached = sum(1 for w in waypoints if w["reached"])
    out = {
        "all_reached": metrics["all_reached"],
        "waypoints_reached": reached,
        "waypoints_total": len(waypoints),
        "captured": reached / len(waypoints) if waypoints else 1.0,
        "mission_time_s": waypoints[-1]["t_s"] if metrics["all_reached"] and waypoints else None,
        "sim_time_s": metrics["sim_time_s"],
        "legs": [{key: leg[key] for key in ("name", "settled_xtrack_rms_m", "xtrack_max_abs_m",
                                             "settled_vtrack_rms_m", "vtrack_max_abs_m")}
                 for leg in metrics["legs"]],
    }
    for key in ("settled_xtrack_rms_m", "xtrack_max_abs_m", "settled_vtrack_rms_m", "vtrack_max_abs_m"):
        out[f"worst_{key}"] = _worst(leg[key] for leg in metrics["legs"])
    for key in ("rudder_reversals_per_min", "stern_reversals_per_min", "saturation_fraction",
                "max_abs_heading_correction_cmd_deg"):
        out[key] = metrics.get(key)
    out["failsafe_entries"] = metrics["failsafe_entries"]
    scores = metrics.get("mission_scores")
    out["all_waypoints_passed"] = (1.0 if scores["all_passed"] else 0.0) if scores else None
    out["worst_overshoot_m"] = scores["worst_overshoot_m"] if scores else None
    out["min_lane_coverage"] = scores["min_lane_coverage"] if scores else None
    out["mission_time_ratio"] = scores["time_ratio"] if scores else None
    return out


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}"[:500]


def run_case(case: Case, run_dir: str | None = None, wall_limit_s: float | None = None) -> dict:
    """Fly and score `case`. run_dir: also write the run folder there (full truth log, as `auv-hil run`).
    Returns {"case", "status" ("ok" | "error" | "timeout"), "error", "wall_s", "cpu_s", measurements...,
    "track"}."""
    from hil_sim.processes import HilRunError
    from hil_sim.run_folder import build_metrics, write_run_folder
    from hil_sim.run_inproc import WallLimitExceeded

    start = time.perf_counter()
    cpu_start = time.process_time()
    out = {"case": case.case, "status": "ok", "error": ""}
    try:
        with tempfile.TemporaryDirectory(prefix=f"campaign-{case.case}-") as scratch:
            if case.link == "udp":
                record = fly_udp(case, Path(run_dir or scratch), wall_limit_s)
            else:
                record = fly_inproc(case, keep_full_truth=run_dir is not None, wall_limit_s=wall_limit_s)
        metrics = write_run_folder(record, Path(run_dir)) if run_dir else build_metrics(record)
        out.update(result_from_metrics(metrics))
        north, east, depth = (record.truth.column(n)[::TRACK_EVERY_STEPS] for n in ("north_m", "east_m", "depth_m"))
        out["track"] = [north.tolist(), east.tolist(), depth.tolist()]
    except WallLimitExceeded as exc:
        out.update(status="timeout", error=_one_line(exc))
    except HilRunError as exc:
        status = "timeout" if "did not end within" in str(exc) else "error"
        out.update(status=status, error=_one_line(exc))
    except Exception as exc:      # a case that fails is a result, the campaign goes on
        out.update(status="error", error=_one_line(exc))
    out["wall_s"] = time.perf_counter() - start
    out["cpu_s"] = time.process_time() - cpu_start      # this process only (a UDP case's children are not in it)
    return out
