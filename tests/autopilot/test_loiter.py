"""The loiter law (autopilot/loiter.py): a table of positions, headings and currents -> the heading it commands,
the same law in float and Q16.16, and its configuration rules."""
import math

import pytest

from autopilot.arith import get_arith
from autopilot.loiter import (LOITER_RADIUS_FACTOR, inv_sqrt, loiter_radius_m, loiter_step, make_loiter_params,
                              make_mission_loiters)
from autopilot.mission import Mission, Waypoint
from autopilot.params import ParamSet

R = 40.0
U = 1.5
LIMIT = math.radians(45.0)


def law(arith="float", clockwise=True, lead_s=0.0, lookahead_m=10.0):
    return make_loiter_params(get_arith(arith), R, lookahead_m, 45.0, clockwise=clockwise, lead_s=lead_s)


def step(p, north, east, heading_deg, cn=0.0, ce=0.0, u=U):
    ar = p.ar
    num = ar.num
    psi_com, info = loiter_step(p, num(0.0), num(0.0), num(north), num(east), num(math.radians(heading_deg)),
                                num(cn), num(ce), num(u), num(1.0 / u))
    return ar.to_float(psi_com), info


def delta_deg(p, *args, **kw):
    psi_com, info = step(p, *args, **kw)
    return math.degrees(ar_float(p, info.delta_rad))


def ar_float(p, x):
    return p.ar.to_float(x)


@pytest.mark.parametrize("north, east, heading_deg, want_deg", [
    (R, 0.0, 90.0, 0.0),             # north of the centre, heading east: on the clockwise circle, on course
    (0.0, R, 180.0, 0.0),            # east, heading south
    (-R, 0.0, -90.0, 0.0),           # south, heading west
    (R + 10.0, 0.0, 90.0, 45.0 * 0.99987),   # 10 m outside = one look-ahead: turn toward the centre, atan(1)
    (R - 10.0, 0.0, 90.0, -45.0 * 0.99987),  # 10 m inside: turn out
    (R + 2.0, 0.0, 90.0, math.degrees(math.atan(0.2))),   # small error: atan(e / Delta)
    (R, 0.0, 70.0, 20.0),            # on the circle, 20 deg left of the tangent: turn right by 20
    (R, 0.0, -90.0, 45.0),           # heading straight against the tangent: the limit, clockwise
    (0.5, 0.0, 10.0, 45.0),          # at the centre: no radial direction, turn at the limit
])
def test_clockwise_table(north, east, heading_deg, want_deg):
    assert delta_deg(law(), north, east, heading_deg) == pytest.approx(want_deg, abs=0.02)


@pytest.mark.parametrize("north, east, heading_deg, want_deg", [
    (R, 0.0, -90.0, 0.0),            # counter-clockwise: north of the centre heading west
    (R + 10.0, 0.0, -90.0, -45.0 * 0.99987),
    (R, 0.0, 90.0, -45.0),
])
def test_counter_clockwise_mirrors_it(north, east, heading_deg, want_deg):
    assert delta_deg(law(clockwise=False), north, east, heading_deg) == pytest.approx(want_deg, abs=0.02)


def test_a_current_across_the_course_is_crabbed_into():
    p = law()
    # north of the centre the course is east and its right normal south: a current toward the south pushes the
    # vehicle right, so the heading turns left of the course by asin(0.5 / 1.5)
    psi_com, info = step(p, R, 0.0, 90.0, cn=-0.5)
    assert math.degrees(p.ar.to_float(info.crab_rad)) == pytest.approx(-math.degrees(math.asin(0.5 / U)), abs=0.05)
    assert math.degrees(psi_com) == pytest.approx(90.0 - math.degrees(math.asin(0.5 / U)), abs=0.05)


def test_the_lead_adds_the_turn_rate_a_steady_circle_needs():
    p = law(lead_s=1.4)
    assert delta_deg(p, R, 0.0, 90.0) == pytest.approx(math.degrees(1.4 * U / R), abs=0.01)
    assert delta_deg(p, R, 0.0, 90.0, ce=0.5) == pytest.approx(math.degrees(1.4 * (U + 0.5) / R), abs=0.01)


def test_far_from_the_circle_it_turns_at_the_limit_toward_it():
    p = law()
    assert delta_deg(p, 20 * R, 0.0, 0.0) == pytest.approx(45.0)          # heading away from the centre
    assert delta_deg(p, 20 * R, 0.0, 175.0) == pytest.approx(-45.0)       # heading for the centre, slightly right
    assert step(p, 20 * R, 0.0, 0.0)[1].saturated


