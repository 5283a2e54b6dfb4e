"""One code path for float and fixed point: the laws are written over number types with operators.

A law only ever uses `+ - *`, unary minus, `abs`, comparisons, and the helpers below, on numbers that
all come from one `Arith`: Python floats (the reference, `arith="float"`) or `Q16_16` (`arith="fixed"`).
Every constant a law needs (gains, limits, 1/dt, pi, the tanh table) is converted once, when the
configuration is built, with `Arith.num`; per frame no conversion, division, trig or sqrt happens.
Why operator overloading rather than an arithmetic object with `ar.mul(a, b)`: the float path stays
plain float arithmetic (fast, and readable as the paper's equations), and the fixed path cannot be
bypassed by accident, because Q16_16 refuses to mix with Python numbers. See docs/fixed-point.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any
from collections.abc import Callable

from autopilot.fixed_point import Q2_30, Q16_16

ARITH_NAMES = ("float", "fixed")

# tanh(x) for x >= 0 as cubic Hermite pieces on a uniform grid; beyond the last knot it returns 1.
# h = 0.25 on [0, 6): 24 pieces (120 constants); worst error 4.1e-5 in float, 5.8e-5 in Q16.16
# (measured over [-7, 7]; the step to 1 at x = 6 is 1.2e-5).
TANH_KNOT_STEP = 0.25
TANH_KNOTS = 24
TANH_RANGE = TANH_KNOT_STEP * TANH_KNOTS

# sin and cos on [-pi/2, pi/2] as their Taylor polynomials (odd to x^9, even to x^10) written in
# y = x * 2/pi (|y| <= 1, so no coefficient is too small for Q16.16), evaluated by Horner in y^2; the rest of
# (-pi, pi] by symmetry about +-pi/2. Truncation error at pi/2: 3.6e-6 (sin), 4.7e-7 (cos); in Q16.16 the
# rounding of the coefficients and of each product adds a few 1e-5 (tests/autopilot/test_trig_approx.py).
_HALF_PI = math.pi / 2.0
SIN_COEFFS = tuple((-1) ** k * _HALF_PI ** (2 * k + 1) / math.factorial(2 * k + 1) for k in range(5))
COS_COEFFS = tuple((-1) ** k * _HALF_PI ** (2 * k) / math.factorial(2 * k) for k in range(6))
# asin on [-ASIN_ARG_MAX, ASIN_ARG_MAX] as its series to x^9 (error 7.3e-4 rad at 0.7, 0.04 deg); the
# argument is clamped there (asin(0.7) = 44.4 deg, beyond any crab angle this autopilot holds).
ASIN_COEFFS = (1.0, 1.0 / 6.0, 3.0 / 40.0, 5.0 / 112.0, 35.0 / 1152.0)
ASIN_ARG_MAX = 0.7


@dataclass(frozen=True)
class TanhPiece:
    """tanh(x0 + t) ~ c0 + t*(c1 + t*(c2 + t*c3)) for 0 <= t < TANH_KNOT_STEP."""

    x0: Any
    c0: Any
    c1: Any
    c2: Any
    c3: Any


@dataclass(frozen=True)
class Arith:
    """The number system of one configuration, with the constants the generic helpers need."""

    name: str
    num: Callable[[float], Any]
    unit: Callable[[float], Any]  # a unit-vector component (|x| <= 1): Q2.30 in fixed point
    to_float: Callable[[Any], float]
    is_saturated: Callable[[Any], bool]
    trunc_int: Callable[[Any], int]
    zero: Any
    one: Any
    pi: Any
    two_pi: Any
    tanh_inv_step: Any
    tanh_range: Any
    tanh_pieces: tuple
    half_pi: Any
    two_over_pi: Any
    sin_coeffs: tuple
    cos_coeffs: tuple
    asin_coeffs: tuple
    asin_arg_max: Any
    # derived at configuration so that no helper negates a constant or slices a tuple per call:
    neg_one: Any
    neg_pi: Any
    neg_half_pi: Any
    sin_horner: tuple   # (highest coefficient, the others highest first), as _horner walks them
    cos_horner: tuple
    asin_horner: tuple

    def vec(self, values) -> tuple:
        """A tuple of numbers of this arithmetic (config time only)."""
        return tuple(self.num(float(v)) for v in values)


def _hermite_pieces(num) -> tuple:
    pieces = []
    h = TANH_KNOT_STEP
    for i in range(TANH_KNOTS):
        x0 = i * h
        x1 = x0 + h
        y0, y1 = math.tanh(x0), math.tanh(x1)
        m0, m1 = 1.0 - y0 * y0, 1.0 - y1 * y1
        c2 = (3.0 * (y1 - y0) / h - 2.0 * m0 - m1) / h
        c3 = (m0 + m1 - 2.0 * (y1 - y0) / h) / (h * h)
        pieces.append(TanhPiece(num(x0), num(y0), num(m0), num(c2), num(c3)))
    return tuple(pieces)


def _float_trunc(x: float) -> int:
    return int(x)


def _horner_order(coeffs: tuple) -> tuple:
    return coeffs[-1], coeffs[-2::-1]


def _make_arith(name: str, num, unit, to_float, is_saturated, trunc_int) -> Arith:
    pi = num(math.pi)
    half_pi = num(math.pi / 2.0)
    sin_coeffs = tuple(num(c) for c in SIN_COEFFS)
    cos_coeffs = tuple(num(c) for c in COS_COEFFS)
    asin_coeffs = tuple(num(c) for c in ASIN_COEFFS)
    return Arith(
        name=name,
        num=num,
        unit=unit,
        to_float=to_float,
        is_saturated=is_saturated,
        trunc_int=trunc_int,
        zero=num(0.0),
        one=num(1.0),
        pi=pi,
        two_pi=pi + pi,
        tanh_inv_step=num(1.0 / TANH_KNOT_STEP),
        tanh_range=num(TANH_RANGE),
        tanh_pieces=_hermite_pieces(num),
        half_pi=half_pi,
        two_over_pi=num(2.0 / math.pi),
        sin_coeffs=sin_coeffs,
        cos_coeffs=cos_coeffs,
        asin_coeffs=asin_coeffs,
        asin_arg_max=num(ASIN_ARG_MAX),
        neg_one=-num(1.0),
        neg_pi=-pi,
        neg_half_pi=-half_pi,
        sin_horner=_horner_order(sin_coeffs),
        cos_horner=_horner_order(cos_coeffs),
        asin_horner=_horner_order(asin_coeffs),
    )


FLOAT = _make_arith("float", float, float, float, lambda x: False, _float_trunc)
FIXED = _make_arith("fixed", Q16_16.from_float, Q2_30.from_float, Q16_16.to_float, lambda q: q.sat,
                    Q16_16.trunc_int)


def get_arith(name: str) -> Arith:
    """The arithmetic called `name` ("float" or "fixed"); ValueError naming it otherwise."""
    if name == "float":
        return FLOAT
    if name == "fixed":
        return FIXED
    raise ValueError(f"unknown arith {name!r}: expected one of {', '.join(ARITH_NAMES)}")


# ---- generic per-frame helpers: compare, add, multiply only ------------------------------------

def clamp(x, lo, hi):
    """x limited to [lo, hi] (lo <= hi)."""
    if x < lo:
        return lo
    if x > hi:
        return hi
    return x


def clamp_sym(x, limit):
    """x limited to [-limit, limit]; returns (value, saturated)."""
    if x > limit:
        return limit, True
    if x < -limit:
        return -limit, True
    return x, False


def sign(ar: Arith, x):
    """+1, -1 or 0 as numbers of `ar`."""
    if x > ar.zero:
        return ar.one
    if x < ar.zero:
        return ar.neg_one
    return ar.zero


def wrap_pi(ar: Arith, x):
    """x wrapped to (-pi, pi] by one compare-and-add; exact for x in (-3 pi, 3 pi]."""
    if x > ar.pi:
        return x - ar.two_pi
    if x <= ar.neg_pi:
        return x + ar.two_pi
    return x


def tanh_approx(ar: Arith, x):
    """tanh(x) from the cubic Hermite table: odd, |error| < 5e-5 (float) / 7e-5 (Q16.16), +-1 for |x| >= 6."""
    mag = abs(x)
    if mag >= ar.tanh_range:
        y = ar.one
    else:
        index = ar.trunc_int(mag * ar.tanh_inv_step)
        piece = ar.tanh_pieces[index if index < TANH_KNOTS else TANH_KNOTS - 1]
        t = mag - piece.x0
        y = piece.c0 + t * (piece.c1 + t * (piece.c2 + t * piece.c3))
    return -y if x < ar.zero else y


def _horner(horner: tuple, x2):
    """c0 + x2 * (c1 + x2 * (... + x2 * cn)) of horner = (cn, (cn-1, ..., c0))."""
    acc, rest = horner
    for c in rest:
        acc = c + x2 * acc
    return acc


def sin_cos_approx(ar: Arith, x):
    """(sin x, cos x) for x in (-pi, pi] (wrap first) by polynomials; multiply, add and compare only."""
    cos_sign_negative = False
    if x > ar.half_pi:
        x = ar.pi - x
        cos_sign_negative = True
    elif x < ar.neg_half_pi:
        x = ar.neg_pi - x
        cos_sign_negative = True
    y = x * ar.two_over_pi
    y2 = y * y
    s = y * _horner(ar.sin_horner, y2)
    c = _horner(ar.cos_horner, y2)
    return s, (-c if cos_sign_negative else c)


def asin_approx(ar: Arith, x):
    """asin(x) by its series, x clamped to +-ASIN_ARG_MAX first; returns (angle, clamped)."""
    x, clamped = clamp_sym(x, ar.asin_arg_max)
    return x * _horner(ar.asin_horner, x * x), clamped


def only_shrink(old, candidate, saturated: bool):
    """Anti-windup: while the output is saturated an integrator may only move toward zero."""
    if saturated and abs(candidate) > abs(old):
        return old
    return candidate


def dot(a: tuple, b: tuple):
    """Inner product of two equal, fixed-length tuples (3 or 4 terms here)."""
    acc = a[0] * b[0]
    for i in range(1, len(a)):
        acc = acc + a[i] * b[i]
    return acc
