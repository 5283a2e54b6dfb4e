"""Reading a TOML file with one-line errors: the file's read, UTF-8 decode and TOML parse, each failure a
`error(message)` that names the file (`label`) and says which step failed, never a traceback.

    data = read_toml(path, ScenarioError, label=str(path), what="the scenario file")

Messages: "<label>: cannot read <what> (<strerror>)<hint>", "<label>: not UTF-8 text (<reason> at byte <n>)",
"<label>: not valid TOML: <tomllib's message on one line>" (tomllib raises ValueError also for an integer of
more than 4300 digits). A copy of this module lives in hil_sim/toml_file.py: the autopilot may not
import hil_sim, nor hil_sim.vehicle (the plant) the autopilot (the import-linter contracts in pyproject.toml),
and both must say the same (tests/architecture).
"""
from __future__ import annotations

import tomllib
from pathlib import Path


def read_text(path: Path, error: type[Exception], *, label: str, what: str, hint: str = "") -> str:
    """The file's text (UTF-8); `error` for a file that cannot be read or is not UTF-8."""
    try:
        return Path(path).read_bytes().decode("utf-8")
    except OSError as exc:
        raise error(f"{label}: cannot read {what} ({exc.strerror}){hint}") from None
    except UnicodeDecodeError as exc:
        raise error(f"{label}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None


def parse_toml(text: str, error: type[Exception], *, label: str) -> dict:
    """The TOML document of `text`; `error` naming `label` when it is not valid TOML."""
    try:
        return tomllib.loads(text)
    except ValueError as exc:   # TOMLDecodeError, or an integer of more than 4300 digits
        raise error(f"{label}: not valid TOML: {' '.join(str(exc).split())}") from None


def read_toml(path: Path, error: type[Exception], *, label: str, what: str, hint: str = "") -> dict:
    """read_text, then parse_toml."""
    return parse_toml(read_text(path, error, label=label, what=what, hint=hint), error, label=label)
