"""sin, cos and asin as polynomials (multiply, add, compare only): close to the library functions over
their whole domain in float and in Q16.16, with the symmetries the laws rely on."""
import math

import pytest

from autopilot.arith import ASIN_ARG_MAX, FIXED, FLOAT, asin_approx, sin_cos_approx

BOTH = [FLOAT, FIXED]
# worst errors measured over the grids below: float 3.6e-6 (sin) / 4.7e-7 (cos) / 7.3e-4 (asin at 0.7);
# Q16.16 4.0e-5 / 4.3e-5 / 7.6e-4. The bounds leave a factor of about 2.
SIN_COS_TOL = {"float": 1e-5, "fixed": 1e-4}
ASIN_TOL = 1.5e-3


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_sin_and_cos_are_close_to_the_library_over_minus_pi_to_pi(ar):
    worst_s = worst_c = 0.0
    for i in range(-3141, 3142, 3):
        q = ar.num(i / 1000.0)
        x = ar.to_float(q)
        s, c = sin_cos_approx(ar, q)
        worst_s = max(worst_s, abs(ar.to_float(s) - math.sin(x)))
        worst_c = max(worst_c, abs(ar.to_float(c) - math.cos(x)))
    assert worst_s < SIN_COS_TOL[ar.name] and worst_c < SIN_COS_TOL[ar.name]


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
@pytest.mark.parametrize("deg, sin_expected, cos_expected", [
    (0.0, 0.0, 1.0), (90.0, 1.0, 0.0), (-90.0, -1.0, 0.0), (180.0, 0.0, -1.0), (135.0, 0.7071068, -0.7071068),
    (-135.0, -0.7071068, -0.7071068), (30.0, 0.5, 0.8660254),
])
def test_the_quadrants_have_the_right_signs(ar, deg, sin_expected, cos_expected):
    s, c = sin_cos_approx(ar, ar.num(math.radians(deg)))
    assert ar.to_float(s) == pytest.approx(sin_expected, abs=SIN_COS_TOL[ar.name])
    assert ar.to_float(c) == pytest.approx(cos_expected, abs=SIN_COS_TOL[ar.name])


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_asin_is_close_inside_its_range_and_clamped_outside_it(ar):
    for i in range(-700, 701, 7):
        q = ar.num(i / 1000.0)
        angle, clamped = asin_approx(ar, q)
        assert not clamped
        assert abs(ar.to_float(angle) - math.asin(ar.to_float(q))) < ASIN_TOL
    for x in (0.71, 0.95, 5.0):
        high, clamped_high = asin_approx(ar, ar.num(x))
        low, clamped_low = asin_approx(ar, ar.num(-x))
        assert clamped_high and clamped_low
        assert ar.to_float(high) == pytest.approx(math.asin(ASIN_ARG_MAX), abs=ASIN_TOL)
        assert ar.to_float(low) == -ar.to_float(high)
