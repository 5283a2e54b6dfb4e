"""Keyhole turn: a course change too sharp for a pass-by arc, flown as turn-away then turn-through.

A pass-by arc tangent to both legs starts R tan(|delta|/2) before the waypoint and passes it at
R (1/cos(|delta|/2) - 1): beyond about 160 deg that is most of a leg and tens of metres off the waypoint, and a
reversal onto the line it came along cannot be flown at all (the arc ends 2R off it). The keyhole (bulb,
teardrop) turn passes by the waypoint W, turns AWAY from the turn by alpha on one full-rudder circle,
then TOWARD it through alpha + |delta| on a second circle that is tangent to the first and to the next leg's
line, and so joins the next leg tangentially from its inside. Both circles have the radius R (WP_TURN_R_M);
their centres are 2R apart and the second lies R inside the next line, which gives (W at the origin, the
turn-away begun the lead a = WP_KH_LEAD_M before W, so that it never crosses the next line outward):

    cos(alpha + |delta|) = (R (1 + cos delta) - a sin|delta|) / (2 R),   alpha + |delta| in (pi, 2 pi)

(a = 15 m: alpha = 90 deg for a reversal onto the same line, 96 deg for 170 deg, 111 deg for 150 deg, 125 deg for
135 deg; W is passed 5.7 m off). At the switch
between the circles the vehicle is D = R (1 - cos(alpha + |delta|)) inside the next line.

Per frame (`keyhole_step`), comparisons and one heading command only; s = the turn's sign, psi = heading:
- phase AWAY: psi_com = psi_leg - s alpha (less than pi away, so the heading loop turns the short way, away
  from the turn). Ends when the vehicle is inside the next line by what a full-rudder turn from its present
  heading needs, rho = the turn left to the next course (s wrap(psi_out - psi), in [0, 2 pi)):
      D(psi) = R (1 - cos rho) + lag sin rho + rho (k_n c_n + k_e c_e)
  (the rudder lag, and the drift toward the outside during that turn, rho R / (U spd_rat) times the current
  across the next line, linear in the observer's current c with coefficients per turn; cos and sin of
  psi_out - psi by the polynomials of arith.py); at psi_leg - s alpha in still water that is the switch
  between the circles;
- phase TOWARD: psi_com = psi + s psi_lim (the forced direction: a full-rudder turn toward the next leg, which
  may be more than pi). Ends when s wrap(psi - psi_mid) >= (alpha + |delta|)/2 - beta, psi_mid the heading
  half way through the whole manoeuvre (so the compare never wraps), beta = WP_KH_OUT_DEG; the next leg's
  guidance then rolls out onto the line.
The position trigger, not the heading, ends the turn-away, so a current that sets the vehicle inside or
outside during it is taken up there.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith, sin_cos_approx, wrap_pi

PHASE_NONE, PHASE_AWAY, PHASE_TOWARD = 0, 1, 2
ALPHA_MAX_RAD = math.radians(150.0)   # beyond, the turn is not sharp enough for a keyhole through W


@dataclass(frozen=True)
class KeyholePlan:
    """A keyhole at a waypoint (float, config time)."""

    turn_rad: float         # delta, + = to the right
    away_rad: float         # alpha
    r_turn_m: float
    lag_m: float
    lead_m: float           # the turn-away begins this far before W (the leg ends lead + lag before it)
    k_n_s_rad: float        # D change per rad of turn left per m/s of current north (s/rad)
    k_e_s_rad: float
    course_in_rad: float    # this leg's course
    course_out_rad: float   # the next leg's course


@dataclass(frozen=True)
class KeyholeTurn:
    """KeyholePlan in the frame's numbers."""

    sign: int               # +1 right, -1 left
    away_heading_rad: Any   # psi_leg - s alpha, wrapped
    mid_heading_rad: Any    # half way through the manoeuvre, wrapped
    out_heading_rad: Any    # the next leg's course
    out_half_rad: Any       # (alpha + |delta|)/2 - beta
    r_turn_m: Any
    lag_m: Any
    lead_m: Any
    k_n_s_rad: Any
    k_e_s_rad: Any
    turn_rad: Any           # s * psi_lim: the forced turn's heading command offset
    two_pi: Any


