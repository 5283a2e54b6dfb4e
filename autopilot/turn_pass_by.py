"""Pass-by turn phase: after a pass-by switch, turn at full rudder onto the next leg's crab heading.

The wheel-over point (autopilot/waypoints.py) is where a full-rudder arc from this leg's heading onto the next
leg's crab heading ends on the next line: L_wo = R tan(|dpsi|/2) + lag + the current's terms. At the switch the
vehicle is L_wo short of the next line, further off it than the heading law's saturation distance, so the law
alone would command its closing angle (45 deg beyond the crab), roll out on that intercept and close the rest
slowly: the lane would start tens of metres late. This phase flies the turn the wheel-over assumed.

Per frame (compare and add only; s = the turn's sign, psi = heading, crab = the next leg's crab):

    g      = s wrap(psi - psi_mid)          psi_mid the bisector of the two courses: g runs -|delta|/2 .. +|delta|/2
    left   = |delta|/2 + s crab - g         the turn left to the crab heading (no wrap: |g| < pi in a pass-by turn)
    psi_com = psi + s psi_lim               while left > psi_lim (the forced direction, as the keyhole's)
    psi_com = psi_out + crab                otherwise (the heading loop rolls out onto it)

The phase ends (the law's command is used from that frame on) when left <= beta (WP_PB_OUT_DEG), or when the
law commands a heading beyond the crab heading, s wrap(psi_law - psi_out - crab) > 0: the vehicle has reached or
passed the next line, and the law's return is the tighter turn. Short of the line the law commands its closing
angle, an intercept short of the crab heading, and the phase turns on past it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith, sin_cos_approx, wrap_pi


@dataclass(frozen=True)
class PassByTurn:
    """One pass-by turn in the frame's numbers (config time)."""

    sign: int               # +1 right, -1 left
    mid_heading_rad: Any    # bisector of this leg's course and the next leg's
    half_turn_rad: Any      # |delta| / 2
    out_rad: Any            # beta: hand over this far short of the crab heading
    lim_rad: Any            # the forced turn's heading command offset (psi_lim)
    course_out_rad: Any = None   # the next leg's course
    wp_n_m: Any = None           # the waypoint W between the legs
    wp_e_m: Any = None
    right_n: Any = None          # the next leg's right normal
    right_e: Any = None
    r_turn_m: Any = None         # R
    lag_m: Any = None            # the rudder lag (advance at the full speed before the arc)
    lag_s: Any = None            # the drift time of the lag (0: the plant's time to 90 deg is R (pi/2) / (0.8 U))
    turn_s_rad: Any = None       # R / (U spd_rat): time per radian of the full-rudder turn
    predict: bool = False        # the wheel-over point from turn_end_offset_m (WP_PB_PREDICT)
    hold: bool = True            # the turn phase after the switch (WP_PB_HOLD)


def make_pass_by_turn(ar: Arith, turn_rad: float, course_out_rad: float, out_deg: float,
                      psi_lim_rad: float, wp_ne: tuple = (0.0, 0.0), r_turn_m: float = 1.0, lag_m: float = 0.0,
                      speed_m_s: float = 1.0, spd_rat: float = 1.0, predict: bool = False,
                      hold: bool = True) -> PassByTurn:
    """turn_rad: the course change (+ right, |turn| < pi); course_out_rad: the next leg's course; wp_ne: W (m);
    r_turn_m, lag_m, spd_rat: WP_TURN_R_M, WP_TURN_LAG_M, WP_TURN_SPD_RAT; speed_m_s: this leg's speed."""
    s = 1 if turn_rad >= 0.0 else -1
    mid = course_out_rad - s * abs(turn_rad) / 2.0
    u = max(speed_m_s, 0.1)
    return PassByTurn(sign=s, mid_heading_rad=ar.num(math.atan2(math.sin(mid), math.cos(mid))),
                      half_turn_rad=ar.num(abs(turn_rad) / 2.0), out_rad=ar.num(math.radians(out_deg)),
                      lim_rad=ar.num(psi_lim_rad), course_out_rad=ar.num(course_out_rad),
                      wp_n_m=ar.num(wp_ne[0]), wp_e_m=ar.num(wp_ne[1]),
                      right_n=ar.unit(-math.sin(course_out_rad)), right_e=ar.unit(math.cos(course_out_rad)),
                      r_turn_m=ar.num(r_turn_m), lag_m=ar.num(lag_m), lag_s=ar.zero,
                      turn_s_rad=ar.num(r_turn_m / (u * spd_rat)), predict=predict, hold=hold)


def _turn_left_rad(ar: Arith, pt: PassByTurn, heading_rad, crab_out_rad):
    """The turn left from the heading to the next leg's crab heading, in the turn's direction (rad)."""
    g = wrap_pi(ar, heading_rad - pt.mid_heading_rad)
    crab = crab_out_rad
    if pt.sign < 0:
        g, crab = ar.zero - g, ar.zero - crab
    return pt.half_turn_rad + crab - g


def turn_end_offset_m(ar: Arith, pt: PassByTurn, north_m, east_m, heading_rad, current_n_m_s, current_e_m_s,
                      crab_out_rad):
    """Where a full-rudder turn begun now onto the next leg's crab heading ends: its cross-track error on the
    next leg (m, + right). The lag at the heading, then the arc of radius R (water frame), and the current over
    both. The switch is due when it reaches the line: sign * offset <= 0."""
    left = _turn_left_rad(ar, pt, heading_rad, crab_out_rad)
    s_h, c_h = sin_cos_approx(ar, heading_rad)
    if left > ar.zero:
        s_o, c_o = sin_cos_approx(ar, wrap_pi(ar, pt.course_out_rad + crab_out_rad))
    else:
        left, s_o, c_o = ar.zero, s_h, c_h
    arc_n = pt.r_turn_m * (s_o - s_h)
    arc_e = pt.r_turn_m * (c_h - c_o)
    if pt.sign < 0:
        arc_n, arc_e = ar.zero - arc_n, ar.zero - arc_e
    drift_s = pt.lag_s + left * pt.turn_s_rad
    end_n = north_m - pt.wp_n_m + pt.lag_m * c_h + current_n_m_s * drift_s + arc_n
    end_e = east_m - pt.wp_e_m + pt.lag_m * s_h + current_e_m_s * drift_s + arc_e
    return end_n * pt.right_n + end_e * pt.right_e


def pass_by_turn_step(ar: Arith, pt: PassByTurn, heading_rad, psi0_out_rad, crab_out_rad, psi_com_law_rad):
    """(still turning, psi_com) of a pass-by turn in progress; heading_rad wrapped to (-pi, pi]. When the phase
    ends, psi_com is the law's command."""
    left = _turn_left_rad(ar, pt, heading_rad, crab_out_rad)
    if left <= pt.out_rad:
        return False, psi_com_law_rad
    target = wrap_pi(ar, psi0_out_rad + crab_out_rad)
    beyond = wrap_pi(ar, psi_com_law_rad - target)
    if (beyond > ar.zero) if pt.sign > 0 else (beyond < ar.zero):
        return False, psi_com_law_rad
    if left > pt.lim_rad:
        return True, wrap_pi(ar, heading_rad + pt.lim_rad) if pt.sign > 0 else wrap_pi(ar, heading_rad - pt.lim_rad)
    return True, target
