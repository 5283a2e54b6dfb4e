"""Waypoint sequencing: when the end B of the active leg is captured, make the next leg active.

Capture modes (parameter WP_CAPTURE):
- "sphere": the vehicle is inside the acceptance sphere of radius R around B. Squared distances are
  compared (no sqrt); a per-axis box test first keeps the squares inside the Q16.16 range far from B.
- "plane": the vehicle has passed the plane through B normal to the leg (along-track >= leg length),
  which catches a pass outside the sphere (a current, a large cross-track error).
- "either" (default): whichever comes first.
Pass-by (WP_TURN_MODE = 1, `plan_turns`): leg i ends at its wheel-over point, along_m >= length - L_wo, with
    L_wo = R tan(|delta| / 2) + lag + k_n c_n + k_e c_e        (clamped to [0, L_max])
delta the course change at the leg's end, R the turning radius (WP_TURN_R_M), lag the rudder lag (WP_TURN_LAG_M),
and a current term (linear in the observer's estimate c, coefficients per leg): the drift across the next leg
during the turn, T = |delta| R / (U * WP_TURN_SPD_RAT), moved onto this leg, plus the lag over the ground, plus
dL/d(delta) times (crab out - crab in), the heading change the crabs add to the course change. Or
inside the waypoint's acceptance sphere: NAV_WAYPOINT param2, or automatic = the closest approach of the turn
arc, R (1 / cos(delta / 2) - 1) (sqrt(L^2 + R^2) - R when L_wo is clamped), plus WP_ACC_MARGIN_M, at most
L_wo; the sphere grows by the current's forward shift of the wheel-over point, never beyond it. L_max keeps the
wheel-over point after the roll-out of the previous turn onto the leg. A turn from or onto a leg of WP_PB_HOLD_M
or more switches instead where a full-rudder turn begun now would end on the next line, and is then held at full
rudder onto the next leg's crab heading (autopilot/turn_pass_by.py; WP_PB_PREDICT, WP_PB_HOLD). Pass-through (0):
the sphere WP_RADIUS_M (or param2) and the plane through B, by WP_CAPTURE, as the paper's bench flew it.
Waypoint 0 is the start of the first leg and is never "reached"; leg i ends at waypoint i + 1. At most one
waypoint is captured per frame. Capturing the last waypoint sets `mission_complete`: the frame then holds
the extension of the final leg at the final depth, at the cruise speed, and captures nothing more.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith, clamp
from autopilot.keyhole import PHASE_AWAY, KeyholePlan, KeyholeTurn, make_keyhole_turn, plan_keyhole
from autopilot.params import WP_CAPTURE_EITHER, WP_CAPTURE_PLANE, WP_CAPTURE_SPHERE, WP_TURN_PASS_BY
from autopilot.track_geometry import LegGeometry, TrackErrors
from autopilot.turn_pass_by import PassByTurn, make_pass_by_turn, turn_end_offset_m

PHASE_PASS_BY = 3   # SequencerState.turn_phase: a pass-by turn in progress (autopilot/turn_pass_by.py)

TURN_HALF_ANGLE_MAX_RAD = math.radians(80.0)   # tan(delta/2) capped: a 160+ deg turn uses the 160 deg figure
DRIFT_SIN_MIN = 0.5                            # |sin(delta)| floor of the drift term (turns near 0 or 180 deg)

CAPTURE_MODES = {"sphere": WP_CAPTURE_SPHERE, "plane": WP_CAPTURE_PLANE, "either": WP_CAPTURE_EITHER}


@dataclass(frozen=True)
class TurnPlan:
    """How leg i ends (float, config time): the wheel-over distance before its end and the acceptance radius."""

    turn_deg: float          # course change at the leg's end (+ = to the right), 0 for the last leg
    wheel_over_m: float      # L_wo in still water
    k_n_s: float             # L_wo change per m/s of current north (s)
    k_e_s: float
    wheel_over_max_m: float  # L_wo clamp
    accept_radius_m: float   # sphere around the leg's end
    closest_m: float         # closest approach of the turn arc to the waypoint
    overshoot_est_m: float = 0.0  # still water: how far the arc goes past the next leg when L_wo is clamped
    k_dpsi_m_rad: float = 0.0     # L_wo change per rad of (crab out - crab in): the heading change differs
    next_right_n: float = 0.0     # the next leg's right normal (its crab, per frame)
    next_right_e: float = 0.0
    keyhole: KeyholePlan | None = None   # a turn too sharp for the pass-by arc (autopilot/keyhole.py)
    flown_to: bool = False        # captured where it is passed closest: the plane (less the lag), inside the radius
    wp_n_m: float = 0.0           # the waypoint at the leg's end, and the turn model (autopilot/turn_pass_by.py)
    wp_e_m: float = 0.0
    r_turn_m: float = 0.0
    lag_m: float = 0.0
    speed_m_s: float = 0.0
    spd_rat: float = 1.0          # WP_PB_SPD_RAT: the mean speed over the turn (its drift time)
    next_len_m: float = 0.0       # the next leg's horizontal length (WP_PB_HOLD_M)
    this_len_m: float = 0.0       # this leg's


@dataclass(frozen=True)
class LegSwitch:
    """TurnPlan in the sequencer's numbers."""

    wo_m: Any
    k_n_s: Any
    k_e_s: Any
    wo_max_m: Any
    radius_m: Any
    radius_sq_m2: Any
    k_dpsi_m_rad: Any = None
    next_right_n: Any = None
    next_right_e: Any = None
    keyhole: KeyholeTurn | None = None
    flown_to: bool = False
    gate_m: Any = None        # flown-to and keyhole capture: inside this sphere at the plane
    gate_sq_m2: Any = None
    pass_by: PassByTurn | None = None   # the full-rudder turn phase after a pass-by switch (WP_PB_HOLD)


