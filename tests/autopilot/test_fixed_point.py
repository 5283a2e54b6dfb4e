"""Q16.16 and Q2.30 with C semantics: tables of exact results, then properties against exact rationals."""
import math
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from autopilot.fixed_point import ONE_RAW, RAW_MAX, RAW_MIN, UNIT_ONE_RAW, Q2_30, Q16_16

LSB = 1.0 / ONE_RAW
raw32 = st.integers(min_value=RAW_MIN, max_value=RAW_MAX)


def q(x: float) -> Q16_16:
    return Q16_16.from_float(x)


def exact(a: Q16_16) -> Fraction:
    return Fraction(a.raw, ONE_RAW)


def c_trunc(fr: Fraction) -> int:
    """C99 integer division semantics: truncate toward zero."""
    n = abs(fr.numerator) // fr.denominator
    return n if fr >= 0 else -n


def c_sat(value: int) -> tuple:
    return (min(max(value, RAW_MIN), RAW_MAX), not RAW_MIN <= value <= RAW_MAX)


@pytest.mark.parametrize("a, b, expected", [
    (1.5, 2.0, 3.0),
    (-1.5, 0.5, -0.75),
    (0.25, 0.25, 0.0625),
    (-3.0, -4.0, 12.0),
    (100.0, 300.0, 30000.0),
])
def test_multiplication_of_exact_values_is_exact(a, b, expected):
    r = q(a) * q(b)
    assert r.to_float() == expected and not r.sat


