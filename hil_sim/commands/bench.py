"""`auv-hil bench NAME`: each benchmark is a module hil_sim.bench.NAME with configure/run, imported when chosen."""
from __future__ import annotations

import argparse

from hil_sim.cli_dispatch import add_commands

BENCHMARKS = {
    "plant": ("hil_sim.bench.plant", "µs per RK4 step of the full 6-DOF model, and steps per second"),
    "timing": ("hil_sim.bench.timing", "the 2 Hz executive: release jitter, overruns, skips, frame compute"),
    "hil": ("hil_sim.bench.hil", "real-time factor of a lockstep two-process HIL run over UDP"),
    "all": ("hil_sim.bench.all", "every benchmark as its own command; --markdown FILE writes docs/benchmarks.md"),
    "campaign": ("hil_sim.bench.campaign",
                 "campaign throughput (cases/min) serial and on a process pool, and where a case's time goes"),
    "loiter": ("hil_sim.bench.loiter", "a NAV_LOITER_TIME circle held in 0-1.5 kn of current, scored from truth"),
}


def _setup(bench_parser: argparse.ArgumentParser, module) -> None:
    bench_parser.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    module.configure(bench_parser)
    bench_parser.set_defaults(_bench_module=module)


def configure(parser: argparse.ArgumentParser) -> None:
    add_commands(parser, BENCHMARKS, dest="bench", metavar="NAME", setup=_setup)


def run(args: argparse.Namespace) -> int:
    return int(args._bench_module.run(args) or 0)
