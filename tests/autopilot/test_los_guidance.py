"""The LOS heading law (ILOS / ALOS about the course over the ground): tables of input -> expected output,
and the same law in Q16.16 within a few LSB-derived millirad of the float law."""
import math

import pytest

from autopilot.arith import get_arith
from autopilot.los_guidance import (LOS_ALOS, LOS_ILOS, approach_speed, atan_unit, initial_los_state, los_step,
                                    make_approach_params, make_los_params, make_rate_params)


def params(arith="float", variant=LOS_ILOS, lookahead=20.0, chi_deg=45.0, ki=0.0, imax=20.0, crab=True):
    return make_los_params(get_arith(arith), variant, lookahead, chi_deg, ki, imax, 0.5, crab)


def step(p, d1, c_along=0.0, c_right=0.0, u=1.5, state=None):
    ar = p.ar
    s = initial_los_state(p) if state is None else state
    corr, s, info = los_step(p, s, ar.num(d1), ar.num(c_along), ar.num(c_right), ar.num(u), ar.num(1.0 / u))
    return ar.to_float(corr), s, info


@pytest.mark.parametrize("d1, expected_deg", [
    (0.0, 0.0), (20.0, 45.0), (-20.0, -45.0), (10.0, math.degrees(math.atan(0.5))), (200.0, 45.0), (-1e3, -45.0)])
def test_still_water_closing_course_is_atan_of_error_over_lookahead_bounded_at_chi_max(d1, expected_deg):
    corr, _, info = step(params(), d1)
    assert math.degrees(corr) == pytest.approx(expected_deg, abs=1e-3)
    assert info.saturated == (abs(d1) >= 20.0)


def test_a_smaller_chi_max_bounds_the_closing_course():
    corr, _, _ = step(params(chi_deg=30.0), 100.0)
    assert math.degrees(corr) == pytest.approx(30.0, abs=1e-3)


@pytest.mark.parametrize("c_right", [0.3, 0.77, -0.5])
def test_on_the_track_the_heading_holds_the_crab_that_cancels_the_current_across(c_right):
    corr, _, info = step(params(), 0.0, c_along=0.2, c_right=c_right)
    # psi_com = psi0 - corr: heading offset = asin(-c_right / U)
    assert -corr == pytest.approx(math.asin(max(-0.7, min(0.7, -c_right / 1.5))), abs=1e-3)
    assert info.chi_rad == 0.0


def test_closing_the_crab_is_computed_for_the_commanded_course_not_the_track():
    # 1.03 m/s across the track pushing right, vehicle 40 m right: course 45 deg left of the track
    c_right, u = 1.03, 1.5
    corr, _, info = step(params(), 40.0, c_along=0.0, c_right=c_right, u=u)
    chi = math.radians(45.0)
    across_course = math.cos(chi) * c_right          # current on the commanded course's right normal
    crab = math.asin(-across_course / u)
    assert info.crab_rad == pytest.approx(crab, abs=1e-3)
    assert corr == pytest.approx(chi - crab, abs=1e-3)
    # the ground velocity then points along the commanded course, with progress along the track
    heading_off = -corr
    v_along = u * math.cos(heading_off)
    v_right = u * math.sin(heading_off) + c_right
    assert math.atan2(-v_right, v_along) == pytest.approx(chi, abs=2e-3) and v_along > 0.3


def test_without_the_observer_there_is_no_crab_term():
    corr, _, info = step(params(crab=False), 0.0, c_right=0.7)
    assert corr == 0.0 and info.crab_rad == 0.0


def test_ilos_integral_grows_with_a_steady_error_and_shifts_the_aim():
    p = params(ki=0.5)
    s = None
    for _ in range(100):
        corr, s, _ = step(p, 2.0, state=s)
    assert s.integ > 0.0
    assert corr > math.atan(2.0 / 20.0)           # the integral adds to the closing angle


def test_ilos_integral_is_bounded():
    p = params(ki=1.0, imax=5.0)
    s = None
    for _ in range(2000):
        _, s, _ = step(p, 50.0, state=s)
    assert s.integ == pytest.approx(5.0)


def test_alos_adapts_its_crab_estimate_toward_the_error_and_stays_bounded():
    p = params(variant=LOS_ALOS, ki=0.01, imax=10.0)
    s = None
    for _ in range(40):
        _, s, _ = step(p, 3.0, state=s)
    assert 0.0 < s.integ <= math.radians(10.0) + 1e-12
    for _ in range(5000):
        _, s, _ = step(p, 30.0, state=s)
    assert s.integ == pytest.approx(math.radians(10.0))


