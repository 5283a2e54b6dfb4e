"""Division-free helpers of the navigation filter: a bounded reciprocal and time stamps in seconds.

ratio(n, d) = n / d for 0 < d < 2**16 by normalisation and Newton's iteration: d is scaled by a power of two
into [1/2, 1) (a bounded search of a 24-entry table, so the compare count is fixed), 1/d is seeded with the
linear minimax 48/17 - 32/17 d of [1/2, 1] (relative error <= 1/17) and refined three times, y <- y (2 - d y), each
squaring the error (1/17 ** 8 = 1.4e-10 in float; in Q16.16 the rounding of the products, a few 1e-5
relative, dominates). Multiply, add and compare only: what the firmware does per sample instead of `/`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith
from autopilot.fixed_point import Q16_16

POW2_MIN_EXP = -8          # the table covers denominators in [2**-8, 2**16)
POW2_COUNT = 24
NEWTON_STEPS = 3


@dataclass(frozen=True)
class RatioTable:
    """Config-time constants of `ratio` in the numbers of one Arith."""

    ar: Arith
    bounds: tuple       # 2**(k+1) for each k of the table (upper edge of each band)
    inv_scales: tuple   # 2**-(k+1): d * scale in [1/2, 1)
    seed_a: Any         # 48/17
    seed_b: Any         # 32/17
    two: Any


def make_ratio_table(ar: Arith) -> RatioTable:
    exps = range(POW2_MIN_EXP, POW2_MIN_EXP + POW2_COUNT)
    return RatioTable(ar=ar, bounds=tuple(ar.num(2.0 ** (k + 1)) for k in exps),
                      inv_scales=tuple(ar.num(2.0 ** -(k + 1)) for k in exps),
                      seed_a=ar.num(48.0 / 17.0), seed_b=ar.num(32.0 / 17.0), two=ar.num(2.0))


def ratio(t: RatioTable, n, d):
    """n / d for a positive d (below 2**-8 it is taken as 2**-8, at or above 2**16 as the top band)."""
    index = POW2_COUNT - 1
    for i in range(POW2_COUNT):
        if d < t.bounds[i]:
            index = i
            break
    scale = t.inv_scales[index]
    dm = d * scale
    y = t.seed_a - t.seed_b * dm
    for _ in range(NEWTON_STEPS):
        y = y * (t.two - dm * y)
    return (n * scale) * y


def seconds(ar: Arith, dt_us: int):
    """A time interval in µs as seconds in the numbers of `ar` (fixed: raw = dt_us * 65536 / 10**6, the
    integer multiply and constant divide a C compiler turns into a multiply and a shift)."""
    if ar.name == "fixed":
        return Q16_16((dt_us * 65536) // 1_000_000 if dt_us >= 0 else -((-dt_us * 65536) // 1_000_000))
    return dt_us * 1e-6
