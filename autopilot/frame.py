"""One control frame: sequencer -> track errors -> guidance (both planes) -> SMC heading and pitch -> speed.

    cfg = build_frame_config(mission, params, gains, arith="float")   # once per mission / parameter set
    state = initial_frame_state(cfg)
    cmd, state, info = frame_step(cfg, state, nav)                     # once per frame (FRAME_PERIOD_MS)

All library trig, sqrt and division happens in build_frame_config: the geometry of every leg (and of the
hold leg after the last waypoint) is computed there, so a leg switch inside a frame is a table look-up. Per
frame, the current observer's sin/cos of the heading and the crab angle's asin are polynomials (arith.py).
Each law is called exactly once per frame; the track errors are evaluated a second time only in the frame
in which a waypoint is captured (on the new leg), and guidance starts the new leg from a fresh state
(no integral, no derivative history), while the pitch law's theta_I (a trim, not a track property) is kept.
After the last waypoint, FrameInfo.mission_complete is true, leg_index stays at the last leg, and the errors
and commands refer to the hold leg (the final course continued at the final depth).

In fixed mode (`arith="fixed"`) the NavInput is converted to Q16.16 on entry (rounded, saturated), every
law runs in Q16.16, and the ActuatorCommand and FrameInfo are converted back on exit. `sat_events` counts
the logged signals of the frame (inputs, errors, commands, sigmas, new state) that carry the saturation
flag; the flags are then cleared in the stored state, like a status register read once per frame.
A NavInput with a non-finite field, or a heading beyond +-3 pi, raises NavInputError naming the field: the
edge should refuse such input before it gets here, and the frame never computes on it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from autopilot.arith import Arith, clamp, get_arith, wrap_pi
from autopilot.current_observer import (CurrentObserverParams, CurrentObserverState, crab_angle,
                                        current_observer_step, initial_current_observer_state,
                                        make_current_observer_params)
from autopilot.fixed_point import Q16_16
from autopilot.gains import Gains, check_command_limits, load_gains
from autopilot.guidance import (MODE_LOS, MODE_NAMES, GuidanceParams, GuidanceState, guidance_step,
                                initial_guidance_state, make_guidance_params)
from autopilot.loiter import loiter_step, make_mission_loiters
from autopilot.keyhole import keyhole_step
from autopilot.los_guidance import (LOS_RATE, ApproachParams, LosParams, LosState, approach_speed,
                                    initial_los_state, los_step, make_approach_params, make_los_params,
                                    make_rate_params)
from autopilot.mission import Mission
from autopilot.mission_checks import mission_findings, refusals
from autopilot.params import GUID_LAW_PAPER, MIS_END_LOITER, MIS_END_SURFACE, WP_TURN_PASS_BY, ParamError, ParamSet
from autopilot.records import ActuatorCommand, NavInput
from autopilot.smc import (PitchSmcState, SmcParams, initial_pitch_state, make_smc_params, smc_heading_step,
                           smc_pitch_step)
from autopilot.depth_profile import (DepthProfileParams, DepthProfileState, make_depth_profile_params,
                                     profile_start, profile_step)
from autopilot.pitch_authority import make_steep_leg_speeds, steep_leg_speed
from autopilot.gain_schedule import SCHED_MEASURED, GainSchedule, gain_scale, make_gain_schedule
from autopilot.speed_control import SpeedParams, SpeedState, initial_speed_state, make_speed_params, speed_step
from autopilot.track_geometry import LegGeometry, hold_leg_geometry, leg_geometry, track_errors
from autopilot.arith import asin_approx
from autopilot.waypoints import SequencerParams, SequencerState, initial_sequencer_state, make_leg_switches, \
    make_sequencer_params, plan_turns, sequencer_step
from autopilot.turn_pass_by import pass_by_turn_step
from autopilot.waypoints import PHASE_PASS_BY

_NAV_FIELDS = ("north_m", "east_m", "depth_m", "roll_rad", "pitch_rad", "heading_rad",
               "u_m_s", "v_m_s", "w_m_s", "p_rad_s", "q_rad_s", "r_rad_s")
_HEADING_ABS_MAX = 3.0 * math.pi


class MissionNotFlyable(ValueError):
    """A mission the feasibility checks refuse (autopilot/mission_checks.py); the message names the items."""


class NavInputError(ValueError):
    """A NavInput the frame refuses to compute on; the message names the field."""


@dataclass(frozen=True)
class FrameConfig:
    """Everything a frame needs, in the numbers of one Arith. Build with build_frame_config."""

    arith: str
    ar: Arith
    mission: Mission
    params: ParamSet
    gains: Gains
    frame_period_us: int
    legs: tuple  # LegGeometry per leg
    hold_leg: LegGeometry
    guid_h: GuidanceParams
    guid_v: GuidanceParams
    smc_h: SmcParams
    smc_p: SmcParams
    speed: SpeedParams
    seq: SequencerParams
    u_cruise_m_s: object
    cur: CurrentObserverParams
    # guidance for any mission (build_guidance_extras): heading law, per-leg speed, turns, end action
    los: LosParams | None = None
    leg_u_m_s: tuple = ()
    approach: ApproachParams | None = None   # GUID_APP_SPD: faster while far off the track (closing-rate law)
    leg_inv_u_s_m: tuple = ()
    turn_plans: tuple = ()
    loiter_frames: tuple = ()     # per waypoint: frames to circle after capturing it
    end_action: int = 0
    loiter_turn_rad: object = None
    rise_theta_rad: object = None
    speed_findings: tuple = ()    # speed commands clamped to SPD_MAX_M_S: (leg, asked, flown)
    loiter_laws: tuple = ()       # per waypoint: LoiterParams of its circle (autopilot/loiter.py)
    loiter_centres: tuple = ()    # per waypoint: (north, east) of its circle's centre
    smc_sched: GainSchedule | None = None   # speed schedule of the fin laws (None: off)
    smc_sched_laws: int = 0                 # SMC_SCH_LAWS: 1 heading, 2 pitch
    pitch_cur_ff: bool = False              # GUID_V_CUR_FF: path angle through the water for the current
    steep_speeds: tuple = ()                # per leg: SteepLegSpeed floor (autopilot/pitch_authority.py) or None
    depth_prof: DepthProfileParams | None = None   # depth-change profile (autopilot/depth_profile.py), None: off


@dataclass(frozen=True)
class FrameState:
    frame_index: int
    seq: SequencerState
    guid_h: GuidanceState
    guid_v: GuidanceState
    smc_p: PitchSmcState
    speed: SpeedState
    cur: CurrentObserverState
    sat_events_total: int
    los: LosState | None = None
    depth_prof: DepthProfileState | None = None


@dataclass(frozen=True)
class FrameInfo:
    """What a log needs from one frame (SI floats; modes as "P"/"PID", "LOS" for the LOS heading law)."""

    t_us: int
    frame_index: int
    arith: str
    leg_index: int
    d1_m: float
    d2_m: float
    along_m: float
    psi0_rad: float
    theta0_rad: float
    psi_corr_rad: float
    theta_corr_rad: float
    psi_com_rad: float
    theta_com_rad: float
    psi_crab_rad: float
    current_n_m_s: float
    current_e_m_s: float
    sigma_heading: float
    sigma_pitch: float
    theta_i_rad_s: float
    u_com_m_s: float
    guid_h_mode: str
    guid_v_mode: str
    psi_corr_saturated: bool
    theta_corr_saturated: bool
    rudder_saturated: bool
    stern_saturated: bool
    rpm_saturated: bool
    reached_index: int
    mission_complete: bool
    sat_events: int
    sat_events_total: int


def build_frame_config(mission: Mission, params: ParamSet, gains, arith: str = "float") -> FrameConfig:
    """The frame's constants for a mission, a parameter set and gains (a Gains or a gains file name)."""
    if not isinstance(mission, Mission):
        raise TypeError(f"mission must be a Mission, got {type(mission).__name__}")
    if not isinstance(params, ParamSet):
        raise TypeError(f"params must be a ParamSet, got {type(params).__name__}")
    if not isinstance(gains, Gains):
        gains = load_gains(gains)
    check_command_limits(params, gains)   # a limit above the wire's full scale: refused (GainsError)
    ar = get_arith(arith)
    p = params
    period_ms = p["FRAME_PERIOD_MS"]
    dt_s = period_ms / 1000.0
    rad = math.radians
    points = [wp.as_tuple() for wp in mission.waypoints]
    legs = tuple(leg_geometry(ar, points[i], points[i + 1]) for i in range(len(points) - 1))
    hold = hold_leg_geometry(ar, points[-2], points[-1])

    def guidance(plane: str) -> GuidanceParams:
        return make_guidance_params(
            ar, kp=p[f"GUID_{plane}_KP"], ki=p[f"GUID_{plane}_KI"], kd=p[f"GUID_{plane}_KD"],
            d_max_m=p[f"GUID_{plane}_DMAX_M"], limit_rad=rad(p[f"GUID_{plane}_LIM_DEG"]),
            i_limit_rad=rad(p[f"GUID_{plane}_IMAX_DEG"]), dt_s=dt_s, bump_tau_s=p["GUID_BUMP_TAU_S"])

    gh, gp = gains.heading, gains.pitch
    if p["SMC_SCHED"] and not p["SMC_SCH_UMIN"] < p["SMC_SCH_UMAX"]:
        raise ParamError(f"SMC_SCH_UMIN {p['SMC_SCH_UMIN']:g} m/s must be below SMC_SCH_UMAX "
                         f"{p['SMC_SCH_UMAX']:g} m/s (the speed schedule's band)")
    refused = refusals(mission_findings(mission, p))
    if refused:
        raise MissionNotFlyable("; ".join(f.text for f in refused))
    extras = build_guidance_extras(ar, mission, p, dt_s, loiter_lead_s=1.0 / gh.h[0] if gh.h[0] > 0.0 else 0.0)
    return FrameConfig(
        arith=ar.name, ar=ar, mission=mission, params=params, gains=gains,
        frame_period_us=period_ms * 1000, legs=legs, hold_leg=hold,
        guid_h=guidance("H"), guid_v=guidance("V"),
        smc_h=make_smc_params(ar, gh.h, gh.k, gh.hb_inv, gh.eta * p["SMC_H_ETA_SCL"],
                              gh.boundary_layer * p["SMC_H_PHI_SCL"], p["SMC_FUNC"], rad(p["SMC_RUD_MAX_DEG"]), dt_s),
        smc_p=make_smc_params(ar, gp.h, gp.k, gp.hb_inv, gp.eta * p["SMC_P_ETA_SCL"],
                              gp.boundary_layer * p["SMC_P_PHI_SCL"], p["SMC_FUNC"], rad(p["SMC_STN_MAX_DEG"]), dt_s,
                              ti_max_rad_s=p["SMC_P_TI_MAX"]),
        speed=make_speed_params(ar, p["SPD_KP"], p["SPD_KI"], p["SPD_FF_RPM_MPS"], p["SPD_RPM_MAX"],
                                p["SPD_IMAX_RPM"], dt_s, ff_stern2_per_rad2=p["SPD_FF_STN2"]),
        seq=make_sequencer_params(ar, p["WP_RADIUS_M"], p["WP_CAPTURE"], len(legs), extras.pop("switches")),
        u_cruise_m_s=ar.num(min(p["SPD_CRUISE_M_S"], p["SPD_MAX_M_S"])),
        cur=make_current_observer_params(ar, p["GUID_CUR_TAU_S"], dt_s, p["SPD_CRUISE_M_S"], p["GUID_CUR_FF"],
                                         p["GUID_CUR_TAU0_S"]),
        smc_sched=make_gain_schedule(ar, p["SMC_SCHED"], gains.meta.u0_m_s, p["SMC_SCH_UMIN"], p["SMC_SCH_UMAX"]),
        smc_sched_laws=p["SMC_SCH_LAWS"], pitch_cur_ff=bool(p["GUID_V_CUR_FF"]),
        steep_speeds=make_steep_leg_speeds(
            ar, points, tuple(min(u, p["SPD_MAX_M_S"]) for u in mission.leg_speeds_m_s(p["SPD_CRUISE_M_S"])),
            p["SMC_P_AUTH"], p["SPD_PITCH_USE"], p["SPD_MAX_M_S"]),
        depth_prof=make_depth_profile_params(ar, p["DEP_PRF_T_S"], rad(p["GUID_V_LIM_DEG"]), dt_s),
        **extras,
    )