@dataclass(frozen=True)
class SequencerParams:
    ar: Arith
    radius_m: Any
    radius_sq_m2: Any
    capture: int
    leg_count: int
    switches: tuple | None = None   # LegSwitch per leg: pass-by; None: pass-through with one radius


@dataclass(frozen=True)
class SequencerState:
    leg_index: int
    mission_complete: bool
    loiter_left: int = 0   # frames still to circle at the waypoint just captured (NAV_LOITER_TIME)
    turn_phase: int = 0    # keyhole (autopilot/keyhole.py) or pass-by turn (PHASE_PASS_BY) at the waypoint just
    #                        captured
    final_loiter: bool = False   # the loiter is at the last waypoint: the mission completes when it ends


@dataclass(frozen=True)
class SequencerInfo:
    reached_index: int  # waypoint captured this frame, or -1
    by_sphere: bool
    by_plane: bool


def make_sequencer_params(ar: Arith, radius_m: float, capture, leg_count: int,
                          switches: tuple | None = None) -> SequencerParams:
    """capture: "sphere" | "plane" | "either" or the WP_CAPTURE number; leg_count >= 1; switches: LegSwitch
    per leg (pass-by and per-waypoint radii; capture is then unused), or None."""
    if isinstance(capture, str):
        if capture not in CAPTURE_MODES:
            raise ValueError(f"unknown capture mode {capture!r}: expected sphere, plane or either")
        mode = CAPTURE_MODES[capture]
    elif capture in CAPTURE_MODES.values():
        mode = capture
    else:
        raise ValueError(f"unknown capture mode {capture!r}: expected sphere, plane or either")
    if not radius_m > 0.0 or leg_count < 1:
        raise ValueError("sequencer: radius_m must be > 0 and leg_count >= 1")
    if switches is not None and len(switches) != leg_count:
        raise ValueError(f"sequencer: {len(switches)} leg switches for {leg_count} legs")
    return SequencerParams(ar=ar, radius_m=ar.num(radius_m), radius_sq_m2=ar.num(radius_m * radius_m),
                           capture=mode, leg_count=leg_count, switches=switches)


def _course(a, b) -> tuple:
    dn, de = b[0] - a[0], b[1] - a[1]
    h = math.hypot(dn, de)
    return dn / h, de / h, h


