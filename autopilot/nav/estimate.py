"""The filter's output at a frame's time: the NavInput that guidance and control use, and the estimate
with its uncertainty for the logs and the ground station.

NavInput: the smoothed position (state + output offset, autopilot.nav.filter) extrapolated to t_us
on the velocity over the ground (water track + the current state),
depth extrapolated on the down velocity, attitude, filtered body rates and the filtered water-relative
velocity (what the sliding-mode laws are designed on). Multiply and add only; the floats of NavEstimate
are made here, at the firmware's edge of the filter.
"""
from __future__ import annotations

from dataclasses import dataclass

from autopilot.arith import clamp
from autopilot.nav.filter import NavParams, NavState
from autopilot.nav.horizontal import velocity_error
from autopilot.nav.health import HealthParams, health_flags
from autopilot.nav.scalar import seconds
from autopilot.records import NavInput


@dataclass(frozen=True)
class NavEstimate:
    """The estimate at t_us (SI floats): position, velocity over the ground, current, variances, health."""

    t_us: int
    north_m: float
    east_m: float
    depth_m: float
    heading_rad: float
    vn_m_s: float
    ve_m_s: float
    vd_m_s: float
    current_n_m_s: float
    current_e_m_s: float
    pos_var_m2: float
    current_var_m2_s2: float
    flags: int
    fixes_accepted: int
    fixes_rejected: int
    fixes_late: int
    bottom_rejected: int
    depth_rejected: int


def nav_output(p: NavParams, h: HealthParams, s: NavState, t_us: int):
    """(NavInput or None when not initialised, NavEstimate or None) at t_us."""
    flags = health_flags(h, s, t_us)
    if not (s.att_ready and s.vel_ready and s.depth_ready and s.pos_ready):
        return None, None
    ar = p.ar
    f = ar.to_float
    dt = seconds(ar, t_us - s.t_pos_us)
    # the output smoothing carried on to t_us as the next DVL prediction will (frames and DVL samples
    # are not in step: a frame holds two or three of them, and the offsets would decay in alternate steps)
    go = clamp(dt * p.inv_out_tau, ar.zero, p.one)
    off_cn = s.off_cn_cms + (s.lag_cn_cms - s.off_cn_cms) * go
    off_ce = s.off_ce_cms + (s.lag_ce_cms - s.off_ce_cms) * go
    en, ee = velocity_error((s.pn_m, s.pe_m, s.cn_cms, s.ce_cms, s.sc_pct, s.hb_crad), s.vn_sm, s.ve_sm)
    vn = s.vn_sm + (en + off_cn) * p.m_per_cm
    ve = s.ve_sm + (ee + off_ce) * p.m_per_cm
    # the position extrapolated as the state will be predicted (on c, not on the smoothed c of the output)
    north = s.pn_m + s.off_n_m + (s.lag_n_m - s.off_n_m) * go + (s.vn_sm + en * p.m_per_cm) * dt
    east = s.pe_m + s.off_e_m + (s.lag_e_m - s.off_e_m) * go + (s.ve_sm + ee * p.m_per_cm) * dt
    depth = s.depth + s.vd_in * seconds(ar, t_us - s.t_depth_us)
    nav = NavInput(t_us=t_us, north_m=f(north), east_m=f(east), depth_m=f(depth), roll_rad=f(s.roll),
                   pitch_rad=f(s.pitch), heading_rad=f(s.heading), u_m_s=f(s.u), v_m_s=f(s.v), w_m_s=f(s.w),
                   p_rad_s=f(s.p_rate), q_rad_s=f(s.q_rate), r_rad_s=f(s.r_rate))
    est = NavEstimate(t_us=t_us, north_m=nav.north_m, east_m=nav.east_m, depth_m=nav.depth_m,
                      heading_rad=nav.heading_rad, vn_m_s=f(vn), ve_m_s=f(ve), vd_m_s=f(s.vd_in),
                      current_n_m_s=f(s.cn_cms) / 100.0, current_e_m_s=f(s.ce_cms) / 100.0,
                      pos_var_m2=f(s.p_pp), current_var_m2_s2=f(s.p_cc) / 1.0e4, flags=flags,
                      fixes_accepted=s.fixes_accepted, fixes_rejected=s.fixes_rejected, fixes_late=s.fixes_late,
                      bottom_rejected=s.bottom_rejected, depth_rejected=s.depth_rejected)
    return nav, est