def mission_turn_plans(mission: Mission, params: ParamSet) -> tuple:
    """TurnPlan of every leg for this mission and parameter set (float; for the bench's scoring and the
    feasibility checks)."""
    speeds = tuple(min(u, params["SPD_MAX_M_S"]) for u in mission.leg_speeds_m_s(params["SPD_CRUISE_M_S"]))
    return plan_turns([wp.as_tuple() for wp in mission.waypoints], speeds,
                      tuple(wp.accept_radius_m for wp in mission.waypoints), params,
                      tuple(wp.loiter_s for wp in mission.waypoints))


def build_guidance_extras(ar: Arith, mission: Mission, p: ParamSet, dt_s: float, loiter_lead_s: float = 0.0) -> dict:
    """Config time: the heading law (GUID_LAW), per-leg speeds clamped to SPD_MAX_M_S, the turn plan of every
    leg (pass-by wheel-over and acceptance radii), loiter times in frames and the end-of-mission action."""
    los = approach = None
    if p["GUID_LAW"] == LOS_RATE:
        los = make_rate_params(ar, p["GUID_CR_T_S"], p["GUID_CR_LIM_DEG"], p["GUID_CR_VMIN"], dt_s,
                               bool(p["GUID_CUR_FF"]))
        approach = make_approach_params(ar, min(p["GUID_APP_SPD"], p["SPD_MAX_M_S"]), p["GUID_APP_D_M"])
    elif p["GUID_LAW"] != GUID_LAW_PAPER:
        los = make_los_params(ar, p["GUID_LAW"], p["GUID_LOS_LA_M"], p["GUID_LOS_CHI_DEG"], p["GUID_LOS_KI"],
                              p["GUID_LOS_IMAX"], dt_s, bool(p["GUID_CUR_FF"]))
    asked = mission.leg_speeds_m_s(p["SPD_CRUISE_M_S"])
    top = p["SPD_MAX_M_S"]
    speeds = tuple(min(u, top) for u in asked)
    findings = tuple((i, a, f) for i, (a, f) in enumerate(zip(asked, speeds)) if a > f)
    points = [wp.as_tuple() for wp in mission.waypoints]
    radii = tuple(wp.accept_radius_m for wp in mission.waypoints)
    loiter = tuple(wp.loiter_s for wp in mission.waypoints)
    plans = plan_turns(points, speeds, radii, p, loiter)
    pass_by = p["WP_TURN_MODE"] == WP_TURN_PASS_BY
    switches = (make_leg_switches(ar, plans, p["WP_KH_OUT_DEG"], math.radians(p["GUID_H_LIM_DEG"]),
                                  p["WP_PB_OUT_DEG"], bool(p["WP_PB_PREDICT"]), bool(p["WP_PB_HOLD"]),
                                  p["WP_PB_HOLD_M"])
                if pass_by or any(r > 0.0 for r in radii) else None)
    inv = tuple(1.0 / u if u >= 0.2 else 0.0 for u in speeds)
    loiter_laws, loiter_centres = make_mission_loiters(ar, mission, p, loiter_lead_s)
    return dict(loiter_laws=loiter_laws, loiter_centres=loiter_centres,
                los=los, approach=approach, leg_u_m_s=ar.vec(speeds), leg_inv_u_s_m=ar.vec(inv), turn_plans=plans,
                loiter_frames=tuple(int(math.ceil(t / dt_s)) for t in loiter), end_action=p["MIS_END_ACT"],
                loiter_turn_rad=ar.num(math.radians(p["GUID_H_LIM_DEG"])),
                rise_theta_rad=ar.num(math.radians(p["GUID_V_LIM_DEG"])), speed_findings=findings,
                switches=switches)