def plan_turns(points: list, speeds_m_s: tuple, radii_m: tuple, params, loiter_s: tuple | None = None) -> tuple:
    """TurnPlan of every leg of the (north, east, depth) points; speeds_m_s per leg, radii_m per waypoint
    (param2, 0 = automatic). Pass-through (WP_TURN_MODE 0), the last waypoint and a loiter waypoint: no
    wheel-over, radius param2 or WP_RADIUS_M (pass-through) / WP_ACC_MARGIN_M (pass-by)."""
    loiter_s = loiter_s or (0.0,) * len(points)
    pass_by = params["WP_TURN_MODE"] == WP_TURN_PASS_BY
    r_turn, lag, spd_rat = params["WP_TURN_R_M"], params["WP_TURN_LAG_M"], params["WP_TURN_SPD_RAT"]
    margin = params["WP_ACC_MARGIN_M"]
    plans = []
    legs = len(points) - 1
    prev_rollout_m = 0.0
    for i in range(legs):
        tn, te, h_in = _course(points[i], points[i + 1])
        given = radii_m[i + 1]
        if not pass_by or i == legs - 1 or loiter_s[i + 1] > 0.0:
            radius = given if given > 0.0 else (params["WP_RADIUS_M"] if not pass_by else margin)
            plans.append(TurnPlan(0.0, 0.0, 0.0, 0.0, 0.0, radius, 0.0, flown_to=pass_by))
            prev_rollout_m = 0.0
            continue
        on, oe, h_out = _course(points[i + 1], points[i + 2])
        cross = tn * oe - te * on
        turn = math.atan2(cross, tn * on + te * oe)
        # the wheel-over and the closest approach from the turn in 3-D (a pitch change too, as dive_climb's 29 deg)
        half = min(max(abs(turn), _angle_3d_rad(points[i], points[i + 1], points[i + 2])) / 2.0,
                   TURN_HALF_ANGLE_MAX_RAD)
        wo = r_turn * math.tan(half) + lag
        closest = r_turn * (1.0 / math.cos(half) - 1.0)
        u = max(speeds_m_s[i], 0.1)
        t_turn = abs(turn) * r_turn / (u * spd_rat)
        # right normal of the next leg; drift across it during the turn, moved onto this leg
        rn, re = -oe, on
        dot_tr = tn * rn + te * re
        if abs(dot_tr) < DRIFT_SIN_MIN:
            dot_tr = math.copysign(DRIFT_SIN_MIN, dot_tr if dot_tr != 0.0 else 1.0)
        k_n = t_turn * rn / dot_tr + lag / u * tn
        k_e = t_turn * re / dot_tr + lag / u * te
        # the wheel-over point must lie after the roll-out of the previous turn onto this leg
        wo_max = max(0.5 * h_in, h_in - prev_rollout_m)
        wo_used = min(wo, wo_max)
        if wo_used < wo:   # clamped: the arc starts later and passes nearer (sqrt(L^2 + R^2) - R)
            closest = math.hypot(max(wo_used - lag, 0.0), r_turn) - r_turn
        radius = given if given > 0.0 else min(closest + margin, wo_used)
        overshoot = _arc_overshoot_m(r_turn, wo_used - lag, turn)
        # d L / d delta = R / (2 cos^2(delta/2)), signed: a crab that adds to the turn makes it longer
        # (capped at 2 R per rad, its value at 120 deg: beyond, the linear term would swamp the rest)
        k_dpsi = math.copysign(min(r_turn / (2.0 * math.cos(half) ** 2), 2.0 * r_turn), turn)
        keyhole = plan_keyhole(turn, math.atan2(te, tn), math.atan2(oe, on), r_turn, lag, speeds_m_s[i + 1],
                               spd_rat, params["WP_KH_LEAD_M"])
        if keyhole is not None:
            # a turn sharp enough for a keyhole flies it once the current would move the wheel-over point by
            # more than WP_WO_SHIFT_R turning radii: its drift across the next leg would otherwise take most of
            # the leg (along this leg the next line comes nearer by sin(delta) only)
            wo_max = min(wo_max, wo_used + params["WP_WO_SHIFT_R"] * r_turn)
        if keyhole is not None and overshoot > params["WP_KH_OS_M"] and h_in > keyhole.lead_m + lag:
            # by the waypoint: the turn-away circle passes it at sqrt(lead^2 + R^2) - R; captured lead + lag before
            keyhole_closest = math.hypot(keyhole.lead_m, r_turn) - r_turn
            radius = given if given > 0.0 else keyhole_closest + margin
            end = keyhole.lead_m + lag
            plans.append(TurnPlan(math.degrees(turn), end, 0.0, 0.0, end, radius, keyhole_closest, 0.0, 0.0, rn, re,
                                  keyhole=keyhole, flown_to=True))
            total = keyhole.away_rad + abs(turn)
            prev_rollout_m = max(0.0, r_turn * (2.0 * math.sin(total) - math.sin(abs(turn))))
            continue
        # a keyhole, when there is one, is flown instead once the current would move the point beyond wo_max
        plans.append(TurnPlan(math.degrees(turn), wo_used, k_n, k_e, wo_max, radius, closest, overshoot,
                              k_dpsi, rn, re, keyhole=keyhole, wp_n_m=points[i + 1][0], wp_e_m=points[i + 1][1],
                              r_turn_m=r_turn, lag_m=lag, speed_m_s=u, spd_rat=params["WP_PB_SPD_RAT"],
                              next_len_m=h_out, this_len_m=h_in))
        prev_rollout_m = r_turn * math.tan(half)
    return tuple(plans)


