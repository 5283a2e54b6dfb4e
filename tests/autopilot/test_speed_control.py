"""Speed PI with feedforward: the feedforward constant, the PI signs, saturation and anti-windup."""
import math

import pytest

from autopilot.arith import FIXED, FLOAT
from autopilot.params import ParamSet
from autopilot.speed_control import initial_speed_state, make_speed_params, speed_step

FF = 795.8
DT = 0.5


def params(ar=FLOAT, kp=200.0, ki=20.0, ff=FF, rpm_max=1500.0, i_limit=300.0):
    return make_speed_params(ar, kp, ki, ff, rpm_max, i_limit, DT)


def step(p, s, u_com, u):
    rpm, s, info = speed_step(p, s, p.ar.num(u_com), p.ar.num(u))
    return p.ar.to_float(rpm), s, info


def test_default_feedforward_is_the_propeller_speed_of_steady_surge():
    # thrust = drag at u = 0.012 n (n in rad/s): n = u / 0.012 rad/s = u / 0.012 * 60 / (2 pi) rpm
    assert ParamSet.default()["SPD_FF_RPM_MPS"] == pytest.approx(60.0 / (2.0 * math.pi * 0.012), abs=0.05)


@pytest.mark.parametrize("ar", [FLOAT, FIXED], ids=["float", "fixed"])
def test_on_speed_the_command_is_the_feedforward_alone(ar):
    p = params(ar)
    rpm, s, info = step(p, initial_speed_state(p), 1.5, 1.5)
    assert rpm == pytest.approx(FF * 1.5, abs=0.01) and not info.saturated


@pytest.mark.parametrize("u, direction", [(1.2, 1), (1.8, -1)])
def test_slow_gives_more_rpm_fast_gives_less(u, direction):
    p = params()
    rpm, _, _ = step(p, initial_speed_state(p), 1.5, u)
    assert math.copysign(1.0, rpm - FF * 1.5) == direction
    assert rpm == pytest.approx(FF * 1.5 + 200.0 * (1.5 - u) + 20.0 * (1.5 - u) * DT)


def test_integral_removes_a_steady_error():
    p = params()
    s = initial_speed_state(p)
    rpms = []
    for _ in range(10):
        rpm, s, _ = step(p, s, 1.5, 1.4)
        rpms.append(rpm)
    assert all(b > a for a, b in zip(rpms, rpms[1:]))


@pytest.mark.parametrize("u_com, u", [(2.5, 0.0), (-2.5, 0.0)])
def test_output_is_saturated_at_rpm_max(u_com, u):
    p = params()
    rpm, _, info = step(p, initial_speed_state(p), u_com, u)
    assert abs(rpm) == 1500.0 and info.saturated


def test_integral_does_not_wind_up_while_saturated():
    p = params()
    s = initial_speed_state(p)
    for _ in range(100):
        rpm, s, info = step(p, s, 1.8, 0.5)    # 1432 ff + 260 P: saturated from the first frame
        assert info.saturated
    assert s.integ_m == 0.0
    rpm, s, info = step(p, s, 1.8, 1.8)       # back on speed: no stored windup to unwind
    assert rpm == pytest.approx(FF * 1.8)


def test_integral_term_is_clamped():
    p = params(rpm_max=3000.0, i_limit=100.0)
    s = initial_speed_state(p)
    for _ in range(200):
        _, s, info = step(p, s, 1.5, 1.0)
    assert info.i_term_rpm == pytest.approx(100.0)