@pytest.mark.parametrize("a_raw, b_raw, expected_raw", [
    (1, 1, 0),            # 2^-32 truncates to 0
    (-1, 1, 0),           # toward zero, where a floor shift would give -1
    (-1, 32768, 0),       # -0.5 LSB -> 0
    (-3, 32768, -1),      # -1.5 LSB -> -1 (floor would give -2)
    (3, 32768, 1),        # +1.5 LSB -> 1
    (-ONE_RAW - 1, ONE_RAW // 2, -(ONE_RAW // 2)),  # -(1 + 2^-16) * 0.5 = -0.5 - 2^-17 -> -0.5
])
def test_multiplication_truncates_toward_zero(a_raw, b_raw, expected_raw):
    assert (Q16_16(a_raw) * Q16_16(b_raw)).raw == expected_raw


@pytest.mark.parametrize("op, a, b, expected_raw", [
    ("mul", 200.0, 200.0, RAW_MAX),
    ("mul", -200.0, 200.0, RAW_MIN),
    ("add", 32767.0, 1.0, RAW_MAX),
    ("sub", -32767.0, 2.0, RAW_MIN),
    ("mul", -32768.0, -32768.0, RAW_MAX),
])
def test_overflow_saturates_to_int32_and_is_flagged(op, a, b, expected_raw):
    x, y = q(a), q(b)
    r = {"mul": x * y, "add": x + y, "sub": x - y}[op]
    assert r.raw == expected_raw and r.sat


def test_negating_the_most_negative_value_saturates_and_is_flagged():
    r = -Q16_16(RAW_MIN)
    assert r.raw == RAW_MAX and r.sat
    assert abs(Q16_16(RAW_MIN)).raw == RAW_MAX


def test_saturation_flag_is_sticky_through_later_operations():
    big = q(30000.0) + q(30000.0)
    assert big.sat
    later = (big * q(0.001)) - q(1.0)
    assert later.sat and not later.raw == RAW_MAX


def test_unsaturated_results_carry_no_flag():
    r = (q(1.25) * q(-3.5) + q(7.0)) - q(0.125)
    assert not r.sat and r.to_float() == pytest.approx(2.5, abs=LSB)


@pytest.mark.parametrize("x, expected_raw, sat", [
    (0.0, 0, False),
    (1.0, ONE_RAW, False),
    (-1.0, -ONE_RAW, False),
    (0.5 * LSB, 1, False),         # ties away from zero, like lround
    (-0.5 * LSB, -1, False),
    (0.49 * LSB, 0, False),
    (1e9, RAW_MAX, True),
    (-1e9, RAW_MIN, True),
    (math.inf, RAW_MAX, True),
    (-math.inf, RAW_MIN, True),
])
def test_from_float_rounds_to_nearest_and_saturates(x, expected_raw, sat):
    r = q(x)
    assert (r.raw, r.sat) == (expected_raw, sat)


def test_from_float_refuses_nan():
    with pytest.raises(ValueError, match="NaN"):
        q(math.nan)


@pytest.mark.parametrize("expr", [
    lambda: q(1.0) * 2.0,
    lambda: 2.0 * q(1.0),
    lambda: q(1.0) + 1,
    lambda: 1 - q(1.0),
    lambda: q(1.0) < 0.5,
    lambda: q(1.0) / q(2.0),
    lambda: q(2.0) ** q(2.0),
    lambda: math.sin(q(1.0)),
])
def test_mixing_with_python_numbers_or_dividing_is_refused(expr):
    with pytest.raises(TypeError):
        expr()


def test_values_are_immutable():
    x = q(1.0)
    with pytest.raises(AttributeError):
        x.raw = 5


@pytest.mark.parametrize("x, expected", [(2.75, 2), (-2.75, -2), (0.99, 0), (-0.0001, 0), (7.0, 7)])
def test_trunc_int_truncates_toward_zero(x, expected):
    assert q(x).trunc_int() == expected


def test_comparisons_and_truthiness_follow_the_represented_value():
    assert q(-1.0) < q(0.0) <= q(0.0) < q(1.0)
    assert q(2.0) >= q(2.0) > q(1.5)
    assert not q(0.0) and q(LSB)
    assert q(1.5) == q(1.5) and q(1.5) != q(1.5 + LSB)


# ---- properties against exact rational arithmetic ---------------------------------------------

@settings(max_examples=400, deadline=None)
@given(raw32, raw32)
def test_mul_equals_truncated_exact_product_then_saturated(a, b):
    x, y = Q16_16(a), Q16_16(b)
    expected_raw, expected_sat = c_sat(c_trunc(exact(x) * exact(y) * ONE_RAW))
    r = x * y
    assert (r.raw, r.sat) == (expected_raw, expected_sat)


@settings(max_examples=400, deadline=None)
@given(raw32, raw32)
def test_add_and_sub_equal_exact_sum_then_saturated(a, b):
    x, y = Q16_16(a), Q16_16(b)
    assert ((x + y).raw, (x + y).sat) == c_sat(a + b)
    assert ((x - y).raw, (x - y).sat) == c_sat(a - b)


@settings(max_examples=400, deadline=None)
@given(st.integers(min_value=-(1 << 24), max_value=1 << 24), st.integers(min_value=-(1 << 24), max_value=1 << 24))
def test_unsaturated_product_is_within_one_lsb_of_exact_and_never_away_from_zero(a, b):
    x, y = Q16_16(a), Q16_16(b)
    r = x * y
    true = exact(x) * exact(y)
    if r.sat:
        return
    assert abs(exact(r) - true) < Fraction(1, ONE_RAW)
    assert abs(exact(r)) <= abs(true)


@settings(max_examples=400, deadline=None)
@given(st.floats(min_value=-32768.0, max_value=32767.0, allow_nan=False))
def test_float_round_trip_is_within_half_an_lsb(x):
    r = q(x)
    assert not r.sat
    assert abs(r.to_float() - x) <= 0.5 * LSB


# ---- Q2.30 unit-vector components -----------------------------------------------------------------


@pytest.mark.parametrize("a, u, expected", [
    (300.0, 1.0, 300.0),
    (300.0, -1.0, -300.0),
    (300.0, 0.5, 150.0),
    (-7.25, 0.25, -1.8125),
])
def test_projection_on_a_unit_component_is_exact_for_exact_values(a, u, expected):
    r = q(a) * Q2_30.from_float(u)
    assert type(r) is Q16_16 and r.to_float() == expected and not r.sat
    assert (Q2_30.from_float(u) * q(a)).raw == r.raw


def test_unit_component_keeps_precision_that_q16_16_would_lose():
    u = 0.1234567890123
    far = 2500.0
    fine = (q(far) * Q2_30.from_float(u)).to_float()
    coarse = (q(far) * q(u)).to_float()
    assert abs(fine - far * u) < 2 * LSB
    assert abs(coarse - far * u) > 10 * abs(fine - far * u)


@pytest.mark.parametrize("expr", [
    lambda: Q2_30.from_float(0.5) + Q2_30.from_float(0.5),
    lambda: Q2_30.from_float(0.5) * Q2_30.from_float(0.5),
    lambda: Q2_30.from_float(0.5) * 2.0,
    lambda: q(1.0) + Q2_30.from_float(0.5),
    lambda: Q2_30.from_float(0.5) < Q2_30.from_float(0.6),
])
def test_unit_components_only_multiply_a_q16_16(expr):
    with pytest.raises(TypeError):
        expr()


def test_unit_component_range_saturates_at_two():
    assert Q2_30.from_float(3.0).sat and not Q2_30.from_float(-1.0).sat


@settings(max_examples=400, deadline=None)
@given(raw32, st.integers(min_value=-UNIT_ONE_RAW, max_value=UNIT_ONE_RAW))
def test_projection_equals_truncated_exact_product_then_saturated(a, u):
    x, v = Q16_16(a), Q2_30(u)
    expected = c_sat(c_trunc(Fraction(a * u, UNIT_ONE_RAW)))
    r = x * v
    assert (r.raw, r.sat) == expected