def _angle_3d_rad(a, b, c) -> float:
    """The angle between the legs a -> b and b -> c in 3-D (rad)."""
    u = [b[k] - a[k] for k in range(3)]
    v = [c[k] - b[k] for k in range(3)]
    cos = sum(x * y for x, y in zip(u, v)) / (math.hypot(*u) * math.hypot(*v))
    return math.acos(max(-1.0, min(1.0, cos)))


def _arc_overshoot_m(r_turn: float, start_m: float, turn_rad: float) -> float:
    """How far a full-rudder arc begun start_m before the waypoint reaches past the next leg's line (still
    water): R minus the distance of the arc's centre from that line, when positive."""
    # waypoint at the origin, this leg along +x, the turn toward +y; the next leg leaves at angle |turn|
    cx, cy = -max(start_m, 0.0), r_turn
    nx, ny = -math.sin(abs(turn_rad)), math.cos(abs(turn_rad))   # the next leg's normal toward the turn side
    return max(0.0, r_turn - (cx * nx + cy * ny))


def make_leg_switches(ar: Arith, plans: tuple, out_deg: float = 20.0,
                      psi_lim_rad: float = math.radians(45.0), pass_by_out_deg: float = 5.0,
                      predict: bool = False, hold: bool = False, hold_min_m: float = 0.0) -> tuple:
    """The sequencer's per-leg constants from plan_turns (config time); out_deg (WP_KH_OUT_DEG) and psi_lim_rad
    (the heading-command offset of the forced turn) for the keyhole turns; pass_by_out_deg (WP_PB_OUT_DEG) for
    the pass-by turn phase; predict (WP_PB_PREDICT): the wheel-over point from the predicted end of the turn; hold
    (WP_PB_HOLD): the full-rudder turn phase after the switch; both only for a turn from or onto a leg of
    hold_min_m (WP_PB_HOLD_M) or more (between two shorter legs, the linear wheel-over and the heading law)."""
    return tuple(LegSwitch(pass_by=(_pass_by_turn(ar, p, pass_by_out_deg, psi_lim_rad, predict, hold)
                                    if max(p.next_len_m, p.this_len_m) >= hold_min_m else None),
                           wo_m=ar.num(p.wheel_over_m), k_n_s=ar.num(p.k_n_s), k_e_s=ar.num(p.k_e_s),
                           wo_max_m=ar.num(p.wheel_over_max_m), radius_m=ar.num(p.accept_radius_m),
                           radius_sq_m2=ar.num(p.accept_radius_m * p.accept_radius_m),
                           k_dpsi_m_rad=ar.num(p.k_dpsi_m_rad), next_right_n=ar.unit(p.next_right_n),
                           next_right_e=ar.unit(p.next_right_e),
                           keyhole=(None if p.keyhole is None
                                    else make_keyhole_turn(ar, p.keyhole, out_deg, psi_lim_rad)),
                           flown_to=p.flown_to, gate_m=ar.num(_gate_m(p)), gate_sq_m2=ar.num(_gate_m(p) ** 2))
                 for p in plans)


