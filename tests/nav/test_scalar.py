"""The navigation filter's division-free reciprocal and time conversion."""
import pytest

from autopilot.arith import FIXED, FLOAT
from autopilot.nav.scalar import band, make_ratio_table, ratio, reciprocal, seconds


@pytest.mark.parametrize("d", [0.004, 0.3, 0.5, 0.99, 1.0, 1.5, 2.0, 30.0, 1000.0, 30000.0])
def test_ratio_matches_division_in_float(d):
    t = make_ratio_table(FLOAT)
    assert ratio(t, 3.0, d) == pytest.approx(3.0 / d, rel=1e-9)


@pytest.mark.parametrize("n, d", [(0.5, 1.5), (4.0, 8.0), (20.0, 24.0), (0.01, 0.05), (9000.0, 10004.0)])
def test_ratio_of_a_gain_in_q16_is_within_a_few_lsb(n, d):
    t = make_ratio_table(FIXED)
    got = FIXED.to_float(ratio(t, FIXED.num(n), FIXED.num(d)))
    assert got == pytest.approx(n / d, abs=2e-4)


def test_seconds_from_microseconds_both_ariths():
    assert seconds(FLOAT, 200_000) == pytest.approx(0.2)
    assert FIXED.to_float(seconds(FIXED, 200_000)) == pytest.approx(0.2, abs=2e-5)
    assert FIXED.to_float(seconds(FIXED, -50_000)) == pytest.approx(-0.05, abs=2e-5)


def _linear_band(t, d):
    """The band as a plain search would find it: the first bound above d, else the last band."""
    for i, b in enumerate(t.bounds):
        if d < b:
            return i
    return len(t.bounds) - 1


EDGE_D = [1e-5, 2.0 ** -8, 0.003, 0.5, 0.999, 1.0, 1.0001, 1.5, 1.99998, 2.0, 2.5, 64.0, 100.0, 4095.0,
          2.0 ** 15, 32767.0]


@pytest.mark.parametrize("ar", [FLOAT, FIXED], ids=["float", "fixed"])
def test_band_bisection_finds_the_band_a_linear_search_finds(ar):
    t = make_ratio_table(ar)
    for d in EDGE_D:
        assert band(t, ar.num(d)) == _linear_band(t, ar.num(d)), d


@pytest.mark.parametrize("ar", [FLOAT, FIXED], ids=["float", "fixed"])
def test_reciprocal_is_ratio_of_one_to_the_last_bit(ar):
    t = make_ratio_table(ar)
    for d in EDGE_D:
        got, want = reciprocal(t, ar.num(d)), ratio(t, ar.one, ar.num(d))
        assert repr(got) == repr(want), d
