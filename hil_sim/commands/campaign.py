"""`auv-hil campaign SPEC.toml`: fly every case of a campaign spec and report (docs/campaigns.md).

Exit status: 0 every case finished and passed its bars, 1 a case failed a bar or did not finish,
2 a bad spec or command line, 130 interrupted (results.csv keeps the finished cases: --resume).
"""
from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path

from hil_sim.cli_dispatch import CommandLineError


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", type=Path, help="campaign spec (.toml), e.g. hil_sim/campaigns/robustness.toml")
    parser.add_argument("--out", type=Path, help="output folder (default runs/campaign-NAME)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="local worker processes (default: the core count; 1 = serial in this process)")
    where.add_argument("--dask", metavar="ADDRESS",
                       help="run on a Dask scheduler at ADDRESS (tcp://host:8786), or 'local' for a LocalCluster "
                            "(needs pip install -e '.[cluster]')")
    parser.add_argument("--dask-workers", type=int, metavar="N",
                        help="--dask local: worker processes (default: the core count)")
    parser.add_argument("--resume", action="store_true", help="keep the finished cases of OUT/results.csv")
    parser.add_argument("--case-timeout-s", type=float, default=600.0, metavar="S",
                        help="wall-clock limit per case; a case past it is recorded as a timeout (default 600)")
    parser.add_argument("--only", metavar="CASE",
                        help="rerun one case (its id or a unique prefix) alone, in this process, with a run folder")
    parser.add_argument("--limit", type=int, metavar="N", help="run only the first N cases (a quick sample)")
    parser.add_argument("--list", action="store_true", help="print the cases (id and factor values) and exit")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    parser.add_argument("--json", action="store_true", help="print the campaign's figures as one JSON object")


def _load(spec_path: Path):
    from hil_sim.campaign.cases import expand
    from hil_sim.campaign.spec import SpecError, load_spec

    try:
        spec = load_spec(spec_path)
        return spec, expand(spec)
    except SpecError as exc:
        raise CommandLineError(str(exc)) from None


def _pick(cases, prefix: str):
    matches = [c for c in cases if c.case.startswith(prefix)]
    if len(matches) != 1:
        found = "no case of this spec matches" if not matches else f"{len(matches)} cases of this spec match"
        raise CommandLineError(f"--only {prefix!r}: {found} (see --list)")
    return matches[0]


def _run_one(spec, case, args) -> int:
    from hil_sim.campaign.bars import evaluate
    from hil_sim.campaign.execute import run_case
    from hil_sim.run_folder import summary_table

    out = args.out or Path("runs") / f"campaign-{spec.name}" / "cases" / case.case
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CommandLineError(f"--out {out}: cannot create the run folder ({exc.strerror})") from None
    result = run_case(case, run_dir=str(out), wall_limit_s=args.case_timeout_s)
    passed, failed = evaluate(spec.bars, result)
    result.pop("track", None)
    if args.json:
        print(json.dumps({"case": _case_dict(case), "result": result, "bars_pass": passed,
                          "bars_failed": failed, "run_folder": str(out)}, indent=2))
    else:
        print(f"case {case.case}: " + ", ".join(f"{k} {v}" for k, v in _case_dict(case).items()
                                                 if k not in ("case", "index")))
        if result["status"] == "ok":
            print(summary_table(json.loads((out / "metrics.json").read_text())))
        else:
            print(f"{result['status']}: {result['error']}")
        print(f"bars: {'pass' if passed else 'FAIL ' + ' '.join(failed)}")
        print(f"run folder: {out}")
    return 0 if passed else 1


def _case_dict(case) -> dict:
    import dataclasses

    return {k: v for k, v in dataclasses.asdict(case).items()}


def run(args: argparse.Namespace) -> int:
    from hil_sim.campaign.executors import ExecutorUnavailable
    from hil_sim.campaign.progress import Progress
    from hil_sim.campaign.runner import ExecutorChoice, run_campaign

    if args.case_timeout_s is not None and not (math.isfinite(args.case_timeout_s) and args.case_timeout_s > 0):
        raise CommandLineError(f"--case-timeout-s {args.case_timeout_s}: must be a positive number of seconds")
    for name in ("workers", "dask_workers", "limit"):
        value = getattr(args, name)
        if value is not None and value < 1:
            raise CommandLineError(f"--{name.replace('_', '-')} {value}: must be at least 1")
    if args.dask_workers is not None and args.dask != "local":
        raise CommandLineError("--dask-workers needs --dask local")
    spec, cases = _load(args.spec)
    if args.limit is not None:
        cases = cases[: args.limit]
    if args.list:
        for case in cases:
            print(json.dumps(_case_dict(case)))
        return 0
    if args.only:
        return _run_one(spec, _pick(cases, args.only), args)
    out = args.out or Path("runs") / f"campaign-{spec.name}"
    if args.resume and not (out / "results.csv").exists():
        raise CommandLineError(f"--resume: {out / 'results.csv'} does not exist")
    cores = os.cpu_count() or 1
    workers = args.dask_workers or cores if args.dask else (args.workers or min(cores, max(1, len(cases))))
    choice = ExecutorChoice(workers=workers, dask=args.dask)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CommandLineError(f"--out {out}: cannot create the folder ({exc.strerror})") from None
    try:
        figures = run_campaign(spec, cases, out, choice, spec_arg=str(args.spec), resume=args.resume,
                               case_timeout_s=args.case_timeout_s, plots=not args.no_plots,
                               progress=Progress(len(cases), quiet=args.quiet or args.json))
    except ExecutorUnavailable as exc:
        raise CommandLineError(str(exc)) from None
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        print(f"campaign {figures['name']}: {figures['cases']} cases ({figures['cases_resumed']} resumed), "
              f"{figures['ok']} finished, {figures['errors']} errors, {figures['timeouts']} timeouts, "
              f"{figures['all_reached']} captured every waypoint; bars: {figures['passed']} pass, "
              f"{figures['failed']} fail")
        print(f"{figures['cases_run']} cases in {figures['wall_s']:.1f} s wall = {figures['cases_per_min']:.1f} "
              f"cases/min on {figures['executor']}")
        print(f"results: {out / 'results.csv'}  summary: {out / 'summary.md'}")
    return 0 if figures["failed"] == 0 else 1
