"""Parameter files: `NAME VALUE` lines, as MAVProxy's `param save` / `param load` write and read them.

    # comment (also after a value)
    GUID_H_KP        0.1
    FRAME_PERIOD_MS  500

Separators: spaces, tabs or one comma (Mission Planner's NAME,VALUE). A file may list only some
parameters: the others keep the values of the base set. Refused, with a ParamFileError naming the line:
a line that is not NAME VALUE, an unknown name, a name given twice, a value that is not a number, or one
the parameter table refuses (out of range, not finite, a fraction for an integer parameter).
The text functions are pure; `load_param_file` / `save_param_file` only add the file access.
"""
from __future__ import annotations

from pathlib import Path

from autopilot.params import PARAM_DEFS, PARAM_TABLE, ParamError, ParamSet

HEADER = "# auv-autopilot parameters: NAME VALUE (units and ranges: docs/ground-station.md)"


class ParamFileError(ValueError):
    """A parameter file that cannot be loaded; the message names the line."""


def format_param_file(params: ParamSet) -> str:
    """Every parameter as `NAME VALUE`, in table order (integers without a fraction, floats as the
    shortest text that reads back to the same value)."""
    lines = [HEADER]
    for d, value in zip(PARAM_TABLE, params.values):
        lines.append(f"{d.name:<16} {int(value) if d.integer else repr(float(value))}")
    return "\n".join(lines) + "\n"


def parse_param_file(text: str, base: ParamSet | None = None) -> ParamSet:
    """The parameter set `base` (default: the table's defaults) with the file's values applied."""
    params = ParamSet.default() if base is None else base
    seen: dict[str, int] = {}
    for line_no, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        fields = line.replace(",", " ", 1).split()
        if len(fields) != 2:
            raise ParamFileError(f"line {line_no}: expected NAME VALUE, got {raw.strip()!r}")
        name, value_text = fields
        if name not in PARAM_DEFS:
            raise ParamFileError(f"line {line_no}: unknown parameter {name!r}")
        if name in seen:
            raise ParamFileError(f"line {line_no}: parameter {name} already set on line {seen[name]}")
        seen[name] = line_no
        try:
            value = float(value_text)
        except ValueError:
            raise ParamFileError(f"line {line_no}: {name} value {value_text!r} is not a number") from None
        try:
            params = params.with_value(name, value)
        except ParamError as exc:
            raise ParamFileError(f"line {line_no}: {exc}") from None
    return params


def load_param_file(path: str | Path, base: ParamSet | None = None) -> ParamSet:
    """Read and parse a parameter file; ParamFileError naming the file and the line, or the OS error."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ParamFileError(f"{path}: {exc.strerror or exc}") from exc
    except UnicodeDecodeError as exc:
        raise ParamFileError(f"{path}: not a text file ({exc.reason})") from exc
    try:
        return parse_param_file(text, base)
    except ParamFileError as exc:
        raise ParamFileError(f"{path}: {exc}") from None


def save_param_file(path: str | Path, params: ParamSet) -> None:
    """Write `format_param_file(params)` to `path`."""
    Path(path).write_text(format_param_file(params))