def legs_within_capture_radius(mission: Mission, params: ParamSet) -> list[tuple[int, float]]:
    """(leg index, 3-D length m) of every leg not longer than WP_RADIUS_M: its end is inside the acceptance
    sphere as soon as the leg starts, so it is captured at once (config time; the edges warn about it)."""
    radius = params["WP_RADIUS_M"]
    points = [wp.as_tuple() for wp in mission.waypoints]
    short = []
    for i in range(len(points) - 1):
        length = math.dist(points[i], points[i + 1])
        if length <= radius:
            short.append((i, length))
    return short


def mission_warnings(mission: Mission, params: ParamSet) -> list[str]:
    """The WARN lines of the feasibility checks (clamped speeds, turns that overshoot, radii the turn cannot
    keep, legs inside their sphere), for the edges to log and send as STATUSTEXT."""
    return [f.text for f in mission_findings(mission, params) if f.severity != "refuse"]


def describe_short_legs(short: list[tuple[int, float]], radius_m: float) -> str:
    """One line for a log or a STATUSTEXT: which legs are inside the acceptance sphere."""
    legs = ", ".join(f"{i} ({length:.0f} m)" for i, length in short)
    return f"legs not longer than WP_RADIUS_M {radius_m:g} m, captured at once: {legs}"


