"""Division-free helpers of the navigation filter: a bounded reciprocal and time stamps in seconds.

ratio(n, d) = n / d for 0 < d < 2**16 by normalisation and Newton's iteration: d is scaled by a power of
two into [1/2, 1) (a bisection of a 24-entry table, at most 5 compares; 2 for the band [1, 2) that holds
every Pn + 1), 1/d is seeded with the linear minimax 48/17 - 32/17 d of [1/2, 1] (relative error <= 1/17)
and refined three times, y <- y (2 - d y), each squaring the error (1/17 ** 8 = 1.4e-10 in float; in Q16.16
the rounding of the products, a few 1e-5 relative, dominates). reciprocal(d) is ratio(1, d) without the
product by n (the same number). Multiply, add and compare only: what the firmware does per sample instead
of `/`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith
from autopilot.fixed_point import Q16_16

POW2_MIN_EXP = -8          # the table covers denominators in [2**-8, 2**16)
POW2_COUNT = 24
UNIT_BAND = -POW2_MIN_EXP   # the band [1, 2): bounds[UNIT_BAND] = 2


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


def band(t: RatioTable, d) -> int:
    """The first k with d < bounds[k] (the last band if none): a bisection, at most 5 compares, tried after
    the band of [1, 2) that holds every normalised gain's Pn + 1 (2 compares)."""
    b = t.bounds
    if d < b[UNIT_BAND] and not d < b[UNIT_BAND - 1]:
        return UNIT_BAND
    lo, hi = 0, POW2_COUNT - 1
    while lo < hi:
        mid = (lo + hi) >> 1
        if d < b[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


def _unit_reciprocal(t: RatioTable, dm):
    """1 / dm for dm in [1/2, 1): the linear seed and the three Newton steps (written out: the hot path)."""
    two = t.two
    y = t.seed_a - t.seed_b * dm
    y = y * (two - dm * y)
    y = y * (two - dm * y)
    return y * (two - dm * y)


def reciprocal(t: RatioTable, d):
    """1 / d for a positive d (the bands as in `ratio`): one product fewer than ratio(one, d), the same number."""
    b = t.bounds
    if d < b[UNIT_BAND] and not d < b[UNIT_BAND - 1]:
        scale = t.inv_scales[UNIT_BAND]
    else:
        scale = t.inv_scales[band(t, d)]
    return scale * _unit_reciprocal(t, d * scale)


def ratio(t: RatioTable, n, d):
    """n / d for a positive d (below 2**-8 it is taken as 2**-8, at or above 2**16 as the top band)."""
    scale = t.inv_scales[band(t, d)]
    return (n * scale) * _unit_reciprocal(t, d * scale)


def seconds(ar: Arith, dt_us: int):
    """A time interval in µs as seconds in the numbers of `ar` (fixed: raw = dt_us * 65536 / 10**6, the
    integer multiply and constant divide a C compiler turns into a multiply and a shift)."""
    if ar.name == "fixed":
        return Q16_16((dt_us * 65536) // 1_000_000 if dt_us >= 0 else -((-dt_us * 65536) // 1_000_000))
    return dt_us * 1e-6


def same(a, b) -> bool:
    """a and b the same number (in Q16.16 also the same saturation flag, which a result carries on): what
    lets a memo of a function of that number give the result it gave before."""
    return a == b and getattr(a, "sat", False) == getattr(b, "sat", False)
