"""`auv-sim`: the vehicle process, and standard manoeuvres of the plant alone."""
from __future__ import annotations

import sys

from hil_sim.cli_dispatch import dispatch

COMMANDS = {
    "maneuver": ("hil_sim.commands.maneuver", "standard manoeuvres of the plant alone (steady, turn, zigzag)"),
}


def main(argv=None) -> int:
    return dispatch("auv-sim", __doc__, COMMANDS, argv)


if __name__ == "__main__":
    sys.exit(main())