def initial_frame_state(cfg: FrameConfig) -> FrameState:
    """State before the first frame: on leg 0, every integrator empty."""
    return FrameState(
        frame_index=0, seq=initial_sequencer_state(), guid_h=initial_guidance_state(cfg.guid_h),
        guid_v=initial_guidance_state(cfg.guid_v), smc_p=initial_pitch_state(cfg.smc_p),
        speed=initial_speed_state(cfg.speed), cur=initial_current_observer_state(cfg.cur), sat_events_total=0,
        los=initial_los_state(cfg.los) if cfg.los is not None else None,
    )


def _nav_numbers(ar: Arith, nav: NavInput) -> tuple:
    values = []
    for name in _NAV_FIELDS:
        x = getattr(nav, name)
        if not math.isfinite(x):
            raise NavInputError(f"NavInput.{name} is not finite ({x!r})")
        values.append(ar.num(x))
    if abs(nav.heading_rad) > _HEADING_ABS_MAX:
        raise NavInputError(f"NavInput.heading_rad = {nav.heading_rad!r} is beyond +-3 pi")
    return tuple(values)


def _active_leg(cfg: FrameConfig, seq: SequencerState) -> LegGeometry:
    return cfg.hold_leg if seq.mission_complete or seq.final_loiter else cfg.legs[seq.leg_index]


