"""`auv-hil bench campaign`: campaign throughput, serial and on a process pool, and where a case's time goes.

Runs the first --cases cases of a spec (default the shipped robustness spec) once per worker count in
--workers (default 1 and the core count), each into a fresh folder, and prints wall time, cases per
minute and the speed-up over the first count; the results must be the same for every count (checked).
CPU seconds per case (process time of the serial run) give a figure that the machine's other load does not
inflate: cores x 60 / cpu_s is what idle cores would run.
--profile adds a cProfile of one case, its own time grouped by part: plant (RK4 and forces), truth log,
firmware (autopilot), metrics, the rest. The goal is 100 cases/min on 2 cores.
"""
from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import tempfile
import time
from pathlib import Path

GOAL_CASES_PER_MIN = 100.0
DEFAULT_SPEC = Path(__file__).resolve().parent.parent / "campaigns" / "robustness.toml"
PARTS = (("plant", ("hil_sim/plant",)), ("truth log", ("truth_log", "scoring_truth")),
         ("firmware", ("autopilot/", "firmware_iface/")), ("metrics", ("hil_sim/metrics", "run_folder")))


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--spec", type=Path, default=DEFAULT_SPEC, help="campaign spec (default robustness.toml)")
    parser.add_argument("--cases", type=int, default=12, help="how many of its cases (the first N; default 12)")
    parser.add_argument("--workers", default=None, metavar="N,N",
                        help="worker counts to compare, comma-separated (default 1 and the core count)")
    parser.add_argument("--profile", action="store_true", help="also profile one case and group its time by part")


def _part(filename: str) -> str:
    for name, keys in PARTS:
        if any(k in filename for k in keys):
            return name
    return "other"


def profile_case(case) -> dict:
    """Share of one case's own time (cProfile tottime) per part, and its profiled wall time."""
    from hil_sim.campaign.execute import run_case

    profiler = cProfile.Profile()
    start = time.perf_counter()
    profiler.runcall(run_case, case)
    wall = time.perf_counter() - start
    stats = pstats.Stats(profiler).stats
    totals: dict[str, float] = {}
    for (filename, _line, _name), (_cc, _nc, tottime, _ct, _callers) in stats.items():
        part = _part(filename.replace("\\", "/"))
        totals[part] = totals.get(part, 0.0) + tottime
    total = sum(totals.values())
    return {"profiled_wall_s": round(wall, 3),
            "share": {k: round(v / total, 3) for k, v in sorted(totals.items(), key=lambda kv: -kv[1])}}


def run(args: argparse.Namespace) -> int:
    from hil_sim.campaign.cases import expand
    from hil_sim.campaign.results import MACHINE_COLUMNS, read_rows
    from hil_sim.campaign.runner import ExecutorChoice, run_campaign
    from hil_sim.campaign.spec import SpecError, load_spec
    from hil_sim.cli_dispatch import CommandLineError

    try:
        spec = load_spec(args.spec)
        cases = expand(spec)[: args.cases]
    except SpecError as exc:
        raise CommandLineError(str(exc)) from None
    if args.cases < 1:
        raise CommandLineError(f"--cases {args.cases}: must be at least 1")
    cores = os.cpu_count() or 1
    try:
        counts = [int(x) for x in args.workers.split(",")] if args.workers else sorted({1, cores})
    except ValueError:
        raise CommandLineError(f"--workers {args.workers!r}: expected counts like 1,2") from None
    if any(n < 1 for n in counts):
        raise CommandLineError(f"--workers {args.workers!r}: counts must be at least 1")
    runs = []
    reference = None
    with tempfile.TemporaryDirectory(prefix="bench-campaign-") as scratch:
        for n in counts:
            out = Path(scratch) / f"w{n}"
            figures = run_campaign(spec, cases, out, ExecutorChoice(workers=n), spec_arg=str(args.spec),
                                   plots=False, progress=_quiet(len(cases)))
            rows = [{k: v for k, v in r.items() if k not in MACHINE_COLUMNS} for r in read_rows(out / "results.csv")]
            reference = rows if reference is None else reference
            cpu = [float(r["cpu_s"]) for r in read_rows(out / "results.csv") if r["cpu_s"]]
            runs.append({"workers": n, "wall_s": figures["wall_s"], "cases_per_min": figures["cases_per_min"],
                         "same_results": rows == reference, "errors": figures["errors"] + figures["timeouts"],
                         "sim_s_total": round(sum(float(r["sim_time_s"] or 0) for r in rows), 1),
                         "cpu_s_per_case": round(sum(cpu) / len(cpu), 3) if cpu else None})
    base = runs[0]["wall_s"]
    for r in runs:
        r["speedup"] = round(base / r["wall_s"], 2) if r["wall_s"] > 0 else None
    result = {"spec": str(args.spec), "cases": len(cases), "cores": cores, "load_avg_1min": os.getloadavg()[0],
              "runs": runs, "goal_cases_per_min": GOAL_CASES_PER_MIN}
    if args.profile:
        result["profile"] = profile_case(cases[0])
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(f"campaign bench: {len(cases)} cases of {args.spec.name} on {cores} cores "
              f"(1-min load average {result['load_avg_1min']:.1f} at the end)")
        for r in runs:
            print(f"  workers {r['workers']}: {r['wall_s']:.1f} s wall, {r['cases_per_min']:.1f} cases/min, "
                  f"speed-up {r['speedup']}x, {r['sim_s_total']:.0f} s simulated, "
                  f"results {'identical' if r['same_results'] else 'DIFFER'}")
        cpu = runs[0]["cpu_s_per_case"]
        if cpu:
            print(f"  CPU time per case {cpu:.2f} s (serial run; the load does not inflate it): "
                  f"{cores} idle cores would run about {cores * 60.0 / cpu:.0f} cases/min")
        best = max(r["cases_per_min"] for r in runs)
        print(f"  goal {GOAL_CASES_PER_MIN:.0f} cases/min: best here {best:.1f} ({best / GOAL_CASES_PER_MIN:.0%})")
        if args.profile:
            prof = result["profile"]
            print(f"  one case profiled ({prof['profiled_wall_s']:.1f} s under cProfile): "
                  + ", ".join(f"{k} {v:.0%}" for k, v in prof["share"].items()))
    return 0 if all(r["same_results"] for r in runs) else 1


def _quiet(total: int):
    from hil_sim.campaign.progress import Progress

    return Progress(total, quiet=True)