def _pass_by_turn(ar: Arith, p: TurnPlan, out_deg: float, psi_lim_rad: float, predict: bool,
                  hold: bool) -> PassByTurn | None:
    """The turn model of a pass-by end (none for a flown-to end, a last waypoint, or neither predict nor hold)."""
    if not (predict or hold) or p.flown_to or not p.turn_deg:
        return None
    course_out = math.atan2(-p.next_right_n, p.next_right_e)   # the right normal is the course turned +90 deg
    return make_pass_by_turn(ar, math.radians(p.turn_deg), course_out, out_deg, psi_lim_rad, (p.wp_n_m, p.wp_e_m),
                             p.r_turn_m, p.lag_m, p.speed_m_s, p.spd_rat, predict and p.r_turn_m > 0.0, hold)


def _gate_m(p: TurnPlan) -> float:
    """The sphere a flown-to or keyhole end is captured in at its plane: the radius, at the plane's distance
    before the waypoint (lead + lag of a keyhole, nothing for the last waypoint)."""
    before = p.wheel_over_m if p.flown_to or p.keyhole is None else p.keyhole.lead_m + p.keyhole.lag_m
    return math.hypot(before, p.accept_radius_m)


def initial_sequencer_state() -> SequencerState:
    return SequencerState(leg_index=0, mission_complete=False)


def inside_sphere(p: SequencerParams, leg: LegGeometry, north_m, east_m, depth_m) -> bool:
    """True when the point is within radius_m of the leg's end B."""
    dn = north_m - leg.b_n
    de = east_m - leg.b_e
    dd = depth_m - leg.b_d
    r = p.radius_m
    if abs(dn) > r or abs(de) > r or abs(dd) > r:
        return False
    return dn * dn + de * de + dd * dd <= p.radius_sq_m2


def _inside(radius_m, radius_sq_m2, leg: LegGeometry, north_m, east_m, depth_m, box_only: bool = False) -> bool:
    dn = north_m - leg.b_n
    de = east_m - leg.b_e
    dd = depth_m - leg.b_d
    if abs(dn) > radius_m or abs(de) > radius_m or abs(dd) > radius_m:
        return False
    return box_only or dn * dn + de * de + dd * dd <= radius_sq_m2


def _wheel_over_raw_m(sw: LegSwitch, current_n_m_s, current_e_m_s, crab_change_rad):
    """L_wo in the estimated current before its clamp."""
    wo = sw.wo_m + sw.k_n_s * current_n_m_s + sw.k_e_s * current_e_m_s
    return wo if crab_change_rad is None else wo + sw.k_dpsi_m_rad * crab_change_rad


def wheel_over_m(ar: Arith, sw: LegSwitch, current_n_m_s, current_e_m_s, crab_change_rad=None):
    """L_wo of a leg in the estimated current (multiply, add, clamp); crab_change_rad = the next leg's crab minus
    this leg's (the heading change is the course change plus it)."""
    wo = sw.wo_m + sw.k_n_s * current_n_m_s + sw.k_e_s * current_e_m_s
    if crab_change_rad is not None:
        wo = wo + sw.k_dpsi_m_rad * crab_change_rad
    return clamp(wo, ar.zero, sw.wo_max_m)


