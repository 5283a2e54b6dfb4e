"""The generic helpers give the same answers in float and in Q16.16 (one code path, two number types)."""
import math

import pytest

from autopilot.arith import FIXED, FLOAT, clamp, clamp_sym, dot, get_arith, only_shrink, sign, tanh_approx, wrap_pi

BOTH = [FLOAT, FIXED]
LSB = 2.0 ** -16


def f(ar, x):
    return ar.to_float(x)


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
@pytest.mark.parametrize("x_deg, expected_deg", [
    (0.0, 0.0),
    (179.0, 179.0),
    (180.0, 180.0),        # (-pi, pi]: +180 stays
    (-180.0, 180.0),       # -180 maps to +180
    (181.0, -179.0),
    (-181.0, 179.0),
    (358.0, -2.0),         # heading 179, command -179: error is -2 deg, not 358
    (-358.0, 2.0),
    (539.0, 179.0),        # one pass covers (-3 pi, 3 pi]
    (-539.0, -179.0),
])
def test_wrap_pi_takes_the_short_way_across_180(ar, x_deg, expected_deg):
    got = math.degrees(f(ar, wrap_pi(ar, ar.num(math.radians(x_deg)))))
    assert got == pytest.approx(expected_deg, abs=1e-3)


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
@pytest.mark.parametrize("x, expected", [(-2.0, -1.0), (-1e-4, -1.0), (0.0, 0.0), (1e-4, 1.0), (3.0, 1.0)])
def test_sign_is_minus_one_zero_or_one(ar, x, expected):
    assert f(ar, sign(ar, ar.num(x))) == expected


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
@pytest.mark.parametrize("x, lo, hi, expected", [(5.0, -1.0, 1.0, 1.0), (-5.0, -1.0, 1.0, -1.0), (0.3, -1.0, 1.0, 0.3)])
def test_clamp_limits_to_the_interval(ar, x, lo, hi, expected):
    assert f(ar, clamp(ar.num(x), ar.num(lo), ar.num(hi))) == pytest.approx(expected, abs=LSB)


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
@pytest.mark.parametrize("x, expected, saturated", [(2.0, 1.5, True), (-2.0, -1.5, True), (1.0, 1.0, False)])
def test_clamp_sym_reports_saturation(ar, x, expected, saturated):
    value, sat = clamp_sym(ar.num(x), ar.num(1.5))
    assert (f(ar, value), sat) == (expected, saturated)


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_tanh_table_is_odd_bounded_and_close_to_tanh(ar):
    worst = 0.0
    for i in range(-3000, 3001):
        x = i * 0.0025
        y = f(ar, tanh_approx(ar, ar.num(x)))
        worst = max(worst, abs(y - math.tanh(x)))
        assert -1.0 <= y <= 1.0
        assert f(ar, tanh_approx(ar, ar.num(-x))) == -y
    bound = 5e-5 if ar.name == "float" else 7e-5
    assert worst < bound


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_tanh_table_is_monotonic(ar):
    ys = [f(ar, tanh_approx(ar, ar.num(i * 0.01))) for i in range(0, 700)]
    assert all(b >= a for a, b in zip(ys, ys[1:]))


@pytest.mark.parametrize("old, cand, saturated, expected", [
    (1.0, 1.5, True, 1.0),    # growing while saturated: refused
    (1.0, 0.5, True, 0.5),    # shrinking while saturated: allowed
    (-1.0, -1.5, True, -1.0),
    (1.0, 1.5, False, 1.5),   # not saturated: free
])
def test_only_shrink_lets_a_saturated_integrator_move_toward_zero_only(old, cand, saturated, expected):
    assert only_shrink(old, cand, saturated) == expected


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_dot_product_of_three_and_four_terms(ar):
    assert f(ar, dot(ar.vec([1, 2, 3]), ar.vec([0.5, -1, 2]))) == pytest.approx(4.5, abs=LSB)
    assert f(ar, dot(ar.vec([1, 2, 3, 4]), ar.vec([1, 1, 1, -1]))) == pytest.approx(2.0, abs=LSB)


def test_unknown_arith_is_refused_by_name():
    assert get_arith("float") is FLOAT and get_arith("fixed") is FIXED
    with pytest.raises(ValueError, match="'double'"):
        get_arith("double")
