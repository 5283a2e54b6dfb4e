"""results.csv: one row per case, appended as each case ends, so an interrupted campaign keeps every
finished case and can be resumed.

Each row is written with one os.write of the whole line followed by fsync; a line cut short by a hard
kill has no newline and is dropped when the file is read back. When the campaign ends the file is
rewritten in case order (to a temporary file, then renamed over it). Floats are written with repr, so
they read back exactly.
"""
from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from hil_sim.campaign.cases import Case

FACTOR_COLUMNS = ("case", "mission", "vehicle", "sensors", "arith", "params", "cruise_m_s", "current_kn",
                  "current_toward_deg", "model_error_pct", "start_offset_m", "draw", "seed", "time_limit_s")
MEASURE_COLUMNS = ("status", "all_reached", "waypoints_reached", "waypoints_total", "captured", "mission_time_s",
                   "sim_time_s", "worst_settled_xtrack_rms_m", "worst_xtrack_max_abs_m",
                   "worst_settled_vtrack_rms_m", "worst_vtrack_max_abs_m", "rudder_reversals_per_min",
                   "stern_reversals_per_min", "saturation_fraction", "max_abs_heading_correction_cmd_deg",
                   "failsafe_entries", "all_waypoints_passed", "worst_overshoot_m", "min_lane_coverage",
                   "mission_time_ratio")
LEG_FIELDS = ("name", "settled_xtrack_rms_m", "xtrack_max_abs_m", "settled_vtrack_rms_m", "vtrack_max_abs_m")
TAIL_COLUMNS = ("bars_pass", "bars_failed", "wall_s", "cpu_s", "error")
# Columns that depend on the machine, not on the case: left out when executors are compared.
MACHINE_COLUMNS = ("wall_s", "cpu_s")


def columns(max_legs: int) -> tuple[str, ...]:
    legs = tuple(f"leg{i + 1}_{f}" for i in range(max_legs) for f in LEG_FIELDS)
    return FACTOR_COLUMNS + MEASURE_COLUMNS + legs + TAIL_COLUMNS


def _text(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def case_row(case: Case, result: dict, passed: bool, failed: list[str]) -> dict[str, str]:
    """The results.csv row of a case (all values as text)."""
    values = {
        "case": case.case, "mission": case.mission, "vehicle": case.vehicle, "sensors": case.sensors,
        "arith": case.arith, "params": case.params_text(), "cruise_m_s": case.cruise_m_s,
        "current_kn": case.current_kn, "current_toward_deg": case.current_toward_deg,
        "model_error_pct": case.model_error_pct, "start_offset_m": case.start_offset_m, "draw": case.draw,
        "seed": case.seed, "time_limit_s": case.time_limit_s,
    }
    for key in MEASURE_COLUMNS:
        values[key] = result.get(key)
    for i, leg in enumerate(result.get("legs", [])):
        for field in LEG_FIELDS:
            values[f"leg{i + 1}_{field}"] = leg[field]
    values.update(bars_pass=passed, bars_failed=" ".join(failed), wall_s=result.get("wall_s"),
                  cpu_s=result.get("cpu_s"), error=result.get("error", ""))
    return {key: _text(value) for key, value in values.items()}


def _line(row: dict, cols) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow([row.get(c, "") for c in cols])
    return buf.getvalue()


class ResultsFile:
    """Append-only results.csv with a fixed header."""

    def __init__(self, path: Path, cols: tuple[str, ...], fresh: bool):
        self.path = path
        self.columns = cols
        if fresh or not path.exists():
            self._replace([])

    def append(self, row: dict) -> None:
        data = _line(row, self.columns).encode()
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
        try:
            os.write(fd, data)
            os.fsync(fd)
        finally:
            os.close(fd)

    def _replace(self, rows) -> None:
        tmp = self.path.with_suffix(".csv.tmp")
        with open(tmp, "w", newline="") as fh:
            fh.write(_line({c: c for c in self.columns}, self.columns))
            fh.writelines(_line(row, self.columns) for row in rows)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, self.path)

    def rewrite_rows(self, rows: list[dict]) -> None:
        """Replace the file's rows (atomically: a temporary file renamed over it)."""
        self._replace(rows)

    def rewrite_in_order(self, order: dict[str, int], transform=None) -> list[dict]:
        """Rewrite the file sorted by case order, after `transform(rows)` if given; returns the rows."""
        rows = read_rows(self.path)
        rows.sort(key=lambda r: order.get(r["case"], len(order)))
        if transform is not None:
            transform(rows)
        self._replace(rows)
        return rows


def read_rows(path: Path) -> list[dict[str, str]]:
    """The complete rows of a results.csv (a last line without its newline is dropped)."""
    if not path.exists():
        return []
    text = path.read_text()
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    rows = list(csv.DictReader(io.StringIO(text)))
    return [r for r in rows if r.get("case")]


def number(text: str):
    """A results.csv cell as float (None when empty)."""
    return None if text in ("", None) else float(text)
