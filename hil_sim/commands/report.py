"""`auv-hil report DIR [DIR2 ...]`: PNG plots in the manner of the paper's Figs. 4-10, and an index."""
from __future__ import annotations

import argparse
from pathlib import Path

from hil_sim.cli_dispatch import CommandLineError


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dirs", nargs="+", type=Path, metavar="DIR",
                        help="run folder(s) from `auv-hil run --out DIR`; two or more are overlaid "
                             "(solid, dashed, ...), e.g. paper and paper-current")
    parser.add_argument("--out", type=Path, metavar="PLOTDIR",
                        help="where the PNGs and report.md go (default DIR/plots of the first DIR)")
    parser.add_argument("--scenario", metavar="NAME_OR_TOML",
                        help="take the waypoints from this scenario instead of the one metrics.json names")


def run(args: argparse.Namespace) -> int:
    from hil_sim.report import ReportError, write_report

    try:
        result = write_report(args.dirs, args.out, args.scenario)
    except ReportError as exc:
        raise CommandLineError(str(exc)) from None
    for png in result.pngs:
        print(f"  {png}")
    print(f"report: {len(result.pngs)} plots in {result.out_dir}; index {result.index_path}")
    return 0
