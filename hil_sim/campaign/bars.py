"""Bars of a campaign spec: pass or fail per case, from its results.

A "max" bar fails when the measured value exceeds it, a "min" bar (captured) when the value is below it.
A case that did not finish (error, timeout) fails every bar. A track figure that was not measured (no leg
lasted the 60 s settling time) fails no bar; a mission time that was not measured (not every waypoint
captured) fails the mission_time_s and mission_time_ratio bars.
"""
from __future__ import annotations

from hil_sim.campaign.spec import BAR_KEYS


def evaluate(bars: dict, result: dict) -> tuple[bool, list[str]]:
    """(passed, names of the failed bars) of one case's result (execute.run_case's dict)."""
    if not bars:
        return result.get("status") == "ok", ([] if result.get("status") == "ok" else [result.get("status", "error")])
    if result.get("status") != "ok":
        return False, [result.get("status", "error")]
    failed = []
    for name, limit in bars.items():
        column, kind = BAR_KEYS[name]
        value = result.get(column)
        if value is None:
            if name in ("mission_time_s", "mission_time_ratio"):
                failed.append(name)
            continue
        if (kind == "max" and value > limit) or (kind == "min" and value < limit):
            failed.append(name)
    return not failed, failed
