"""`auv-hil report`: read run folders, derive the series the paper's Figs. 4-10 show, write PNGs and an index.

This module holds everything but the drawing: loading and checking a run folder, the per-leg track errors
(recomputed from the TRUE state with the scorecard's own leg geometry, hil_sim.metrics.leg_frames), the
along-path distance for the vertical track, the expected steady crab angle, and report.md. The drawing is
in hil_sim.report_figures, which is the only place that imports matplotlib (an optional extra), lazily.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from hil_sim.metrics import LegFrame, leg_frames, wrap_pi

REQUIRED_FILES = ("metrics.json", "truth.csv", "frames.csv", "params.json")
INSTALL_HINT = ("matplotlib is not installed; it is the optional 'plot' extra. Install it with "
                "`.venv/bin/python -m pip install -e '.[plot]'` in the project folder "
                "(or `pip install 'matplotlib>=3.7,<4'`)")


class ReportError(ValueError):
    """A run folder (or option) the report cannot use; the message is one line naming the file or key."""


@dataclass(frozen=True)
class LegSpan:
    """One scored leg of a run: its geometry and the truth-log time span it was active (s)."""

    frame: LegFrame
    t_start_s: float
    t_end_s: float


@dataclass(frozen=True)
class RunData:
    """One run folder, loaded: metrics and params as read, truth and frames as numpy columns."""

    folder: Path
    label: str
    metrics: dict
    params: dict
    truth: dict
    frames: dict
    waypoints_ned: np.ndarray
    waypoint_names: tuple
    waypoint_source: str
    legs: tuple

    @property
    def current_speed_m_s(self) -> float:
        return float(self.metrics["current"]["speed_m_s"]) if "current" in self.metrics else 0.0


@dataclass(frozen=True)
class ReportResult:
    out_dir: Path
    index_path: Path
    pngs: tuple


# ---------------------------------------------------------------------------------------------- loading

def _require(mapping: dict, key: str, where: str):
    if key not in mapping:
        raise ReportError(f"{where}: missing key '{key}'")
    return mapping[key]


def _read_json(path: Path) -> dict:
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ReportError(f"{path}: not valid JSON: {exc}") from None
    if not isinstance(data, dict):
        raise ReportError(f"{path}: expected a JSON object")
    return data


def _read_truth(path: Path) -> dict:
    from hil_sim.truth_log import TruthLog

    try:
        log = TruthLog.from_csv(path)
    except ValueError as exc:
        raise ReportError(str(exc).splitlines()[0]) from None
    if len(log) < 2:
        raise ReportError(f"{path}: {len(log)} rows, need at least 2 to plot")
    return {k: np.array(v) for k, v in log.as_dict().items()}


def _read_frames(path: Path) -> dict:
    from firmware_iface.platform.frame_log import FrameLog

    try:
        log = FrameLog.from_csv(path)
    except ValueError as exc:
        raise ReportError(str(exc).splitlines()[0]) from None
    if len(log) < 1:
        raise ReportError(f"{path}: no frames")
    out = {}
    for name, values in log.as_dict().items():
        out[name] = np.array(values) if name in ("guid_h_mode", "guid_v_mode") else np.asarray(values, dtype=float)
    return out


def mission_waypoints(metrics: dict, scenario_override: str | None, where: str) -> tuple[np.ndarray, str]:
    """The waypoints (N×3, NED m) of the run and where they came from.

    In order: metrics.json's `waypoints_ned` if the run folder carries it; else the mission of the scenario
    named by `scenario_override` (name or .toml path) or by metrics.json's `scenario`."""
    if scenario_override is None and "waypoints_ned" in metrics:
        points = np.asarray(metrics["waypoints_ned"], dtype=float)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 2 or not np.all(np.isfinite(points)):
            raise ReportError(f"{where}: 'waypoints_ned' must be a list of at least 2 [north, east, depth]")
        return points, f"{where} waypoints_ned"
    from autopilot.mission import MissionError
    from autopilot.mission_file import parse_qgc_wpl
    from hil_sim.scenario import ScenarioError, load_scenario

    name = scenario_override if scenario_override is not None else str(_require(metrics, "scenario", where))
    try:
        scenario = load_scenario(name)
        mission = parse_qgc_wpl(scenario.mission_path.read_text()).mission
    except (ScenarioError, MissionError, OSError) as exc:
        raise ReportError(f"{where}: cannot find the waypoints of scenario '{name}' ({exc}); "
                          "pass --scenario NAME_OR_TOML") from None
    return np.array([wp.as_tuple() for wp in mission.waypoints], dtype=float), f"scenario {name}"


