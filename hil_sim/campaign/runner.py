"""Run a campaign: expand the cases, skip the finished ones (--resume), execute the rest, write the reports.

Out folder: results.csv (one row per case, appended as cases end), summary.md, tracks/CASE.npy (1 Hz
tracks for the plots), plots/*.png (with matplotlib). Bars are (re)applied to every row when the
campaign ends, so a resumed campaign whose bars changed is judged by the new bars.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from hil_sim.campaign import bars as bar_rules
from hil_sim.campaign.cases import Case
from hil_sim.campaign.executors import dask_cases, pool_cases, serial_cases
from hil_sim.campaign.plots import save_track, write_plots
from hil_sim.campaign.progress import Progress
from hil_sim.campaign.results import (
    MEASURE_COLUMNS,
    ResultsFile,
    case_row,
    columns,
    number,
    read_rows,
)
from hil_sim.campaign.spec import CampaignSpec
from hil_sim.campaign.summary import summary_markdown


@dataclass(frozen=True)
class ExecutorChoice:
    """serial (workers == 1, no dask), a local pool of `workers`, or Dask at `dask` ("local" or an address)."""

    workers: int
    dask: str | None = None

    def describe(self) -> str:
        if self.dask:
            return f"dask {self.dask}" + (f" ({self.workers} workers)" if self.dask == "local" else "")
        return "serial" if self.workers == 1 else f"pool of {self.workers} processes"


def _execute(cases, choice: ExecutorChoice, wall_limit_s):
    if choice.dask:
        return dask_cases(cases, choice.dask, choice.workers, wall_limit_s)
    if choice.workers == 1:
        return serial_cases(cases, wall_limit_s)
    return pool_cases(cases, choice.workers, wall_limit_s)


def _row_result(row: dict) -> dict:
    """A results.csv row back as the measurements the bars read."""
    out = {"status": row["status"]}
    for key in MEASURE_COLUMNS:
        if key not in ("status", "all_reached"):
            out[key] = number(row[key])
    return out


def apply_bars(spec: CampaignSpec, rows: list[dict]) -> None:
    for row in rows:
        passed, failed = bar_rules.evaluate(spec.bars, _row_result(row))
        row["bars_pass"] = str(passed)
        row["bars_failed"] = " ".join(failed)


def run_campaign(spec: CampaignSpec, cases: list[Case], out_dir: Path, choice: ExecutorChoice, *,
                 spec_arg: str, resume: bool = False, case_timeout_s: float | None = None, plots: bool = True,
                 progress: Progress | None = None) -> dict:
    """Run `cases` of `spec` into out_dir; returns the campaign's figures (see commands/campaign.py --json)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    max_legs = max(_leg_count(c) for c in cases) if cases else 0
    cols = columns(max_legs)
    path = out_dir / "results.csv"
    order = {c.case: c.index for c in cases}
    results = ResultsFile(path, cols, fresh=not resume)
    skipped = 0
    if resume:
        kept = [r for r in read_rows(path) if r["case"] in order]
        results.rewrite_rows(kept)
        done = {r["case"] for r in kept}
        skipped = len(done)
        cases = [c for c in cases if c.case not in done]
    progress = progress or Progress(len(cases))
    start = time.perf_counter()
    try:
        for case, result in _execute(cases, choice, case_timeout_s):
            passed, failed = bar_rules.evaluate(spec.bars, result)
            if "track" in result:
                save_track(out_dir / "tracks", case.case, result["track"])
            results.append(case_row(case, result, passed, failed))
            progress.update(case.case, result["status"], passed)
    finally:
        progress.close()
    wall_s = time.perf_counter() - start
    rows = results.rewrite_in_order(order, lambda rs: apply_bars(spec, rs))
    timing = {"wall_s": wall_s, "cases_run": len(cases), "executor": choice.describe(),
              "cases_per_min": 60.0 * len(cases) / wall_s if wall_s > 0 else 0.0}
    (out_dir / "summary.md").write_text(summary_markdown(spec, rows, spec_arg, timing))
    written = write_plots(out_dir, rows) if plots else []
    return {
        "name": spec.name, "out": str(out_dir), "cases": len(rows), "cases_run": len(cases),
        "cases_resumed": skipped, "executor": choice.describe(), "wall_s": round(wall_s, 3),
        "cases_per_min": round(timing["cases_per_min"], 2),
        "ok": sum(1 for r in rows if r["status"] == "ok"),
        "errors": sum(1 for r in rows if r["status"] == "error"),
        "timeouts": sum(1 for r in rows if r["status"] == "timeout"),
        "all_reached": sum(1 for r in rows if r["all_reached"] == "True"),
        "bars": spec.bars, "passed": sum(1 for r in rows if r["bars_pass"] == "True"),
        "failed": sum(1 for r in rows if r["bars_pass"] != "True"),
        "plots": [str(p) for p in written],
    }


def _leg_count(case: Case) -> int:
    from hil_sim.campaign.cases import mission_leg_count

    return mission_leg_count(case.mission_path)
