"""`auv-hil run`: fly a reference scenario end to end and keep the run folder."""
from __future__ import annotations

import argparse
from pathlib import Path

from hil_sim.cli_dispatch import CommandLineError

LINKS = ("inproc", "udp", "pty")


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="paper", help="scenario name (paper, paper-current) or .toml path")
    parser.add_argument("--link", choices=LINKS, default="inproc",
                        help="inproc: one process; udp / pty: two processes over MAVLink (default inproc)")
    parser.add_argument("--out", type=Path, help="run folder (default runs/SCENARIO-LINK)")
    parser.add_argument("--gains", default="nps_auv_u1p5", help="gains file name or path (default nps_auv_u1p5)")
    parser.add_argument("--arith", choices=("float", "fixed"), default="float", help="autopilot arithmetic")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="override an autopilot parameter (repeatable)")
    parser.add_argument("--json", action="store_true", help="print metrics.json instead of the summary")


def parse_param_overrides(items) -> tuple[tuple[str, float], ...]:
    out = []
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise CommandLineError(f"--param {item!r}: expected NAME=VALUE")
        try:
            number = float(value)
        except ValueError:
            number = value
        out.append((name.strip(), number))
    return tuple(out)


def run(args: argparse.Namespace) -> int:
    import json

    from autopilot.gains import GainsError
    from autopilot.mission import MissionError
    from autopilot.params import ParamError
    from hil_sim.run_folder import summary_table, write_run_folder
    from hil_sim.run_inproc import AutopilotSetup
    from hil_sim.scenario import ScenarioError, load_scenario

    try:
        scenario = load_scenario(args.scenario)
        setup = AutopilotSetup(gains=args.gains, arith=args.arith, param_overrides=parse_param_overrides(args.param))
        setup.params(scenario)
    except (ScenarioError, ParamError) as exc:
        raise CommandLineError(str(exc)) from exc
    out = args.out or Path("runs") / f"{scenario.name}-{args.link}"
    try:
        if args.link == "inproc":
            from hil_sim.run_inproc import run_inproc
            record = run_inproc(scenario, setup)
        else:
            from hil_sim.run_hil import run_two_process
            record = run_two_process(scenario, setup, link=args.link, out_dir=out)
    except (GainsError, MissionError, FileNotFoundError) as exc:
        raise CommandLineError(str(exc)) from exc
    metrics = write_run_folder(record, out)
    if args.json:
        print(json.dumps(metrics, indent=2))
    else:
        print(summary_table(metrics))
        print(f"run folder: {out}")
    return 0 if metrics["all_reached"] else 1