def _leg_spans(metrics: dict, waypoints_ned: np.ndarray, names: list, where: str, source: str) -> tuple:
    geometry = leg_frames(waypoints_ned, names)
    scored = _require(metrics, "legs", where)
    if not scored:
        raise ReportError(f"{where}: no scored legs")
    if len(scored) > len(geometry):
        raise ReportError(f"{where}: {len(scored)} legs but {source} has only {len(geometry)}; "
                          "pass --scenario NAME_OR_TOML")
    spans = []
    for leg, row in zip(geometry, scored):
        for key, mine in (("course_deg", math.degrees(leg.course_rad)),
                          ("path_angle_deg", math.degrees(leg.path_angle_rad))):
            theirs = float(_require(row, key, f"{where} leg {row.get('name', '?')}"))
            # The run's legs were scored on its own mission: a different course means a different mission.
            if abs(math.remainder(theirs - mine, 360.0)) > 0.5:
                raise ReportError(f"{where}: leg {row['name']} {key} {theirs:.1f} does not match {source} "
                                  f"({mine:.1f}); pass --scenario NAME_OR_TOML")
        spans.append(LegSpan(leg, float(row["t_start_s"]), float(row["t_end_s"])))
    return tuple(spans)


def load_run(folder: Path, scenario_override: str | None = None) -> RunData:
    """Load and check one run folder; ReportError (one line, naming the file or key) when it cannot be used."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ReportError(f"{folder}: not a run folder (no such directory)")
    for name in REQUIRED_FILES:
        if not (folder / name).is_file():
            raise ReportError(f"{folder}: missing {name} (a run folder needs {', '.join(REQUIRED_FILES)})")
    where = str(folder / "metrics.json")
    metrics = _read_json(folder / "metrics.json")
    params = _read_json(folder / "params.json")
    truth = _read_truth(folder / "truth.csv")
    frames = _read_frames(folder / "frames.csv")
    waypoints, source = mission_waypoints(metrics, scenario_override, where)
    from hil_sim.run_folder import waypoint_names

    names = waypoint_names(len(waypoints))
    legs = _leg_spans(metrics, waypoints, names, where, source)
    label = str(_require(metrics, "scenario", where))
    return RunData(folder, label, metrics, params, truth, frames, waypoints, tuple(names), source, legs)


def load_runs(folders, scenario_override: str | None = None) -> list[RunData]:
    """Load several run folders; labels are made unique (folder name added) when scenarios repeat."""
    runs = [load_run(Path(f), scenario_override) for f in folders]
    labels = [r.label for r in runs]
    out = []
    for run in runs:
        if labels.count(run.label) > 1:
            run = replace(run, label=f"{run.label} ({run.folder.name})")
        out.append(run)
    return out


# ---------------------------------------------------------------------------------------------- series

def leg_slices(run: RunData) -> list[slice]:
    """Truth-log index range of each scored leg; the last leg runs to the end of the log."""
    t = run.truth["t_s"]
    out = []
    for i, span in enumerate(run.legs):
        lo = int(np.searchsorted(t, span.t_start_s, side="left"))
        last = i == len(run.legs) - 1
        hi = len(t) if last else int(np.searchsorted(t, span.t_end_s, side="left"))
        out.append(slice(lo, max(hi, lo)))
    return out


def truth_position(run: RunData) -> np.ndarray:
    return np.column_stack([run.truth["north_m"], run.truth["east_m"], run.truth["depth_m"]])


def leg_errors(run: RunData) -> list[dict]:
    """Per scored leg, from the true state: time since the leg began (s), d1 (m, + right of the leg),
    d2 (m, + above it), and the settled mask (≥ SETTLE_AFTER_S into the leg), as the scorecard defines them."""
    from hil_sim.metrics import SETTLE_AFTER_S

    pos = truth_position(run)
    t = run.truth["t_s"]
    out = []
    for span, sl in zip(run.legs, leg_slices(run)):
        rel = pos[sl] - span.frame.origin
        t_leg = t[sl] - span.t_start_s
        out.append({"name": span.frame.name, "t_leg_s": t_leg, "d1_m": rel @ span.frame.right,
                    "d2_m": rel @ span.frame.up, "settled": t_leg >= SETTLE_AFTER_S})
    return out


def planned_along_m(waypoints_ned: np.ndarray) -> np.ndarray:
    """Cumulative horizontal distance of each waypoint along the planned path (m), starting at 0."""
    steps = np.hypot(np.diff(waypoints_ned[:, 0]), np.diff(waypoints_ned[:, 1]))
    return np.concatenate([[0.0], np.cumsum(steps)])


def along_path_m(run: RunData) -> np.ndarray:
    """Horizontal distance along the planned path of every truth sample (m): the start of the active leg
    plus the along-leg projection. NaN is put between legs so a plot does not join the corner it cut."""
    pos = truth_position(run)
    starts = planned_along_m(run.waypoints_ned)
    out = np.full(len(pos), np.nan)
    for k, (span, sl) in enumerate(zip(run.legs, leg_slices(run))):
        horizontal = np.array([math.cos(span.frame.course_rad), math.sin(span.frame.course_rad)])
        out[sl] = starts[k] + (pos[sl, :2] - span.frame.origin[:2]) @ horizontal
        if k > 0 and sl.start < len(out):
            out[sl.start] = np.nan
    return out


def expected_crab_deg(run: RunData) -> list:
    """Steady heading correction ψ' = ψ0 − ψ each leg needs to cancel the cross-leg current (deg):
    asin(Vc·sin(β − χ) / U), β the current's direction, χ the leg course, U the cruise speed through the
    water. None for a leg where the current is stronger across it than U, or when the run has no current."""
    if "current" not in run.metrics or "SPD_CRUISE_M_S" not in run.params:
        return [None] * len(run.legs)
    speed_c = float(run.metrics["current"]["speed_m_s"])
    toward = math.radians(float(run.metrics["current"]["toward_deg"]))
    cruise = float(run.params["SPD_CRUISE_M_S"])
    out = []
    for span in run.legs:
        ratio = speed_c * math.sin(toward - span.frame.course_rad) / cruise if cruise > 0 else math.inf
        # + 0.0 turns the -0.0 of a leg along the current into 0.0, so it prints as 0.00.
        out.append(math.degrees(math.asin(ratio)) + 0.0 if abs(ratio) <= 1.0 else None)
    return out


def unwrap_deg(angle_rad) -> np.ndarray:
    """Continuous angle in degrees (no ±180° jumps)."""
    return np.degrees(np.unwrap(np.asarray(angle_rad, dtype=float)))


def near_deg(angle_rad, reference_deg) -> np.ndarray:
    """angle (rad) in degrees, shifted by whole turns to lie within ±180° of reference_deg."""
    ref = np.radians(np.asarray(reference_deg, dtype=float))
    return np.degrees(ref + wrap_pi(np.asarray(angle_rad, dtype=float) - ref))


def reached_times(run: RunData) -> list[tuple[str, float]]:
    """(name, t_s) of every waypoint the scorecard says was reached, the start excluded."""
    if "waypoints" not in run.metrics:  # optional: it only marks the plots
        return []
    return [(w["name"], float(w["t_s"])) for w in run.metrics["waypoints"]
            if w.get("role") != "start" and w["reached"] and w["t_s"] is not None]


# ---------------------------------------------------------------------------------------------- index

def _f(x, fmt="{:.2f}") -> str:
    return "–" if x is None else fmt.format(x)


def _current_text(run: RunData) -> str:
    if "current" not in run.metrics or run.current_speed_m_s <= 0:
        return "none"
    c = run.metrics["current"]
    return f"{c['speed_m_s'] / (1852.0 / 3600.0):.2f} kn toward {c['toward_deg']:03.0f}°"


def index_markdown(runs: list[RunData], pngs: list[tuple[str, str]]) -> str:
    """report.md: one table of key metrics per run, then every plot with a one-line caption."""
    lines = ["# Run report", ""]
    lines += ["| run | folder | current | all reached | sim time s | wall s | real-time × | rudder rev/min "
              "| stern rev/min | saturated |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in runs:
        m = r.metrics
        lines.append(f"| {r.label} | `{r.folder}` | {_current_text(r)} | {m.get('all_reached')} "
                     f"| {_f(m.get('sim_time_s'), '{:.1f}')} | {_f(m.get('wall_time_s'))} "
                     f"| {_f(m.get('realtime_factor'), '{:.0f}')} | {_f(m.get('rudder_reversals_per_min'), '{:.1f}')} "
                     f"| {_f(m.get('stern_reversals_per_min'), '{:.1f}')} "
                     f"| {_f(m.get('saturation_fraction'), '{:.1%}')} |")
    lines += ["", "Per leg (from the true state; settled = 60 s after the leg began, to its end):", "",
              "| run | leg | waypoint reached at s | miss m | settled x-track RMS m | settled v-track RMS m "
              "| max abs x-track m | mean ψ' deg | expected ψ' deg | mean θ' deg |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in runs:
        wps = {w["name"]: w for w in r.metrics.get("waypoints", [])}
        for leg, expected in zip(r.metrics["legs"], expected_crab_deg(r)):
            wp = wps.get(leg["name"][-1], {})
            reached = _f(wp.get("t_s"), "{:.1f}") if wp.get("reached") else "not reached"
            lines.append(f"| {r.label} | {leg['name']} | {reached} | {_f(wp.get('miss_distance_m'))} "
                         f"| {_f(leg.get('settled_xtrack_rms_m'))} | {_f(leg.get('settled_vtrack_rms_m'))} "
                         f"| {_f(leg.get('xtrack_max_abs_m'))} | {_f(leg.get('mean_heading_correction_deg'))} "
                         f"| {_f(expected)} | {_f(leg.get('mean_pitch_correction_deg'))} |")
    lines += ["", f"Waypoints from: {', '.join(sorted({r.waypoint_source for r in runs}))}.", "", "## Plots", ""]
    for filename, caption in pngs:
        lines += [f"### {caption}", "", f"![{caption}]({filename})", ""]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------- top level

def write_report(folders, out_dir: Path | None = None, scenario_override: str | None = None) -> ReportResult:
    """Load the run folders, write every PNG and report.md into out_dir (default FOLDER1/plots).

    Raises ReportError for an unusable folder, and ReportError(INSTALL_HINT) when matplotlib is missing."""
    if not folders:
        raise ReportError("no run folder given")
    from hil_sim import report_figures  # imports nothing heavy until called

    plt = report_figures.load_pyplot()
    runs = load_runs(folders, scenario_override)
    out = Path(out_dir) if out_dir is not None else Path(folders[0]) / "plots"
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for filename, caption, draw in report_figures.FIGURES:
        fig = draw(plt, runs)
        try:
            fig.savefig(out / filename, dpi=report_figures.DPI)
        finally:
            plt.close(fig)
        written.append((filename, caption))
    index = out / "report.md"
    index.write_text(index_markdown(runs, written) + "\n")
    return ReportResult(out, index, tuple(out / f for f, _ in written))
