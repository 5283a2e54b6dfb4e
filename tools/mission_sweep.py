"""Fly missions x currents x cruise x parameter sets with run_inproc; score with hil_sim.mission_scores."""
import dataclasses, json, math, sys, itertools
from multiprocessing import Pool
from pathlib import Path
from hil_sim.scenario import load_scenario, KNOT_M_S
from hil_sim.run_inproc import run_inproc, AutopilotSetup, load_mission
from hil_sim.mission_scores import score_mission
from hil_sim.run_folder import build_metrics
from autopilot.params import ParamSet

ROOT = Path(__file__).resolve().parents[1] / 'hil_sim'

def scenario_for(mission, kn, toward, cruise, offset=30.0):
    base = load_scenario('paper')
    if mission == 'paper':
        return dataclasses.replace(base, current_speed_m_s=kn*KNOT_M_S, current_toward_rad=math.radians(toward),
                                   speed_command_m_s=cruise, start_u_m_s=cruise, time_limit_s=2000.0)
    path = ROOT / 'missions' / f'{mission}.waypoints'
    sc = dataclasses.replace(base, mission_path=path)
    wps = load_mission(sc).mission.waypoints
    a, b = wps[0], wps[1]
    h = math.atan2(b.east_m - a.east_m, b.north_m - a.north_m)
    return dataclasses.replace(sc, start_north_m=a.north_m - offset*math.sin(h), start_east_m=a.east_m + offset*math.cos(h),
                               start_depth_m=a.depth_m, start_heading_rad=h, start_u_m_s=cruise, speed_command_m_s=cruise,
                               current_speed_m_s=kn*KNOT_M_S, current_toward_rad=math.radians(toward), time_limit_s=4000.0)

def fly(case):
    mission, kn, toward, cruise, over = case
    sc = scenario_for(mission, kn, toward, cruise)
    rec = run_inproc(sc, AutopilotSetup(param_overrides=tuple(over)))
    mf = load_mission(sc)
    speeds = tuple(min(u, rec.params['SPD_MAX_M_S']) for u in mf.mission.leg_speeds_m_s(rec.params['SPD_CRUISE_M_S']))
    cn = sc.current_speed_m_s*math.cos(sc.current_toward_rad); ce = sc.current_speed_m_s*math.sin(sc.current_toward_rad)
    s = score_mission(rec.truth.as_dict(), rec.frames.as_dict(), rec.waypoints_ned, rec.turn_plans, speeds, cn, ce, rec.mission_complete)
    out = {k: v for k, v in s.items() if k != 'legs'}
    out['legs'] = [{k: (round(v, 3) if isinstance(v, float) else v) for k, v in r.items()} for r in s['legs']]
    out['case'] = case
    if mission == 'paper':
        m = build_metrics(rec)
        out['ref_settled'] = [round(l['settled_xtrack_rms_m'] or -1, 3) for l in m['legs']]
    return out

def run(cases, procs=2):
    with Pool(procs) as p:
        return p.map(fly, cases)

if __name__ == '__main__':
    cases = json.loads(sys.argv[1])
    res = run([tuple(c) for c in cases])
    for r in res:
        print(json.dumps(r))