@dataclass(frozen=True)
class GuidanceResult:
    """The first half of a frame (sequencer, track errors, guidance), handed to the control half."""

    nav: NavInput
    numbers: tuple  # the NavInput's fields in the frame's arithmetic (_NAV_FIELDS order)
    leg: LegGeometry
    err: object
    seq: SequencerState
    seq_info: object
    guid_h: GuidanceState
    guid_v: GuidanceState
    gh_info: object
    gv_info: object
    psi_corr: object
    theta_corr: object
    psi_com: object
    theta_com: object
    cur: CurrentObserverState
    psi_crab: object
    los: LosState | None = None
    u_com: object = None            # the leg's speed command (None: cfg.u_cruise_m_s)
    stop_propeller: bool = False    # end action "surface": propeller stopped, planes set to rise
    depth_prof: DepthProfileState | None = None
    u_sched: object = None          # the speed the fin schedule follows: the leg's, without the approach speed


def frame_guidance(cfg: FrameConfig, state: FrameState, nav: NavInput,
                   ground_velocity_ned: tuple | None = None) -> GuidanceResult:
    """Guidance half of a frame: waypoint sequencing, track errors d1/d2, psi_com and theta_com.

    ground_velocity_ned: (north, east, down) m/s over the ground from the navigation filter, or None (the
    navigation solution). Given, guidance's d_dot is this velocity on the leg's normals instead of the
    difference of successive track errors (see _rates_from_velocity)."""
    ar = cfg.ar
    numbers = _nav_numbers(ar, nav)
    north, east, depth = numbers[0], numbers[1], numbers[2]

    leg = _active_leg(cfg, state.seq)
    err = track_errors(leg, north, east, depth)
    crab_change, crab_out = _next_crabs(cfg, state, leg)
    seq, seq_info = sequencer_step(cfg.seq, state.seq, leg, err, north, east, depth, state.cur.cn_hat_m_s,
                                   state.cur.ce_hat_m_s, crab_change, wrap_pi(ar, numbers[5]), crab_out)
    guid_h_state, guid_v_state, los_state = state.guid_h, state.guid_v, state.los
    if seq_info.reached_index >= 0:
        leg = _active_leg(cfg, seq)
        err = track_errors(leg, north, east, depth)
        guid_h_state = initial_guidance_state(cfg.guid_h)
        guid_v_state = initial_guidance_state(cfg.guid_v)
        los_state = initial_los_state(cfg.los) if cfg.los is not None else None
        if seq_info.reached_index < len(cfg.loiter_frames) and cfg.loiter_frames[seq_info.reached_index] > 0:
            # a loiter at the last waypoint comes before the mission's end (the sequencer completes it after)
            seq = replace(seq, loiter_left=cfg.loiter_frames[seq_info.reached_index],
                          final_loiter=seq.mission_complete, mission_complete=False)
    if ground_velocity_ned is not None:
        guid_h_state, guid_v_state = _rates_from_velocity(cfg, leg, err, guid_h_state, guid_v_state,
                                                          ground_velocity_ned)

    cur = current_observer_step(cfg.cur, state.cur, nav.t_us, north, east, *numbers[3:9])
    u_com, inv_u = _leg_speed(cfg, seq)
    flying_leg = cfg.steep_speeds and not (seq.mission_complete or seq.final_loiter)
    steep = cfg.steep_speeds[seq.leg_index] if flying_leg else None
    if steep is not None and seq.loiter_left == 0:
        c_along = cur.cn_hat_m_s * leg.right_e - cur.ce_hat_m_s * leg.right_n if cfg.cur.enabled else ar.zero
        u_com, inv_u = steep_leg_speed(steep, c_along, u_com, inv_u)
    d2_guided, theta_ff, prof, moving = err.d2_m, None, state.depth_prof, False
    if cfg.depth_prof is not None and (prof is not None or not guid_v_state.has_prev):
        if not guid_v_state.has_prev:     # a leg's first frame (or the mission's)
            prof = profile_start(cfg.depth_prof, err.d2_m)
        elif ground_velocity_ned is not None:    # d_prev from the velocity is on d2: move it onto d2 - p
            guid_v_state = replace(guid_v_state, d_prev_m=guid_v_state.d_prev_m - prof.used_m)
        offset, theta_ff, moving, prof = profile_step(cfg.depth_prof, prof, err.d2_m, u_com, inv_u)
        d2_guided = err.d2_m - offset
        if moving:   # the reference still moves: the guidance integral is held at zero
            guid_v_state = replace(guid_v_state, integ_m_s=ar.zero)
    theta_corr, guid_v, gv_info = guidance_step(cfg.guid_v, guid_v_state, d2_guided)
    if moving:
        guid_v = replace(guid_v, integ_m_s=ar.zero)
    if theta_ff is not None:
        theta_corr = clamp(theta_corr + theta_ff, -cfg.guid_v.limit_rad, cfg.guid_v.limit_rad)
    theta_com = leg.theta0_rad + _leg_pitch_crab(cfg, cur, leg, inv_u) - theta_corr
    if cfg.los is not None:
        c_along = cur.cn_hat_m_s * leg.right_e - cur.ce_hat_m_s * leg.right_n
        c_right = cur.cn_hat_m_s * leg.right_n + cur.ce_hat_m_s * leg.right_e
        _, los_state, los_info = los_step(cfg.los, los_state, err.d1_m, c_along, c_right, u_com, inv_u)
        # logged as for the paper's law: psi' = the closing course angle (bounded), the crab for that course
        psi_corr, psi_crab = los_info.chi_rad, los_info.crab_rad
        guid_h = guid_h_state
        gh_info = _los_as_guidance_info(ar, los_info)
        psi_com = wrap_pi(ar, leg.psi0_rad + psi_crab - psi_corr)
    else:
        psi_crab = _leg_crab(cfg, cur, leg, inv_u)
        psi_corr, guid_h, gh_info = guidance_step(cfg.guid_h, guid_h_state, err.d1_m)
        psi_com = wrap_pi(ar, leg.psi0_rad + psi_crab - psi_corr)
    if seq.turn_phase == PHASE_PASS_BY:
        seq, psi_com, guid_h, los_state = _pass_by_turn(cfg, seq, numbers[5], leg, cur, inv_u, psi_com, guid_h,
                                                        los_state)
    elif seq.turn_phase != 0:
        seq, psi_com, guid_h, los_state = _keyhole(cfg, seq, numbers[5], err, cur, psi_com, guid_h, los_state)
    stop = False
    u_leg = None          # the leg's speed, when the approach speed replaces it in u_com
    if seq.loiter_left > 0 or (seq.mission_complete and cfg.end_action == MIS_END_LOITER):
        k = len(cfg.loiter_laws) - 1 if seq.mission_complete or seq.final_loiter else seq.leg_index  # circled
        c_n, c_e = (cur.cn_hat_m_s, cur.ce_hat_m_s) if cfg.cur.enabled else (ar.zero, ar.zero)
        psi_com, _ = loiter_step(cfg.loiter_laws[k], *cfg.loiter_centres[k], north, east, wrap_pi(ar, numbers[5]),
                                 c_n, c_e, u_com, inv_u)
    elif seq.mission_complete and cfg.end_action == MIS_END_SURFACE:
        theta_com, u_com, stop = cfg.rise_theta_rad, ar.zero, True
    elif cfg.approach is not None and seq.turn_phase == 0 and not seq.mission_complete:
        u_leg, u_com = u_com, approach_speed(cfg.approach, err.d1_m, u_com)
    return GuidanceResult(nav, numbers, leg, err, seq, seq_info, guid_h, guid_v, gh_info, gv_info,
                          psi_corr, theta_corr, psi_com, theta_com, cur, psi_crab, los_state, u_com, stop, prof,
                          u_sched=u_leg)


