"""Survey of fixed - float differences against the derived bound (prints a table; not a test).

    .venv/bin/python tests/autopilot/fixed_vs_float_survey.py [frames_per_cell]

Cells: near/far from the track x paper/design-like gains x sat/tanh; unsaturated outputs only for the
actuator rows. The numbers in docs/fixed-point.md come from this script with the default 300.
"""
import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import test_fixed_vs_float as T  # noqa: E402

from autopilot.frame import frame_step, initial_frame_state  # noqa: E402
from autopilot.mission import Mission, MissionError  # noqa: E402


def main(per_cell: int = 300) -> None:
    rng = random.Random(5)
    rows = {"rudder_rad": [], "stern_rad": [], "rpm": [], "d1_m": [], "d2_m": []}
    skipped = trials = 0
    for near in (True, False):
        for gains in T.GAINS.values():
            for func in (1, 2):
                n = 0
                while n < per_cell:
                    pts = [(rng.uniform(-1500, 1500), rng.uniform(-1500, 1500), rng.uniform(0, 200)) for _ in range(3)]
                    try:
                        mission = Mission.from_points(pts)
                    except MissionError:
                        continue
                    n += 1
                    trials += 1
                    u1 = lambda: rng.uniform(-1, 1)  # noqa: E731
                    nav = T.place_nav(mission, rng.uniform(0, 2.2), near, rng.uniform(0, 0.9), (u1(), u1(), u1()),
                                      u1(), u1(), (u1(), u1(), u1(), u1()))
                    cf, cq = T.configs(mission, gains, func)
                    fc, _, fi = frame_step(cf, initial_frame_state(cf), nav)
                    qc, _, qi = frame_step(cq, initial_frame_state(cq), nav)
                    b = T.frame_bounds(cf, gains, nav, fi, T.remember(T.Memory(), cf, nav, fi))
                    if T.near_a_discontinuity(cf, nav, fi, b) or T.saturation_edges_differ(fi, qi):
                        skipped += 1
                        continue
                    if not fi.rudder_saturated:
                        rows["rudder_rad"].append((abs(qc.rudder_rad - fc.rudder_rad), b.rudder))
                    if not fi.stern_saturated:
                        rows["stern_rad"].append((abs(qc.stern_plane_rad - fc.stern_plane_rad), b.stern))
                    rows["rpm"].append((abs(qc.propeller_rpm - fc.propeller_rpm), b.rpm))
                    rows["d1_m"].append((abs(qi.d1_m - fi.d1_m), b.d1))
                    rows["d2_m"].append((abs(qi.d2_m - fi.d2_m), b.d2))
    print(f"frames {trials}, skipped near a discontinuity {skipped}")
    print(f"{'quantity':11s} {'n':>5s} {'worst err':>10s} {'worst bound':>12s} {'median bound':>13s} "
          f"{'err/bound':>10s}")
    for name, r in rows.items():
        bounds = sorted(x[1] for x in r)
        print(f"{name:11s} {len(r):5d} {max(x[0] for x in r):10.3g} {bounds[-1]:12.3g} {bounds[len(r) // 2]:13.3g} "
              f"{max(x[0] / x[1] for x in r):10.3f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 300)
