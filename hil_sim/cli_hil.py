"""`auv-hil`: run scenarios end to end, write reports, run benchmarks."""
from __future__ import annotations

import sys

from hil_sim.cli_dispatch import dispatch

COMMANDS = {
    "run": ("hil_sim.commands.run", "run a reference scenario end to end and keep the run folder"),
    "design": ("hil_sim.commands.design", "design the sliding-mode gains for a vehicle at a cruise speed"),
    "vehicle": ("hil_sim.commands.vehicle", "check a vehicle file: steady speed, turning circle, pitch response"),
    "report": ("hil_sim.commands.report", "PNG plots of run folders in the manner of the paper's Figs. 4-10"),
    "demo": ("hil_sim.commands.demo", "the reference mission through the two-process UDP HIL bench, with plots"),
    "bench": ("hil_sim.commands.bench", "run a benchmark (plant, timing, hil, campaign, loiter, all): its figures"),
    "campaign": ("hil_sim.commands.campaign", "fly every case of a campaign spec (currents, speeds, model error...)"),
}


def main(argv=None) -> int:
    return dispatch("auv-hil", __doc__, COMMANDS, argv)


if __name__ == "__main__":
    sys.exit(main())
