"""Speed scheduling of the sliding-mode laws: the fin command scaled by the inverse of the fins' effectiveness.

    s(u) = (u0 / u_s)^2,   u_s = u clamped to [u_lo, u_hi],   delta = s(u) * delta_design(x)
Fin lift, and so every entry of b in x' = A x + b delta, grows with u^2. Scaling the designed command by
(u0/u)^2 keeps h^T b delta, the rate at which the law drives sigma, what the design placed at u0: the
switching term (h^T b)^-1 eta keeps its reach and the sampled pole of sigma inside the boundary layer
stays where the design put it. u0 is the design speed (the gains file's meta.u0_m_s).

Per frame s is read from a table of SCHED_PIECES straight pieces over [u_lo, u_hi] built at configuration
(the one place with a division): index = trunc((u_s - u_lo) * 1/width), s = s_i + slope_i * (u_s - u_i).
Multiply, add, compare and one C cast, so it runs in Q16.16 as in float. The linear interpolation of
(u0/u)^2 over pieces of 1/16 of the band is within 0.8 % of the exact value on the default band [0.8, 2.2] m/s.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith, clamp

SCHED_PIECES = 16
SCHED_OFF, SCHED_COMMANDED, SCHED_MEASURED = 0, 1, 2
SCHED_NAMES = {SCHED_OFF: "off", SCHED_COMMANDED: "commanded speed", SCHED_MEASURED: "measured speed"}


@dataclass(frozen=True)
class GainSchedule:
    """The table of s(u) = (u0/u)^2 over [u_lo, u_hi], in the numbers of `ar`."""

    ar: Arith
    source: int      # SCHED_COMMANDED: the leg's speed command; SCHED_MEASURED: the water speed u
    u_lo_m_s: Any
    u_hi_m_s: Any
    inv_width_s_m: Any
    knots_m_s: tuple
    values: tuple
    slopes_s_m: tuple


def make_gain_schedule(ar: Arith, source: int, u0_m_s: float, u_lo_m_s: float, u_hi_m_s: float) -> GainSchedule | None:
    """The schedule's table (config time); None when `source` is SCHED_OFF."""
    if source not in SCHED_NAMES:
        raise ValueError(f"gain schedule: unknown source {source!r}")
    if source == SCHED_OFF:
        return None
    if not (u0_m_s > 0.0 and 0.0 < u_lo_m_s < u_hi_m_s):
        raise ValueError(f"gain schedule: need u0 > 0 and 0 < u_lo < u_hi, got {u0_m_s}, {u_lo_m_s}, {u_hi_m_s}")
    width = (u_hi_m_s - u_lo_m_s) / SCHED_PIECES
    knots = [u_lo_m_s + i * width for i in range(SCHED_PIECES + 1)]
    s = [(u0_m_s / u) ** 2 for u in knots]
    slopes = [(s[i + 1] - s[i]) / width for i in range(SCHED_PIECES)]
    return GainSchedule(ar=ar, source=source, u_lo_m_s=ar.num(u_lo_m_s), u_hi_m_s=ar.num(u_hi_m_s),
                        inv_width_s_m=ar.num(1.0 / width), knots_m_s=ar.vec(knots[:-1]), values=ar.vec(s[:-1]),
                        slopes_s_m=ar.vec(slopes))


def gain_scale(g: GainSchedule, u_m_s):
    """s(u) (dimensionless) for speed u_m_s, clamped to the band first (per frame: no division)."""
    u = clamp(u_m_s, g.u_lo_m_s, g.u_hi_m_s)
    index = g.ar.trunc_int((u - g.u_lo_m_s) * g.inv_width_s_m)
    i = index if index < SCHED_PIECES else SCHED_PIECES - 1
    return g.values[i] + g.slopes_s_m[i] * (u - g.knots_m_s[i])
