"""Leg geometry: course, path angle, and the signs of d1 (right +), d2 (above +) and along-track."""
import math

import pytest

from autopilot.arith import FIXED, FLOAT
from autopilot.track_geometry import hold_leg_geometry, leg_geometry, track_errors

A, B, C, D = (0.0, 0.0, 5.0), (300.0, 0.0, 30.0), (300.0, 300.0, 40.0), (600.0, 300.0, 40.0)


def errors(ar, a, b, point):
    leg = leg_geometry(ar, a, b)
    e = track_errors(leg, *(ar.num(v) for v in point))
    return ar.to_float(e.d1_m), ar.to_float(e.d2_m), ar.to_float(e.along_m)


@pytest.mark.parametrize("a, b, psi0_deg, theta0_deg", [
    (A, B, 0.0, -math.degrees(math.atan2(25.0, 300.0))),   # AB descends about 4.76 deg
    (B, C, 90.0, -math.degrees(math.atan2(10.0, 300.0))),
    (C, D, 0.0, 0.0),
    ((0, 0, 10), (-100, -100, 0), -135.0, math.degrees(math.atan2(10.0, math.hypot(100, 100)))),  # climbing
    ((0, 0, 0), (-100, 0, 0), 180.0, 0.0),
])
def test_course_and_path_angle(a, b, psi0_deg, theta0_deg):
    leg = leg_geometry(FLOAT, a, b)
    assert math.degrees(leg.psi0_rad) == pytest.approx(psi0_deg)
    assert math.degrees(leg.theta0_rad) == pytest.approx(theta0_deg)


def test_reference_first_leg_descends_about_4_8_degrees():
    assert math.degrees(leg_geometry(FLOAT, A, B).theta0_rad) == pytest.approx(-4.76, abs=0.01)


@pytest.mark.parametrize("ar", [FLOAT, FIXED], ids=["float", "fixed"])
@pytest.mark.parametrize("a, b, point, d1, d2, along", [
    (A, B, (0.0, 30.0, 5.0), 30.0, 0.0, 0.0),            # east of a northbound leg: right, d1 > 0
    (A, B, (0.0, -30.0, 5.0), -30.0, 0.0, 0.0),          # west: left
    (C, D, (400.0, 300.0, 30.0), 0.0, 10.0, 100.0),      # 10 m shallower than a level leg: above, d2 > 0
    (C, D, (400.0, 300.0, 45.0), 0.0, -5.0, 100.0),      # deeper: below
    (B, C, (280.0, 100.0, 40.0), 20.0, None, None),      # south of an eastbound leg: right
    (B, C, (320.0, 100.0, 40.0), -20.0, None, None),
])
def test_cross_track_right_positive_and_vertical_above_positive(ar, a, b, point, d1, d2, along):
    got_d1, got_d2, got_along = errors(ar, a, b, point)
    tol = 1e-9 if ar is FLOAT else 5e-3
    assert got_d1 == pytest.approx(d1, abs=tol)
    if d2 is not None:
        assert got_d2 == pytest.approx(d2, abs=tol)
        assert got_along == pytest.approx(along, abs=tol)


def test_vertical_error_is_measured_normal_to_a_sloping_leg():
    leg = leg_geometry(FLOAT, A, B)
    theta = math.atan2(25.0, 300.0)
    # 4 m straight above A: the distance to the leg in its vertical plane is 4 cos(theta0)
    e = track_errors(leg, 0.0, 0.0, 1.0)
    assert e.d2_m == pytest.approx(4.0 * math.cos(theta))
    # a point on the leg has no error, whatever the horizontal offset does to d1
    mid = track_errors(leg, 150.0, 7.0, 17.5)
    assert mid.d2_m == pytest.approx(0.0, abs=1e-12) and mid.d1_m == pytest.approx(7.0)


def test_along_track_reaches_the_leg_length_at_b():
    leg = leg_geometry(FLOAT, A, B)
    assert track_errors(leg, *B).along_m == pytest.approx(leg.length_m)
    assert leg.length_m == pytest.approx(math.sqrt(300.0 ** 2 + 25.0 ** 2))


@pytest.mark.parametrize("a, b", [(A, B), (B, C), ((5, -3, 20), (-40, 70, 2))])
def test_unit_vectors_are_orthonormal(a, b):
    g = leg_geometry(FLOAT, a, b)
    t = (g.t_n, g.t_e, g.t_d)
    right = (g.right_n, g.right_e, 0.0)
    up = (g.up_n, g.up_e, g.up_d)
    dot = lambda u, v: sum(x * y for x, y in zip(u, v))
    for u in (t, right, up):
        assert dot(u, u) == pytest.approx(1.0)
    assert dot(t, right) == pytest.approx(0.0, abs=1e-12)
    assert dot(t, up) == pytest.approx(0.0, abs=1e-12)
    assert dot(right, up) == pytest.approx(0.0, abs=1e-12)
    assert g.up_d < 0.0  # "up" points to smaller depth


def test_hold_leg_continues_the_final_course_at_the_final_depth():
    hold = hold_leg_geometry(FLOAT, B, C)
    assert (hold.a_n, hold.a_e, hold.a_d) == C
    assert hold.psi0_rad == pytest.approx(math.pi / 2)
    assert hold.theta0_rad == 0.0 and hold.b_d == C[2]


def test_leg_without_horizontal_extent_is_refused():
    with pytest.raises(ValueError, match="course undefined"):
        leg_geometry(FLOAT, (0, 0, 5), (0, 0, 50))