@pytest.mark.parametrize("x", [1 / 256, 0.01, 0.3, 1.0, 1.7, 3.9, 4.0, 50.0, 255.0])
def test_inverse_square_root_from_the_buckets(x):
    for arith, tol in (("float", 1e-6), ("fixed", 3e-3)):
        p = law(arith)
        y = p.ar.to_float(inv_sqrt(p, p.ar.num(x)))
        assert y == pytest.approx(1.0 / math.sqrt(x), rel=tol), arith


@pytest.mark.parametrize("north, east, heading_deg, cn, ce", [
    (R, 0.0, 90.0, 0.0, 0.0), (R + 7.0, -3.0, 60.0, 0.3, -0.2), (-12.0, 30.0, -150.0, -0.5, 0.4),
    (5.0, -38.0, 10.0, 0.77, 0.0), (R - 15.0, 0.0, 100.0, 0.0, 0.51), (-60.0, -60.0, 135.0, 0.2, 0.2),
    (2.0, 1.0, 0.0, 0.0, 0.0), (900.0, 100.0, 30.0, 0.1, 0.1),
])
def test_the_same_law_runs_in_float_and_q16_16(north, east, heading_deg, cn, ce):
    f, fi = step(law("float", lead_s=1.4), north, east, heading_deg, cn, ce)
    q, qi = step(law("fixed", lead_s=1.4), north, east, heading_deg, cn, ce)
    assert q == pytest.approx(f, abs=2e-3)
    if math.hypot(north, east) < 16 * R:       # beyond, only the directions are used (the module docstring)
        assert qi.radial_error_m.to_float() == pytest.approx(fi.radial_error_m, abs=0.05)


def test_configuration_rules():
    assert loiter_radius_m(0.0, 16.8) == pytest.approx(LOITER_RADIUS_FACTOR * 16.8)
    assert loiter_radius_m(-30.0, 16.8) == 30.0
    for bad in (dict(radius_m=0.0), dict(lookahead_m=-1.0), dict(limit_deg=60.0), dict(lead_s=-1.0)):
        args = dict(radius_m=R, lookahead_m=10.0, limit_deg=45.0, lead_s=0.0) | bad
        with pytest.raises(ValueError, match="loiter"):
            make_loiter_params(get_arith("float"), args["radius_m"], args["lookahead_m"], args["limit_deg"],
                               lead_s=args["lead_s"])


def test_each_waypoint_gets_its_item_radius_else_the_parameter_else_the_automatic_one():
    wps = (Waypoint(0.0, 0.0, 5.0), Waypoint(100.0, 0.0, 5.0, loiter_s=60.0, loiter_radius_m=-25.0),
           Waypoint(100.0, 100.0, 5.0))
    laws, centres = make_mission_loiters(get_arith("float"), Mission(waypoints=wps), ParamSet.default())
    assert [p.radius_m for p in laws] == [pytest.approx(LOITER_RADIUS_FACTOR * 16.8), 25.0,
                                          pytest.approx(LOITER_RADIUS_FACTOR * 16.8)]
    assert [p.clockwise for p in laws] == [True, False, True] and centres[1] == (100.0, 0.0)
    laws, _ = make_mission_loiters(get_arith("float"), Mission(waypoints=wps),
                                   ParamSet.default().with_value("LOIT_RAD_M", 60.0))
    assert [p.radius_m for p in laws] == [60.0, 25.0, 60.0]


def test_a_loiter_tighter_than_the_turning_radius_is_warned():
    from autopilot.mission_checks import WARN, mission_findings
    wps = (Waypoint(0.0, 0.0, 5.0), Waypoint(100.0, 0.0, 5.0, loiter_s=60.0, loiter_radius_m=10.0),
           Waypoint(100.0, 100.0, 5.0))
    found = [f for f in mission_findings(Mission(waypoints=wps), ParamSet.default()) if "loiter radius" in f.text]
    assert [(f.severity, f.waypoint) for f in found] == [(WARN, 1)] and "10 m is tighter" in found[0].text
    end = ParamSet.default().with_values({"MIS_END_ACT": 2, "LOIT_RAD_M": -12.0})
    found = [f for f in mission_findings(Mission.from_points([w.as_tuple() for w in wps]), end)
             if "loiter radius" in f.text]
    assert [f.waypoint for f in found] == [2]
    assert not [f for f in mission_findings(Mission.from_points([w.as_tuple() for w in wps]), ParamSet.default())
                if "loiter radius" in f.text]
