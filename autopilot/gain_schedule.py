"""Speed scheduling of the sliding-mode laws: the fin command scaled by the inverse of the fins' effectiveness.

    s(u) = (u0 / u_s)^2,   u_s = u clamped to [u_lo, u_hi],   delta = s(u) * delta_design(x)
Fin lift, and so every entry of b in x' = A x + b delta, grows with u^2. Scaling the designed command by
(u0/u)^2 keeps h^T b delta, the rate at which the law drives sigma, what the design placed at u0: the
switching term (h^T b)^-1 eta keeps its reach and the sampled pole of sigma inside the boundary layer
stays where the design put it. u0 is the design speed (the gains file's meta.u0_m_s).

Per frame s is read from a table of SCHED_PIECES straight pieces over [u_lo, u_hi] built at configuration
(autopilot.lookup_table: multiply, add, compare and one C cast, so it runs in Q16.16 as in float). Pieces of
1/16 of the band keep it within 0.8 % of (u0/u)^2 on the default band [0.8, 2.2] m/s.
"""
from __future__ import annotations

from dataclasses import dataclass

from autopilot.arith import Arith
from autopilot.lookup_table import LookupTable, make_table, table_value

SCHED_PIECES = 16
SCHED_OFF, SCHED_COMMANDED, SCHED_MEASURED = 0, 1, 2
SCHED_NAMES = {SCHED_OFF: "off", SCHED_COMMANDED: "commanded speed", SCHED_MEASURED: "measured speed"}


@dataclass(frozen=True)
class GainSchedule:
    """The table of s(u) = (u0/u)^2 over [u_lo, u_hi], in the numbers of its arithmetic."""

    source: int      # SCHED_COMMANDED: the leg's speed command; SCHED_MEASURED: the water speed u
    table: LookupTable


def make_gain_schedule(ar: Arith, source: int, u0_m_s: float, u_lo_m_s: float, u_hi_m_s: float) -> GainSchedule | None:
    """The schedule's table (config time); None when `source` is SCHED_OFF."""
    if source not in SCHED_NAMES:
        raise ValueError(f"gain schedule: unknown source {source!r}")
    if source == SCHED_OFF:
        return None
    if not (u0_m_s > 0.0 and 0.0 < u_lo_m_s < u_hi_m_s):
        raise ValueError(f"gain schedule: need u0 > 0 and 0 < u_lo < u_hi, got {u0_m_s}, {u_lo_m_s}, {u_hi_m_s}")
    return GainSchedule(source=source,
                        table=make_table(ar, lambda u: (u0_m_s / u) ** 2, u_lo_m_s, u_hi_m_s, SCHED_PIECES))


def gain_scale(g: GainSchedule, u_m_s):
    """s(u) (dimensionless) for speed u_m_s, clamped to the band first (per frame: no division)."""
    return table_value(g.table, u_m_s)