@pytest.mark.parametrize("x", [-1.0, -0.7, -0.3, 0.0, 0.2, 0.55, 0.9, 1.0])
def test_atan_polynomial_is_within_2e5_rad_on_the_unit_interval(x):
    assert atan_unit(params(), x) == pytest.approx(math.atan(x), abs=2e-5)


def test_refuses_a_bad_configuration():
    with pytest.raises(ValueError, match="LOS"):
        params(variant=7)
    with pytest.raises(ValueError, match="LOS"):
        params(chi_deg=60.0)
    with pytest.raises(ValueError, match="LOS"):
        params(lookahead=0.0)


@pytest.mark.parametrize("variant", [LOS_ILOS, LOS_ALOS])
@pytest.mark.parametrize("d1, c_along, c_right", [(0.0, 0.0, 0.0), (3.5, 0.2, -0.4), (-25.0, -0.7, 0.7),
                                                   (12.0, 0.5, 1.0), (-0.4, 0.0, 0.1)])
def test_fixed_point_law_follows_the_float_law(variant, d1, c_along, c_right):
    pf, pq = params("float", variant, ki=0.1), params("fixed", variant, ki=0.1)
    sf = sq = None
    for _ in range(20):
        cf, sf, _ = step(pf, d1, c_along, c_right, state=sf)
        cq, sq, _ = step(pq, d1, c_along, c_right, state=sq)
        # polynomial evaluation and a few truncated products in Q16.16: well under a milliradian
        assert cq == pytest.approx(cf, abs=1e-3)


# ---- the closing-rate law (GUID_LAW 3) ---------------------------------------------------------------------
def rate(arith="float", t_s=10.0, lim_deg=45.0, v_min=0.2, crab=True):
    return make_rate_params(get_arith(arith), t_s, lim_deg, v_min, 0.5, crab)


def heading_offset(p, d1, c_along=0.0, c_right=0.0, u=1.5):
    """The commanded heading minus the track's course (rad), and the law's info."""
    corr, _, info = step(p, d1, c_along, c_right, u)
    return -corr, info


@pytest.mark.parametrize("d1, expected_deg", [
    (0.0, 0.0), (3.0, math.degrees(3.0 / 15.0)), (-6.0, -math.degrees(6.0 / 15.0)), (30.0, 45.0), (-500.0, -45.0)])
def test_rate_law_in_still_water_turns_d1_over_t_u_toward_the_track_bounded_at_the_limit(d1, expected_deg):
    off, info = heading_offset(rate(), d1)
    assert math.degrees(-off) == pytest.approx(expected_deg, abs=1e-3)
    assert info.saturated == (abs(d1) > 15.0 * math.radians(45.0))


@pytest.mark.parametrize("c_right", [1.03, -0.77, 0.3])
@pytest.mark.parametrize("c_along", [0.0, -0.7, 0.9])
def test_rate_law_closes_at_d1_over_t_whatever_the_current(c_right, c_along):
    # near the track the rate across it is -d1 / T: psi' = d1 / (T U cos(crab)); the rate is off by the
    # linearisation (1.3 % here) and asin's series (7e-4 rad at 0.7, 0.8 mm/s across)
    u, d1 = 1.5, 0.3
    off, info = heading_offset(rate(), d1, c_along, c_right, u)
    crab = math.asin(-c_right / u)
    assert info.crab_rad == pytest.approx(crab, abs=1e-3)
    assert info.chi_rad == pytest.approx(d1 / (10.0 * u * math.cos(crab)), rel=0.01)
    d1_dot = u * math.sin(off) + c_right
    assert d1_dot == pytest.approx(-d1 / 10.0, abs=0.0015)


def test_rate_law_on_the_track_holds_the_crab():
    off, info = heading_offset(rate(), 0.0, 0.4, 0.77)
    assert off == pytest.approx(math.asin(-0.77 / 1.5), abs=1e-3) and info.chi_rad == 0.0


@pytest.mark.parametrize("c_along, c_right, v_min", [(0.0, 1.03, 0.2), (-0.73, 0.73, 0.0), (-0.73, 0.73, 0.2),
                                                     (0.73, 0.73, 0.2)])