def away_angle_rad(turn_rad: float, r_turn_m: float, lead_m: float) -> float:
    """alpha of the keyhole for a course change delta (rad), begun lead_m before W (nan if there is none)."""
    d = abs(turn_rad)
    c = (r_turn_m * (1.0 + math.cos(d)) - lead_m * math.sin(d)) / (2.0 * r_turn_m)
    if not -1.0 <= c <= 1.0:
        return math.nan
    return 2.0 * math.pi - d - math.acos(c)


def switch_inside_m(r_turn_m: float, lag_m: float, turn_left_rad: float) -> float:
    """Still water: the inside distance from the next line at which a full-rudder turn of turn_left_rad
    (rad, toward the line) joins it, the rudder lag included: R (1 - cos rho) + lag sin rho."""
    return r_turn_m * (1.0 - math.cos(turn_left_rad)) + lag_m * math.sin(turn_left_rad)


def plan_keyhole(turn_rad: float, course_in_rad: float, course_out_rad: float, r_turn_m: float, lag_m: float,
                 speed_m_s: float, spd_rat: float, lead_m: float = 0.0) -> KeyholePlan | None:
    """The keyhole for this turn, or None when its turn-away would exceed ALPHA_MAX_RAD (a turn this mild is
    flown pass-by)."""
    alpha = away_angle_rad(turn_rad, r_turn_m, lead_m)
    if not 0.0 < alpha <= ALPHA_MAX_RAD:
        return None
    s = 1.0 if turn_rad >= 0.0 else -1.0
    t_per_rad = r_turn_m / (max(speed_m_s, 0.1) * spd_rat)
    rn, re = -math.sin(course_out_rad), math.cos(course_out_rad)     # the next leg's right normal
    # current toward the outside of the next line: -s (c . right); its drift during the turn is started inside
    return KeyholePlan(turn_rad, alpha, r_turn_m, lag_m, lead_m, -s * rn * t_per_rad, -s * re * t_per_rad,
                       course_in_rad, course_out_rad)


def _wrap(x: float) -> float:
    return math.atan2(math.sin(x), math.cos(x))


def make_keyhole_turn(ar: Arith, k: KeyholePlan, out_deg: float, psi_lim_rad: float) -> KeyholeTurn:
    s = 1 if k.turn_rad >= 0.0 else -1
    total = k.away_rad + abs(k.turn_rad)
    return KeyholeTurn(sign=s, away_heading_rad=ar.num(_wrap(k.course_in_rad - s * k.away_rad)),
                       mid_heading_rad=ar.num(_wrap(k.course_in_rad + s * (abs(k.turn_rad) - k.away_rad) / 2.0)),
                       out_heading_rad=ar.num(_wrap(k.course_out_rad)),
                       out_half_rad=ar.num(total / 2.0 - math.radians(out_deg)), r_turn_m=ar.num(k.r_turn_m),
                       lag_m=ar.num(k.lag_m), lead_m=ar.num(k.lead_m), k_n_s_rad=ar.num(k.k_n_s_rad),
                       k_e_s_rad=ar.num(k.k_e_s_rad),
                       turn_rad=ar.num(s * psi_lim_rad), two_pi=ar.num(2.0 * math.pi))


def keyhole_step(ar: Arith, kt: KeyholeTurn, phase: int, heading_rad, d1_next_m, current_n_m_s, current_e_m_s):
    """(new phase, psi_com) of a keyhole in progress; phase PHASE_NONE when done (psi_com None then).
    d1_next_m: the cross-track error on the next leg (right +); heading_rad wrapped to (-pi, pi]."""
    if phase == PHASE_AWAY:
        x = wrap_pi(ar, kt.out_heading_rad - heading_rad)
        sin_x, cos_x = sin_cos_approx(ar, x)
        if kt.sign < 0:
            x, sin_x, d1_next_m = ar.zero - x, ar.zero - sin_x, ar.zero - d1_next_m
        rho = x + kt.two_pi if x < ar.zero else x   # the turn left, toward the next leg
        need = (kt.r_turn_m - kt.r_turn_m * cos_x + kt.lag_m * sin_x
                + rho * (kt.k_n_s_rad * current_n_m_s + kt.k_e_s_rad * current_e_m_s))
        if d1_next_m < need:
            return PHASE_AWAY, kt.away_heading_rad
        phase = PHASE_TOWARD
    g = wrap_pi(ar, heading_rad - kt.mid_heading_rad)
    if kt.sign < 0:
        g = ar.zero - g
    if g >= kt.out_half_rad:
        return PHASE_NONE, None
    return PHASE_TOWARD, wrap_pi(ar, heading_rad + kt.turn_rad)