def _keyhole(cfg: FrameConfig, seq: SequencerState, heading, err, cur, psi_com, guid_h, los_state):
    """A keyhole turn in progress at the waypoint that ended the previous leg: its heading command while it
    lasts; the next leg's guidance starts from a fresh state when it ends."""
    ar = cfg.ar
    kt = cfg.seq.switches[seq.leg_index - 1].keyhole
    phase, command = keyhole_step(ar, kt, seq.turn_phase, wrap_pi(ar, heading), err.d1_m, cur.cn_hat_m_s,
                                  cur.ce_hat_m_s)
    guid_h = initial_guidance_state(cfg.guid_h)
    los_state = initial_los_state(cfg.los) if cfg.los is not None else None
    return replace(seq, turn_phase=phase), psi_com if command is None else command, guid_h, los_state


def _pass_by_turn(cfg: FrameConfig, seq: SequencerState, heading, leg: LegGeometry, cur, inv_u, psi_com, guid_h,
                  los_state):
    """A pass-by turn onto the active leg in progress: full rudder onto its crab heading (autopilot/turn_pass_by.py);
    the leg's guidance starts from a fresh state when the phase ends."""
    ar = cfg.ar
    pt = cfg.seq.switches[seq.leg_index - 1].pass_by
    crab = _leg_crab(cfg, cur, leg, inv_u)
    turning, command = pass_by_turn_step(ar, pt, wrap_pi(ar, heading), leg.psi0_rad, crab, psi_com)
    if not turning:
        return replace(seq, turn_phase=0), command, guid_h, los_state
    guid_h = initial_guidance_state(cfg.guid_h)
    los_state = initial_los_state(cfg.los) if cfg.los is not None else None
    return seq, command, guid_h, los_state


def _next_crabs(cfg: FrameConfig, state: FrameState, leg: LegGeometry):
    """(the next leg's crab minus the active leg's, the next leg's crab) from the observer's estimate, for the
    wheel-over point; (None, None) when there is no pass-by turn ahead."""
    sw = cfg.seq.switches
    if sw is None or state.seq.mission_complete or state.seq.loiter_left > 0:
        return None, None
    s = sw[state.seq.leg_index]
    if s.next_right_n is None:
        return None, None
    _, inv_u = _leg_speed(cfg, state.seq)
    c = state.cur
    crab_in = asin_approx(cfg.ar, -(c.cn_hat_m_s * leg.right_n + c.ce_hat_m_s * leg.right_e) * inv_u)[0]
    crab_out = asin_approx(cfg.ar, -(c.cn_hat_m_s * s.next_right_n + c.ce_hat_m_s * s.next_right_e) * inv_u)[0]
    return crab_out - crab_in, crab_out


