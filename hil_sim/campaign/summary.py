"""summary.md of a campaign, from its results.csv rows alone (so a resumed campaign is summarised whole).

Per factor that takes more than one value: one table row per value with the cases, % all waypoints
captured, median and worst of the worst-leg settled cross- and vertical-track RMS, the worst rudder and
stern reversals per minute, and (with bars) % passing. Then the worst cases, each with the command that
reruns it alone.
"""
from __future__ import annotations

import statistics

from hil_sim.campaign.results import number

GROUP_COLUMNS = ("mission", "vehicle", "sensors", "arith", "params", "cruise_m_s", "current_kn",
                 "current_toward_deg", "model_error_pct", "start_offset_m")
WORST_SHOWN = 10


def _fmt(x, fmt="{:.2f}") -> str:
    return "-" if x is None else fmt.format(x)


def _values(rows, column):
    return [v for v in (number(r[column]) for r in rows) if v is not None]


def group_stats(rows: list[dict]) -> dict:
    """Cases, finished, % captured, median/worst RMS, worst reversals, % passing of a set of rows."""
    ok = [r for r in rows if r["status"] == "ok"]
    x = _values(ok, "worst_settled_xtrack_rms_m")
    v = _values(ok, "worst_settled_vtrack_rms_m")
    rud = _values(ok, "rudder_reversals_per_min")
    stn = _values(ok, "stern_reversals_per_min")
    return {
        "cases": len(rows),
        "errors": len(rows) - len(ok),
        "captured_pct": 100.0 * sum(1 for r in ok if r["all_reached"] == "True") / len(rows) if rows else None,
        "xtrack_median_m": statistics.median(x) if x else None,
        "xtrack_worst_m": max(x) if x else None,
        "vtrack_median_m": statistics.median(v) if v else None,
        "vtrack_worst_m": max(v) if v else None,
        "rudder_rev_worst": max(rud) if rud else None,
        "stern_rev_worst": max(stn) if stn else None,
        "pass_pct": 100.0 * sum(1 for r in rows if r["bars_pass"] == "True") / len(rows) if rows else None,
    }


_HEADER = ("| {name} | cases | errors | captured % | x RMS median / worst m | v RMS median / worst m "
           "| rudder rev/min worst | stern rev/min worst | bars pass % |")


def _table_row(label: str, s: dict) -> str:
    return (f"| {label} | {s['cases']} | {s['errors']} | {_fmt(s['captured_pct'], '{:.0f}')} "
            f"| {_fmt(s['xtrack_median_m'])} / {_fmt(s['xtrack_worst_m'])} "
            f"| {_fmt(s['vtrack_median_m'])} / {_fmt(s['vtrack_worst_m'])} "
            f"| {_fmt(s['rudder_rev_worst'], '{:.1f}')} | {_fmt(s['stern_rev_worst'], '{:.1f}')} "
            f"| {_fmt(s['pass_pct'], '{:.0f}')} |")


def _sort_value(text: str):
    try:
        return (0, float(text), text)
    except ValueError:
        return (1, 0.0, text)


def badness(row: dict) -> tuple:
    """Sort key, worst first: unfinished, then not captured, then failed bars, then worst cross-track RMS."""
    rms = number(row["worst_settled_xtrack_rms_m"]) or 0.0
    return (row["status"] == "ok", row["all_reached"] == "True", row["bars_pass"] == "True", -rms)


def reproduce_command(spec_arg: str, case_id: str) -> str:
    return f"auv-hil campaign {spec_arg} --only {case_id}"


def summary_markdown(spec, rows: list[dict], spec_arg: str, timing: dict | None = None) -> str:
    lines = [f"# Campaign {spec.name}", ""]
    if spec.description:
        lines += [spec.description, ""]
    lines += [f"Spec: `{spec_arg}`; link {spec.link}; {len(rows)} cases."]
    if spec.bars:
        lines.append("Bars: " + ", ".join(f"{k} = {v:g}" for k, v in spec.bars.items()) + ".")
    if timing:
        lines.append(f"Wall time {timing['wall_s']:.1f} s for {timing['cases_run']} cases run here "
                     f"({timing['cases_per_min']:.1f} cases/min, {timing['executor']}).")
    lines += ["", "RMS figures are the worst leg's settled (from 60 s after the leg began) RMS of each case.", ""]
    lines += [_HEADER.format(name="all"), "|" + "---|" * 9, _table_row("all", group_stats(rows)), ""]
    for column in GROUP_COLUMNS:
        values = sorted({r[column] for r in rows}, key=_sort_value)
        if len(values) < 2:
            continue
        lines += [f"## by {column}", "", _HEADER.format(name=column), "|" + "---|" * 9]
        for value in values:
            lines.append(_table_row(value or "-", group_stats([r for r in rows if r[column] == value])))
        lines.append("")
    worst = sorted(rows, key=badness)[:WORST_SHOWN]
    lines += ["## worst cases", "", ("| case | status | captured | x RMS m | v RMS m | rudder rev/min | failed bars "
                                     "| current kn / toward deg | cruise m/s | model error % | reproduce |"),
              "|" + "---|" * 11]
    for r in worst:
        lines.append(
            f"| {r['case']} | {r['status']} | {r['waypoints_reached']}/{r['waypoints_total']} "
            f"| {_fmt(number(r['worst_settled_xtrack_rms_m']))} | {_fmt(number(r['worst_settled_vtrack_rms_m']))} "
            f"| {_fmt(number(r['rudder_reversals_per_min']), '{:.1f}')} | {r['bars_failed'] or '-'} "
            f"| {r['current_kn']} / {r['current_toward_deg']} | {r['cruise_m_s']} | {r['model_error_pct']} "
            f"| `{reproduce_command(spec_arg, r['case'])}` |")
    errors = [r for r in rows if r["error"]]
    if errors:
        lines += ["", "## errors", ""]
        lines += [f"- {r['case']}: {r['error']}" for r in errors[:20]]
    return "\n".join(lines) + "\n"
