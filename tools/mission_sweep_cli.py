"""Fly missions x currents x cruise x parameter sets over hil_sim.run_inproc and print the mission scores.

    python tools/mission_sweep_cli.py SETS_JSON MISSIONS CURRENTS_JSON [CRUISE]
    e.g. python tools/mission_sweep_cli.py '{"ilos":[],"paper_obs":[["GUID_LAW",0]]}' lawnmower,zigzag '[[0,0],[1.0,200]]' 1.5

Until `auv-hil campaign` is merged, this is how docs/guidance.md's tables were measured (appends rows to
mission_sweep_out.jsonl in the working directory).
"""
import sys, json; sys.path.insert(0, str(__import__('pathlib').Path(__file__).parent))
from mission_sweep import run
sets = json.loads(sys.argv[1])
missions = sys.argv[2].split(',')
currents = json.loads(sys.argv[3])
cruise = float(sys.argv[4]) if len(sys.argv) > 4 else 1.5
cases=[]
for name, over in sets.items():
    for m in missions:
        for kn, tw in currents:
            cases.append((m,kn,tw,cruise,[tuple(x) for x in over]))
res = run(cases)
out = open('mission_sweep_out.jsonl','a')
for r in res:
    c=r['case']; name=[k for k,v in sets.items() if [tuple(x) for x in v]==list(c[4])][0]
    r['set']=name; out.write(json.dumps(r)+'\n')
    lanes=[l['coverage'] for l in r['legs'] if l['flown'] and l['length_m']>=200]
    print(f"{name:10s} {c[0]:12s} {c[1]} {c[2]:4d} {c[3]} done={int(r['complete'])} pass={int(r['all_passed'])} t={r['time_ratio'] and round(r['time_ratio'],2)} worst={r['worst_settled_xtrack_m'] and round(r['worst_settled_xtrack_m'],2)} over={round(r['worst_overshoot_m'],1)} lanecov={min(lanes) if lanes else None} ref={r.get('ref_settled')}", flush=True)
