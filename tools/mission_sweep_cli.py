"""Missions x currents x parameter sets at one cruise speed, scored from truth; one line per run.

    python tools/mission_sweep_cli.py SETS_JSON MISSIONS CURRENTS_JSON [CRUISE]
    python tools/mission_sweep_cli.py '{"ilos":[],"paper_obs":[["GUID_LAW",0]]}' lawnmower '[[0,0],[1.0,200]]'

Until `auv-hil campaign` is merged, this is how docs/guidance.md's tables were measured (it also appends every
run's scores to mission_sweep_out.jsonl in the working directory).
"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from mission_sweep import run  # noqa: E402


def main():
    sets = json.loads(sys.argv[1])
    missions = sys.argv[2].split(",")
    currents = json.loads(sys.argv[3])
    cruise = float(sys.argv[4]) if len(sys.argv) > 4 else 1.5
    cases = [(m, kn, tw, cruise, [tuple(x) for x in over]) for over in sets.values() for m in missions
             for kn, tw in currents]
    with open("mission_sweep_out.jsonl", "a") as out:
        for r in run(cases):
            c = r["case"]
            name = [k for k, v in sets.items() if [tuple(x) for x in v] == list(c[4])][0]
            r["set"] = name
            out.write(json.dumps(r) + "\n")
            lanes = [leg["coverage"] for leg in r["legs"] if leg["flown"] and leg["length_m"] >= 200]
            ratio = r["time_ratio"] and round(r["time_ratio"], 2)
            worst = r["worst_settled_xtrack_m"] and round(r["worst_settled_xtrack_m"], 2)
            print(f"{name:10s} {c[0]:12s} {c[1]} {c[2]:4d} {c[3]} done={int(r['complete'])} "
                  f"pass={int(r['all_passed'])} t={ratio} worst={worst} over={round(r['worst_overshoot_m'], 1)} "
                  f"lanecov={min(lanes) if lanes else None} ref={r.get('ref_settled')}", flush=True)


if __name__ == "__main__":
    main()
