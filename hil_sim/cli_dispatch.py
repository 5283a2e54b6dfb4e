"""A small sub-command dispatcher shared by the command lines.

Each sub-command lives in its own module exposing `configure(parser)` and `run(args) -> int`, so a
command line is a table of names. A module is imported only when its command is chosen (or its own
`--help` asked), so `--help` lists every command without importing any, and a module that fails to
import fails only its own command: one line, exit status 3.
"""
from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence
from functools import partial

from firmware_iface.platform.cli_options import CommandLineError, OneLineArgumentParser


class CommandUnavailable(Exception):
    """A sub-command whose module failed to import or to configure its options (exit status 3)."""


class _LazyCommands(argparse._SubParsersAction):
    """Sub-parsers completed by their loader when their command is chosen, just before they parse."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.loaders: dict[str, Callable[[argparse.ArgumentParser], None]] = {}

    def __call__(self, parser, namespace, values, option_string=None):
        loader = self.loaders.pop(values[0], None)
        if loader is not None:
            loader(self._name_parser_map[values[0]])
        super().__call__(parser, namespace, values, option_string)


def _default_setup(cmd_parser: argparse.ArgumentParser, module) -> None:
    module.configure(cmd_parser)
    cmd_parser.set_defaults(_run=module.run)


def _load(name: str, module_name: str, setup, cmd_parser: argparse.ArgumentParser) -> None:
    try:
        setup(cmd_parser, importlib.import_module(module_name))
    except Exception as exc:
        raise CommandUnavailable(f"command {name!r} is unavailable: {module_name} failed to load "
                                 f"({type(exc).__name__}: {' '.join(str(exc).split())})") from exc


def add_commands(parser: argparse.ArgumentParser, commands: dict[str, tuple[str, str]], *, dest: str = "command",
                 metavar: str = "COMMAND", setup=_default_setup) -> None:
    """One sub-command per entry {name: (module name, help)}; `setup(cmd_parser, module)` runs when the
    command is chosen (default: module.configure(cmd_parser), and args._run = module.run)."""
    sub = parser.add_subparsers(dest=dest, metavar=metavar, action=_LazyCommands)
    sub.required = True
    for name, (module_name, help_text) in commands.items():
        sub.add_parser(name, help=help_text, description=help_text)
        sub.loaders[name] = partial(_load, name, module_name, setup)


def build_parser(prog: str, description: str, commands: dict[str, tuple[str, str]]) -> argparse.ArgumentParser:
    parser = OneLineArgumentParser(prog=prog, description=description)
    add_commands(parser, commands)
    return parser


def dispatch(prog: str, description: str, commands: dict[str, tuple[str, str]],
             argv: Sequence[str] | None = None) -> int:
    parser = build_parser(prog, description, commands)
    try:
        args = parser.parse_args(argv)
        return int(args._run(args) or 0)
    except CommandLineError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except CommandUnavailable as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
