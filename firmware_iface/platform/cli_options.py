"""What the two HIL processes' command lines share: one-line usage errors and the options of a HIL process.

    p = OneLineArgumentParser(prog="auv-sim", description=...)
    add_link_option(p, "HIL link: udpout:HOST:PORT ...")
    add_clock_mode_options(p, lockstep_help=..., realtime_help=...)
    add_process_options(p)          # --fault, --signing-key, --parent-pid, --no-rt
    check_link_guards(args)         # CommandLineError naming a bad --fault or --signing-key

Both `auv-autopilot` (autopilot/app/cli.py) and `auv-sim` (hil_sim/commands/serve.py) build on it, so an
option means the same in both. What differs per process (which files --out holds, what --duration-s counts)
is passed in as help text.
"""
from __future__ import annotations

import argparse
from pathlib import Path


class CommandLineError(Exception):
    """A bad value on the command line or in a file it names: printed as one line, exit status 2."""


class OneLineArgumentParser(argparse.ArgumentParser):
    """argparse whose usage errors are one line naming the bad argument and value (exit status 2),
    like every other command-line error here; the full usage stays one `--help` away."""

    def error(self, message: str):
        one_line = " ".join(message.split())
        self.exit(2, f"{self.prog}: error: {one_line} (see {self.prog} --help)\n")


def add_link_option(p: argparse.ArgumentParser, help_text: str) -> None:
    """--link URL (required): the HIL link."""
    p.add_argument("--link", required=True, metavar="URL", help=help_text)


def add_clock_mode_options(p: argparse.ArgumentParser, *, lockstep_help: str, realtime_help: str) -> None:
    """--lockstep (default) | --realtime, into args.lockstep."""
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--lockstep", dest="lockstep", action="store_true", default=True, help=lockstep_help)
    mode.add_argument("--realtime", dest="lockstep", action="store_false", help=realtime_help)


def add_run_folder_options(p: argparse.ArgumentParser, *, out_help: str, duration_help: str) -> None:
    """--out DIR and --duration-s S."""
    p.add_argument("--out", type=Path, metavar="DIR", help=out_help)
    p.add_argument("--duration-s", type=float, metavar="S", help=duration_help)


def add_process_options(p: argparse.ArgumentParser) -> None:
    """--fault SPEC, --signing-key FILE (the HIL link's guards), --parent-pid PID and --no-rt."""
    p.add_argument("--fault", metavar="SPEC", default=None,
                   help="inject faults on the HIL link, e.g. loss=0.1,dup=0.02,reorder=0.02,delay-ms=50,"
                        "jitter-ms=20,corrupt=0.01,seed=7 (docs/faults.md)")
    p.add_argument("--signing-key", type=Path, metavar="FILE",
                   help="sign the HIL link with this key file; unsigned or wrongly signed frames are refused "
                        "(docs/security.md)")
    p.add_argument("--parent-pid", type=int, metavar="PID",
                   help="exit when this parent process dies (set by auv-hil run)")
    p.add_argument("--no-rt", action="store_true",
                   help="real time: do not apply SCHED_FIFO, mlockall, timer slack, GC freeze")


def check_link_guards(args: argparse.Namespace) -> None:
    """CommandLineError naming a bad --fault spec or --signing-key file, before any link is opened."""
    from firmware_iface.fault_injection import FaultSpec
    from firmware_iface.signing import SigningKeyError, load_key_file

    if args.fault:
        try:
            FaultSpec.parse(args.fault)
        except ValueError as exc:
            raise CommandLineError(f"--fault: {exc}") from exc
    if args.signing_key is not None:
        try:
            load_key_file(args.signing_key)
        except (SigningKeyError, OSError) as exc:
            raise CommandLineError(f"--signing-key: {exc}") from exc
