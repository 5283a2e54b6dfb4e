"""`auv-hil bench NAME`: each benchmark is a module hil_sim.bench.NAME with configure/run."""
from __future__ import annotations

import argparse
import importlib

BENCHMARKS = {
    "plant": "µs per RK4 step of the full 6-DOF model, and steps per second",
    "timing": "the 2 Hz executive: release jitter, overruns, skips, frame compute",
    "hil": "real-time factor of a lockstep two-process HIL run over UDP",
    "campaign": "campaign throughput (cases/min) serial and on a process pool, and where a case's time goes",
}


def configure(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="bench", metavar="NAME")
    sub.required = True
    for name, help_text in BENCHMARKS.items():
        bench_parser = sub.add_parser(name, help=help_text, description=help_text)
        bench_parser.add_argument("--json", action="store_true", help="print the figures as one JSON object")
        try:
            module = importlib.import_module(f"hil_sim.bench.{name}")
        except ImportError:
            module = None
        if module is not None:
            module.configure(bench_parser)
        bench_parser.set_defaults(_bench_module=module, _bench_name=name)


def run(args: argparse.Namespace) -> int:
    if args._bench_module is None:
        print(f"auv-hil bench: the '{args._bench_name}' benchmark is not built yet")
        return 2
    return int(args._bench_module.run(args) or 0)
