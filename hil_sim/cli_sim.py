"""`auv-sim`: the vehicle process, and standard manoeuvres of the plant alone.

    auv-sim --link URL [--lockstep | --realtime] ...     the HIL simulator (hil_sim.commands.serve)
    auv-sim maneuver steady|turn|zigzag ... --json        the plant alone

A first argument that is not a known sub-command starts the simulator, so `auv-sim --link ...` works.
"""
from __future__ import annotations

import sys

from hil_sim.cli_dispatch import CommandLineError, dispatch

COMMANDS = {
    "maneuver": ("hil_sim.commands.maneuver", "standard manoeuvres of the plant alone (steady, turn, zigzag)"),
}


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in COMMANDS:
        return dispatch("auv-sim", __doc__, COMMANDS, argv)
    from hil_sim.commands import serve

    args = serve.build_parser().parse_args(argv)
    try:
        return serve.run(args)
    except CommandLineError as exc:
        print(f"auv-sim: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
