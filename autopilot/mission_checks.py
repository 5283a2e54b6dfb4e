"""Feasibility of a mission for this vehicle and parameter set, at upload and at start (config time, float).

`mission_findings(mission, params)` returns what the edges print or send as STATUSTEXT, each a Finding with a
severity and one line naming the item. Refusals (REFUSE) mean the mission must not be flown as it is;
warnings (WARN) mean it is flown, and how it will differ from the plan:
- REFUSE: a waypoint deeper than MAX_DEPTH;
- WARN: a leg speed above SPD_MAX_M_S (clamped; the reachable speed is named);
- WARN: a pass-by turn whose wheel-over distance does not fit on the leg (the vehicle starts the turn late and
  overshoots the next leg by about the figure named, in still water);
- WARN: a turn that cannot be made within the waypoint's given acceptance radius (param2 smaller than the
  closest approach of the turn arc): the vehicle passes outside it;
- WARN: a leg not longer than its end's acceptance radius (captured as soon as it starts);
- WARN: a loiter (NAV_LOITER_TIME, a hold time, MIS_END_ACT 2) whose circle is tighter than the turning radius
  WP_TURN_R_M: the vehicle cannot fly it and circles outside it.
- WARN: a turn too sharp for the pass-by arc, flown as a keyhole (autopilot/keyhole.py): through the waypoint,
  away from the turn by the angle named, then toward it, up to 2 R inside the next leg.
Waypoint numbers are the mission's (0 = the start of the first leg); a ground station adds 1 for its item.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.loiter import loiter_radius_m
from autopilot.mission import Mission
from autopilot.params import MIS_END_LOITER, WP_TURN_PASS_BY, ParamSet
from autopilot.waypoints import plan_turns

REFUSE = "refuse"
WARN = "warn"
OVERSHOOT_NOTE_M = 1.0   # predicted overshoots below this are not reported


@dataclass(frozen=True)
class Finding:
    severity: str   # REFUSE or WARN
    waypoint: int   # the waypoint (or the leg's end) it is about
    text: str


def reachable_speed_m_s(params: ParamSet) -> float:
    """The highest speed command the autopilot flies: SPD_MAX_M_S (what the vehicle holds with margin)."""
    return params["SPD_MAX_M_S"]


def mission_findings(mission: Mission, params: ParamSet) -> tuple:
    """Every Finding for the mission, refusals first, then by waypoint."""
    found = []
    max_depth = params["MAX_DEPTH"]
    for i, wp in enumerate(mission.waypoints):
        if wp.depth_m > max_depth:
            found.append(Finding(REFUSE, i, f"waypoint {i}: depth {wp.depth_m:.1f} m is beyond MAX_DEPTH "
                                            f"{max_depth:g} m"))
    top = reachable_speed_m_s(params)
    asked = mission.leg_speeds_m_s(params["SPD_CRUISE_M_S"])
    for i, u in enumerate(asked):
        if u > top:
            found.append(Finding(WARN, i, f"leg {i} (waypoint {i} -> {i + 1}): speed {u:.2f} m/s is above what the "
                                          f"vehicle can make; flown at {top:.2f} m/s (SPD_MAX_M_S)"))
    speeds = tuple(min(u, top) for u in asked)
    points = [wp.as_tuple() for wp in mission.waypoints]
    plans = plan_turns(points, speeds, tuple(wp.accept_radius_m for wp in mission.waypoints), params,
                       tuple(wp.loiter_s for wp in mission.waypoints))
    pass_by = params["WP_TURN_MODE"] == WP_TURN_PASS_BY
    for i, plan in enumerate(plans):
        end = i + 1
        if pass_by and plan.overshoot_est_m > OVERSHOOT_NOTE_M:
            found.append(Finding(WARN, end, f"waypoint {end}: the {abs(plan.turn_deg):.0f} deg turn needs more leg "
                                            f"than the {plan.wheel_over_max_m:.0f} m available; expect about "
                                            f"{plan.overshoot_est_m:.0f} m past the next leg"))
        if pass_by and plan.keyhole is not None:
            k = plan.keyhole
            found.append(Finding(WARN, end, f"waypoint {end}: the {abs(plan.turn_deg):.0f} deg turn is flown as a "
                                            f"keyhole: through it, {math.degrees(k.away_rad):.0f} deg away, then "
                                            f"{math.degrees(k.away_rad + abs(k.turn_rad)):.0f} deg onto the next leg, "
                                            f"up to {2.0 * k.r_turn_m:.0f} m inside it"))
        given = mission.waypoints[end].accept_radius_m
        if pass_by and plan.turn_deg and 0.0 < given < plan.closest_m:
            found.append(Finding(WARN, end, f"waypoint {end}: the {abs(plan.turn_deg):.0f} deg turn passes "
                                            f"{plan.closest_m:.0f} m from it, outside its acceptance radius "
                                            f"{given:g} m"))
        length = math.dist(points[i], points[end])
        if length <= plan.accept_radius_m:
            found.append(Finding(WARN, end, f"leg {i} (waypoint {i} -> {end}): {length:.0f} m, not longer than the "
                                            f"acceptance radius {plan.accept_radius_m:.0f} m: captured at once"))
    turn_r = params["WP_TURN_R_M"]
    last = len(mission.waypoints) - 1
    for i, wp in enumerate(mission.waypoints):
        if wp.loiter_s > 0.0 or (i == last and params["MIS_END_ACT"] == MIS_END_LOITER):
            radius = loiter_radius_m(wp.loiter_radius_m or params["LOIT_RAD_M"], turn_r)
            if radius < turn_r:
                found.append(Finding(WARN, i, f"waypoint {i}: loiter radius {radius:g} m is tighter than the turning "
                                              f"radius {turn_r:g} m (WP_TURN_R_M): the circle is flown wider"))
    found.sort(key=lambda f: (f.severity != REFUSE, f.waypoint))
    return tuple(found)


def refusals(findings: tuple) -> tuple:
    """The REFUSE findings only."""
    return tuple(f for f in findings if f.severity == REFUSE)
