"""Fly a mission with a scenario's vehicle over hil_sim.run_inproc and score it (hil_sim.mission_scores).

A mission other than the paper's starts at its first waypoint, 30 m right of the first leg, heading along it.
"""
import dataclasses
import math
from multiprocessing import Pool
from pathlib import Path

from hil_sim.mission_scores import score_mission
from hil_sim.run_folder import build_metrics
from hil_sim.run_inproc import AutopilotSetup, load_mission, run_inproc
from hil_sim.scenario import KNOT_M_S, load_scenario

ROOT = Path(__file__).resolve().parents[1] / "hil_sim"


def scenario_for(mission, kn, toward, cruise, offset=30.0):
    base = load_scenario("paper")
    current = dict(current_speed_m_s=kn * KNOT_M_S, current_toward_rad=math.radians(toward),
                   speed_command_m_s=cruise, start_u_m_s=cruise)
    if mission == "paper":
        return dataclasses.replace(base, time_limit_s=2000.0, **current)
    sc = dataclasses.replace(base, mission_path=ROOT / "missions" / f"{mission}.waypoints")
    a, b = load_mission(sc).mission.waypoints[:2]
    h = math.atan2(b.east_m - a.east_m, b.north_m - a.north_m)
    return dataclasses.replace(sc, start_north_m=a.north_m - offset * math.sin(h),
                               start_east_m=a.east_m + offset * math.cos(h), start_depth_m=a.depth_m,
                               start_heading_rad=h, time_limit_s=4000.0, **current)


def fly(case):
    mission, kn, toward, cruise, over = case
    sc = scenario_for(mission, kn, toward, cruise)
    rec = run_inproc(sc, AutopilotSetup(param_overrides=tuple(over)))
    top = rec.params["SPD_MAX_M_S"]
    speeds = tuple(min(u, top) for u in load_mission(sc).mission.leg_speeds_m_s(rec.params["SPD_CRUISE_M_S"]))
    cn = sc.current_speed_m_s * math.cos(sc.current_toward_rad)
    ce = sc.current_speed_m_s * math.sin(sc.current_toward_rad)
    s = score_mission(rec.truth.as_dict(), rec.frames.as_dict(), rec.waypoints_ned, rec.turn_plans, speeds, cn, ce,
                      rec.mission_complete)
    out = {k: v for k, v in s.items() if k != "legs"}
    out["legs"] = [{k: (round(v, 3) if isinstance(v, float) else v) for k, v in row.items()} for row in s["legs"]]
    out["case"] = case
    if mission == "paper":
        out["ref_settled"] = [round(leg["settled_xtrack_rms_m"] or -1, 3) for leg in build_metrics(rec)["legs"]]
    return out


def run(cases, procs=2):
    with Pool(procs) as pool:
        return pool.map(fly, cases)