def _leg_speed(cfg: FrameConfig, seq: SequencerState):
    """(speed command, its inverse) of the active leg (the last leg's after the mission)."""
    if not cfg.leg_u_m_s:
        return cfg.u_cruise_m_s, cfg.cur.inv_speed_s_m
    return cfg.leg_u_m_s[seq.leg_index], cfg.leg_inv_u_s_m[seq.leg_index]


def _leg_crab(cfg: FrameConfig, cur: CurrentObserverState, leg: LegGeometry, inv_u):
    """The paper law's crab feedforward for the leg at the leg's own speed command."""
    if not cfg.cur.enabled:
        return cfg.ar.zero
    if inv_u is cfg.cur.inv_speed_s_m:
        return crab_angle(cfg.cur, cur, leg.right_n, leg.right_e)[0]
    across = cur.cn_hat_m_s * leg.right_n + cur.ce_hat_m_s * leg.right_e
    return asin_approx(cfg.ar, -across * inv_u)[0]


def _leg_pitch_crab(cfg: FrameConfig, cur: CurrentObserverState, leg: LegGeometry, inv_u):
    """The path angle through the water minus the leg's, for the current along the leg (docs/guidance.md,
    "Sliding-mode laws"): sin(theta_w - theta0) = sin(theta0) c_along / U, and sin(theta0) c_along =
    -(c . up); zero on a level leg, with GUID_V_CUR_FF = 0 or without the observer's feedforward."""
    if not (cfg.cur.enabled and cfg.pitch_cur_ff):
        return cfg.ar.zero
    return asin_approx(cfg.ar, -(cur.cn_hat_m_s * leg.up_n + cur.ce_hat_m_s * leg.up_e) * inv_u)[0]


@dataclass(frozen=True)
class _LosGuidanceInfo:
    mode: int
    saturated: bool
    d_dot_m_s: object
    i_term_rad: object
    bump_rad: object


def _los_as_guidance_info(ar: Arith, info) -> _LosGuidanceInfo:
    return _LosGuidanceInfo(mode=MODE_LOS, saturated=info.saturated, d_dot_m_s=ar.zero, i_term_rad=info.integ,
                            bump_rad=ar.zero)


# ---- navigation filter: filtered cross-track rates (docs/navigation.md, "Guidance on filtered rates") ----
def _rates_from_velocity(cfg: FrameConfig, leg: LegGeometry, err, guid_h: GuidanceState, guid_v: GuidanceState,
                         ground_velocity_ned: tuple):
    """Guidance takes d_dot as (d - d_prev) / dt; with a filtered velocity over the ground, d_prev is set to
    d - d_dot_filtered * dt, so the law's derivative is the velocity on the leg's right and up normals (no
    difference of estimated positions, whose fix corrections would read as cross-track rates). A state
    without history (a leg's first frame) is left as it is: no derivative there, as before."""
    ar = cfg.ar
    vn, ve, vd = (ar.num(x) for x in ground_velocity_ned)
    dt = cfg.guid_h.dt_s
    if guid_h.has_prev:
        d1_dot = vn * leg.right_n + ve * leg.right_e
        guid_h = replace(guid_h, d_prev_m=err.d1_m - d1_dot * dt)
    if guid_v.has_prev:
        d2_dot = vn * leg.up_n + ve * leg.up_e + vd * leg.up_d
        guid_v = replace(guid_v, d_prev_m=err.d2_m - d2_dot * cfg.guid_v.dt_s)
    return guid_h, guid_v


def frame_step(cfg: FrameConfig, state: FrameState, nav: NavInput):
    """One control frame: frame_guidance then frame_control. Returns (ActuatorCommand, FrameState, FrameInfo)."""
    return frame_control(cfg, state, frame_guidance(cfg, state, nav))