def sequencer_step(p: SequencerParams, s: SequencerState, leg: LegGeometry, errors: TrackErrors,
                   north_m, east_m, depth_m, current_n_m_s=None, current_e_m_s=None, crab_change_rad=None,
                   heading_rad=None, crab_out_rad=None):
    """Test the active leg's end for capture (the current estimate moves a pass-by wheel-over point; with the
    heading (wrapped) and the next leg's crab, a predicting pass-by turn switches where its turn ends on the next
    line). Returns (new_state, info)."""
    if s.mission_complete:
        return s, SequencerInfo(reached_index=-1, by_sphere=False, by_plane=False)
    if s.loiter_left > 0:
        left = s.loiter_left - 1
        done = left == 0 and s.final_loiter
        state = SequencerState(s.leg_index, done, left, final_loiter=s.final_loiter and not done)
        return state, SequencerInfo(reached_index=-1, by_sphere=False, by_plane=False)
    if s.turn_phase != 0 and s.turn_phase != PHASE_PASS_BY:   # the frame steps the keyhole; no capture in it
        return s, SequencerInfo(reached_index=-1, by_sphere=False, by_plane=False)
    sw = p.switches[s.leg_index] if p.switches is not None else None
    keyhole = sw is not None and sw.keyhole is not None and sw.flown_to
    if sw is not None and sw.flown_to:
        # where it is passed closest: the normal plane (less the lag), inside the radius; one passed outside
        # its sphere is taken once the vehicle is a radius beyond the plane (a miss, not a hold)
        crossed = errors.along_m >= leg.length_m - sw.wo_m
        by_sphere = crossed and _inside(sw.gate_m, sw.gate_sq_m2, leg, north_m, east_m, depth_m)
        by_plane = errors.along_m >= leg.length_m + sw.radius_m
    elif sw is not None and sw.keyhole is not None and current_n_m_s is not None and \
            _wheel_over_raw_m(sw, current_n_m_s, current_e_m_s, crab_change_rad) > sw.wo_max_m:
        # the current would push the wheel-over point past its bound: fly the keyhole (by the waypoint)
        keyhole = True
        crossed = errors.along_m >= leg.length_m - sw.keyhole.lead_m - sw.keyhole.lag_m
        by_sphere = crossed and _inside(sw.gate_m, sw.gate_sq_m2, leg, north_m, east_m, depth_m)
        by_plane = errors.along_m >= leg.length_m
    elif sw is not None and sw.pass_by is not None and sw.pass_by.predict and heading_rad is not None:
        # the turn begun now would end on (or beyond) the next line, and the previous turn's roll-out is behind
        off = turn_end_offset_m(p.ar, sw.pass_by, north_m, east_m, heading_rad, current_n_m_s, current_e_m_s,
                                crab_out_rad)
        due = off <= p.ar.zero if sw.pass_by.sign > 0 else off >= p.ar.zero
        by_sphere = _inside(p.ar.one, p.ar.one, leg, north_m, east_m, depth_m)   # at the waypoint (within 1 m)
        by_plane = (due and errors.along_m >= leg.length_m - sw.wo_max_m) or errors.along_m >= leg.length_m
    elif sw is not None:
        if current_n_m_s is None:
            wo, radius = sw.wo_m, sw.radius_m
        else:
            wo = wheel_over_m(p.ar, sw, current_n_m_s, current_e_m_s, crab_change_rad)
            radius = sw.radius_m + (wo - sw.wo_m if wo > sw.wo_m else p.ar.zero)
            if radius > wo and sw.radius_m <= sw.wo_m:   # never ahead of the wheel-over point on the track
                radius = sw.radius_m if sw.radius_m > wo else wo
        by_sphere = _inside(radius, radius * radius, leg, north_m, east_m, depth_m)
        by_plane = errors.along_m >= leg.length_m - wo
    else:
        by_sphere = p.capture != WP_CAPTURE_PLANE and inside_sphere(p, leg, north_m, east_m, depth_m)
        by_plane = p.capture != WP_CAPTURE_SPHERE and errors.along_m >= leg.length_m
    if not (by_sphere or by_plane):
        return s, SequencerInfo(reached_index=-1, by_sphere=False, by_plane=False)
    reached = s.leg_index + 1
    if reached >= p.leg_count:
        state = SequencerState(leg_index=s.leg_index, mission_complete=True)
    else:
        phase = PHASE_AWAY if keyhole else (PHASE_PASS_BY if sw is not None and sw.pass_by is not None
                                            and sw.pass_by.hold else 0)
        state = SequencerState(leg_index=reached, mission_complete=False, turn_phase=phase)
    return state, SequencerInfo(reached_index=reached, by_sphere=by_sphere, by_plane=by_plane)
