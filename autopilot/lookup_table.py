"""A function of one variable as a table of straight pieces: built at configuration, read per frame.

    y(x) = y_i + slope_i * (x - x_i),   i = trunc((x_c - lo) * 1/width),   x_c = x clamped to [lo, hi]
Multiply, add, compare and one C cast per read, so it runs in Q16.16 as in float; any division, root or
trig the function needs happens once, when the table is built.
"""
from __future__ import annotations

from dataclasses import dataclass
from collections.abc import Callable
from typing import Any

from autopilot.arith import Arith, clamp


@dataclass(frozen=True)
class LookupTable:
    ar: Arith
    lo: Any
    hi: Any
    inv_width: Any
    knots: tuple
    values: tuple
    slopes: tuple


def make_table(ar: Arith, fn: Callable[[float], float], lo: float, hi: float, pieces: int) -> LookupTable:
    """fn sampled at pieces + 1 even knots over [lo, hi] (config time)."""
    if not (hi > lo and pieces >= 1):
        raise ValueError(f"lookup table: need hi > lo and pieces >= 1, got [{lo}, {hi}], {pieces}")
    width = (hi - lo) / pieces
    knots = [lo + i * width for i in range(pieces + 1)]
    ys = [float(fn(x)) for x in knots]
    slopes = [(ys[i + 1] - ys[i]) / width for i in range(pieces)]
    return LookupTable(ar=ar, lo=ar.num(lo), hi=ar.num(hi), inv_width=ar.num(1.0 / width), knots=ar.vec(knots[:-1]),
                       values=ar.vec(ys[:-1]), slopes=ar.vec(slopes))


def table_value(t: LookupTable, x):
    """y(x), x clamped to the table's range first (per frame: no division)."""
    xc = clamp(x, t.lo, t.hi)
    index = t.ar.trunc_int((xc - t.lo) * t.inv_width)
    last = len(t.values) - 1
    i = index if index < last else last
    return t.values[i] + t.slopes[i] * (xc - t.knots[i])
