"""A small sub-command dispatcher shared by the command lines.

Each sub-command lives in its own module exposing `configure(parser)` and `run(args) -> int`, so a
command line is a table of names, and a module that fails to import fails only its own command.
"""
from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from firmware_iface.platform.cli_options import CommandLineError, OneLineArgumentParser


def build_parser(prog: str, description: str, commands: dict[str, tuple[str, str]]) -> argparse.ArgumentParser:
    parser = OneLineArgumentParser(prog=prog, description=description)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, (module_name, help_text) in commands.items():
        module = importlib.import_module(module_name)
        cmd_parser = sub.add_parser(name, help=help_text, description=help_text)
        module.configure(cmd_parser)
        cmd_parser.set_defaults(_run=module.run)
    return parser


def dispatch(prog: str, description: str, commands: dict[str, tuple[str, str]],
             argv: Sequence[str] | None = None) -> int:
    parser = build_parser(prog, description, commands)
    args = parser.parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except CommandLineError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