def test_rate_law_far_off_keeps_the_progress_floor_along_the_track(c_along, c_right, v_min):
    # 40 m right of the track, the current setting it further right: up to 90 deg beyond the crab allowed
    u = 1.5
    off, info = heading_offset(rate(lim_deg=90.0, v_min=v_min), 40.0, c_along, c_right, u)
    progress = u * math.cos(off) + c_along
    closing = -(u * math.sin(off) + c_right)
    assert progress >= v_min - 0.01 and closing > 0.4
    if c_along <= 0.0:
        assert progress == pytest.approx(v_min, abs=0.01)       # the floor is what bounds it
    else:
        assert math.degrees(abs(off)) == pytest.approx(90.0, abs=0.01)   # square to the track, still progressing


def test_rate_law_in_a_head_current_beyond_the_series_range_turns_at_most_45_6_deg():
    # (v_min - c.t) / U = 0.82 > 0.7: the angle that keeps v_min is asin's clamp, acos(0.7) = 45.6 deg
    off, _ = heading_offset(rate(lim_deg=90.0), 40.0, -1.03, 0.0)
    assert math.degrees(-off) == pytest.approx(math.degrees(math.acos(0.7)), abs=0.05)


def test_rate_law_without_the_observer_uses_no_current():
    off, info = heading_offset(rate(crab=False), 1.5, -0.9, 0.9)
    assert info.crab_rad == 0.0 and -off == pytest.approx(1.5 / 15.0, abs=1e-6)


def test_rate_law_at_a_speed_without_a_crab_still_steers():
    p = rate()
    ar = p.ar
    corr, _, _ = los_step(p, initial_los_state(p), ar.num(1.0), ar.zero, ar.zero, ar.num(0.1), ar.zero)
    assert corr == pytest.approx(1.0 / (10.0 * 0.2))


def test_rate_law_refuses_a_bad_configuration():
    for bad in (dict(t_s=0.0), dict(lim_deg=0.0), dict(lim_deg=95.0), dict(v_min=math.nan)):
        with pytest.raises(ValueError, match="closing-rate"):
            rate(**bad)


@pytest.mark.parametrize("lim_deg, v_min", [(45.0, 0.2), (90.0, 0.0)])
@pytest.mark.parametrize("d1, c_along, c_right", [(0.0, 0.0, 0.0), (3.5, 0.2, -0.4), (-25.0, -0.7, 0.7),
                                                   (12.0, 0.5, 1.0), (-0.4, 0.0, 0.1), (60.0, -1.03, 0.0),
                                                   (-40.0, 0.0, -1.03)])
def test_fixed_point_rate_law_follows_the_float_law(lim_deg, v_min, d1, c_along, c_right):
    cf, _, _ = step(rate("float", lim_deg=lim_deg, v_min=v_min), d1, c_along, c_right)
    cq, _, _ = step(rate("fixed", lim_deg=lim_deg, v_min=v_min), d1, c_along, c_right)
    assert cq == pytest.approx(cf, abs=1e-3)


def approach(arith="float", u_app=1.8, d_full=10.0):
    return make_approach_params(get_arith(arith), u_app, d_full)


@pytest.mark.parametrize("d1, u_leg, expected", [
    (0.0, 1.5, 1.5), (5.0, 1.5, 1.5), (-5.0, 1.5, 1.5),       # within D/2: the leg's speed
    (7.5, 1.5, 1.65), (-7.5, 1.5, 1.65),                       # halfway between D/2 and D
    (10.0, 1.5, 1.8), (-40.0, 1.5, 1.8), (300.0, 1.0, 1.8),     # from D on: the approach speed
    (30.0, 1.8, 1.8), (30.0, 2.0, 2.0)])                        # never below the leg's speed
def test_approach_speed_rises_from_the_leg_speed_at_half_d_to_the_approach_speed_at_d(d1, u_leg, expected):
    p = approach()
    assert p.ar.to_float(approach_speed(p, p.ar.num(d1), p.ar.num(u_leg))) == pytest.approx(expected, abs=1e-9)


def test_approach_speed_zero_is_off_and_a_bad_distance_is_refused():
    assert approach(u_app=0.0) is None
    with pytest.raises(ValueError):
        approach(d_full=0.0)


@pytest.mark.parametrize("d1, u_leg", [(0.0, 1.5), (6.3, 1.5), (-8.9, 1.0), (12.0, 1.0), (-100.0, 1.5), (7.0, 1.8)])
def test_fixed_point_approach_speed_follows_the_float_law(d1, u_leg):
    pf, pq = approach("float"), approach("fixed")
    vf = approach_speed(pf, pf.ar.num(d1), pf.ar.num(u_leg))
    vq = approach_speed(pq, pq.ar.num(d1), pq.ar.num(u_leg))
    assert pq.ar.to_float(vq) == pytest.approx(pf.ar.to_float(vf), abs=1e-3)