def frame_control(cfg: FrameConfig, state: FrameState, g: GuidanceResult):
    """Control half of a frame: SMC heading and pitch, speed. Returns (ActuatorCommand, FrameState, FrameInfo)."""
    ar = cfg.ar
    nav = g.nav
    north, east, depth, _roll, pitch, heading, u, v, w, _p, q, r = g.numbers
    leg, err, seq, seq_info = g.leg, g.err, g.seq, g.seq_info
    guid_h, guid_v, gh_info, gv_info = g.guid_h, g.guid_v, g.gh_info, g.gv_info
    psi_corr, theta_corr, psi_com, theta_com = g.psi_corr, g.theta_corr, g.psi_com, g.theta_com

    u_com = cfg.u_cruise_m_s if g.u_com is None else g.u_com
    scale_h = scale_p = None
    if cfg.smc_sched is not None:
        # on the command: the leg's speed, not the approach speed, whose transient the vehicle lags by tens of s
        u_sched = u_com if g.u_sched is None else g.u_sched
        scale = gain_scale(cfg.smc_sched, u if cfg.smc_sched.source == SCHED_MEASURED else u_sched)
        scale_h = scale if cfg.smc_sched_laws & 1 else None
        scale_p = scale if cfg.smc_sched_laws & 2 else None
    rudder, smc_h_info = smc_heading_step(cfg.smc_h, wrap_pi(ar, heading), psi_com, v, r, scale_h)
    stern, smc_p, smc_p_info = smc_pitch_step(cfg.smc_p, state.smc_p, pitch, theta_com, w, q, scale_p)
    rpm, speed, spd_info = speed_step(cfg.speed, state.speed, u_com, u, stern)
    if g.stop_propeller:
        rpm, stern = ar.zero, ar.zero - cfg.smc_p.delta_max_rad

    new_state = FrameState(frame_index=state.frame_index + 1, seq=seq, guid_h=guid_h, guid_v=guid_v,
                           smc_p=smc_p, speed=speed, cur=g.cur, sat_events_total=state.sat_events_total,
                           los=g.los, depth_prof=g.depth_prof)
    sat_events = 0
    if ar.name == "fixed":
        observed = (north, east, depth, pitch, heading, u, v, w, q, r, err.d1_m, err.d2_m, err.along_m,
                    psi_corr, theta_corr, psi_com, theta_com, g.psi_crab, smc_h_info.sigma, smc_p_info.sigma,
                    rudder, stern, rpm)
        sat_events = sum(1 for x in observed if x.sat) + _count_flagged(new_state)
        if sat_events:
            new_state = _clear_flags(new_state)
            new_state = replace(new_state, sat_events_total=state.sat_events_total + sat_events)

    f = ar.to_float
    cmd = ActuatorCommand(rudder_rad=f(rudder), stern_plane_rad=f(stern), propeller_rpm=f(rpm))
    info = FrameInfo(
        t_us=nav.t_us, frame_index=state.frame_index, arith=ar.name, leg_index=seq.leg_index,
        d1_m=f(err.d1_m), d2_m=f(err.d2_m), along_m=f(err.along_m),
        psi0_rad=f(leg.psi0_rad), theta0_rad=f(leg.theta0_rad),
        psi_corr_rad=f(psi_corr), theta_corr_rad=f(theta_corr), psi_com_rad=f(psi_com), theta_com_rad=f(theta_com),
        psi_crab_rad=f(g.psi_crab), current_n_m_s=f(g.cur.cn_hat_m_s), current_e_m_s=f(g.cur.ce_hat_m_s),
        sigma_heading=f(smc_h_info.sigma), sigma_pitch=f(smc_p_info.sigma),
        theta_i_rad_s=f(smc_p.theta_i_rad_s), u_com_m_s=f(u_com),
        guid_h_mode=MODE_NAMES[gh_info.mode], guid_v_mode=MODE_NAMES[gv_info.mode],
        psi_corr_saturated=gh_info.saturated, theta_corr_saturated=gv_info.saturated,
        rudder_saturated=smc_h_info.saturated, stern_saturated=smc_p_info.saturated,
        rpm_saturated=spd_info.saturated, reached_index=seq_info.reached_index,
        mission_complete=seq.mission_complete, sat_events=sat_events, sat_events_total=new_state.sat_events_total,
    )
    return cmd, new_state, info


def _substates(state: FrameState):
    subs = (state.guid_h, state.guid_v, state.smc_p, state.speed, state.cur)
    subs = subs if state.depth_prof is None else subs + (state.depth_prof,)
    return subs if state.los is None else subs + (state.los,)


def _count_flagged(state: FrameState) -> int:
    count = 0
    for sub in _substates(state):
        for fld in fields(sub):
            value = getattr(sub, fld.name)
            if type(value) is Q16_16 and value.sat:
                count += 1
    return count


def _clear_flags(state: FrameState) -> FrameState:
    def clean(sub):
        changes = {}
        for fld in fields(sub):
            value = getattr(sub, fld.name)
            if type(value) is Q16_16 and value.sat:
                changes[fld.name] = Q16_16(value.raw)
        return replace(sub, **changes) if changes else sub

    return replace(state, guid_h=clean(state.guid_h), guid_v=clean(state.guid_v), smc_p=clean(state.smc_p),
                   speed=clean(state.speed), cur=clean(state.cur),
                   los=clean(state.los) if state.los is not None else None,
                   depth_prof=clean(state.depth_prof) if state.depth_prof is not None else None)
