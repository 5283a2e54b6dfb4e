"""Sliding-mode heading and pitch: the paper's equations, the signs on this vehicle, limits, theta_I."""
import math

import pytest

from autopilot.arith import FIXED, FLOAT
from autopilot.gains import load_gains
from autopilot.smc import (FUNC_SAT, FUNC_SIGN, FUNC_TANH, PitchSmcState, initial_pitch_state, make_smc_params,
                           smc_heading_step, smc_pitch_step)

PAPER = load_gains("paper_bian_wang")
LIM = math.radians(20.0)
DT = 0.5


def heading_params(func=FUNC_SIGN, ar=FLOAT, phi=None, lim=LIM):
    g = PAPER.heading
    return make_smc_params(ar, g.h, g.k, g.hb_inv, g.eta, phi or g.boundary_layer, func, lim, DT)


def pitch_params(func=FUNC_SIGN, ar=FLOAT, ti_max=1.0, lim=LIM):
    g = PAPER.pitch
    return make_smc_params(ar, g.h, g.k, g.hb_inv, g.eta, g.boundary_layer, func, lim, DT, ti_max_rad_s=ti_max)


def rudder(p, psi, psi_com, v=0.0, r=0.0):
    n = p.ar.num
    delta, info = smc_heading_step(p, n(psi), n(psi_com), n(v), n(r))
    return p.ar.to_float(delta), info


def test_heading_right_of_the_command_gives_positive_rudder_which_turns_this_vehicle_left():
    # vehicle right of track: psi' > 0, psi_com = psi0 - psi' < psi0 = psi
    delta, info = rudder(heading_params(), psi=0.0, psi_com=-0.3)
    assert info.sigma > 0.0
    assert delta == pytest.approx(LIM) and info.saturated   # 4.22 * 0.48 = 2.03 rad, held at +20 deg


def test_heading_left_of_the_command_gives_negative_rudder():
    delta, info = rudder(heading_params(), psi=0.0, psi_com=0.3)
    assert info.sigma < 0.0 and delta == pytest.approx(-LIM)


def test_nose_above_the_command_gives_positive_stern_plane_which_pitches_this_vehicle_down():
    p = pitch_params()
    n = FLOAT.num
    # vehicle above the path: theta' > 0, theta_com = theta0 - theta' < theta = 0
    delta, s, info = smc_pitch_step(p, initial_pitch_state(p), n(0.0), n(-0.2), n(0.0), n(0.0))
    assert info.sigma > 0.0 and delta == pytest.approx(LIM)


@pytest.mark.parametrize("psi_deg, com_deg, err_deg", [
    (179.0, -179.0, -2.0),     # across +-180: 2 deg to the left, not 358 to the right
    (-179.0, 179.0, 2.0),
    (10.0, -10.0, 20.0),
    (-170.0, 170.0, 20.0),
    (180.0, -180.0, 0.0),
])
@pytest.mark.parametrize("ar", [FLOAT, FIXED], ids=["float", "fixed"])
def test_heading_error_wraps_across_180(ar, psi_deg, com_deg, err_deg):
    p = heading_params(FUNC_SAT, ar)
    _, info = rudder(p, math.radians(psi_deg), math.radians(com_deg))
    assert ar.to_float(info.sigma) == pytest.approx(0.5847 * math.radians(err_deg), abs=2e-4)


@pytest.mark.parametrize("psi, com, v, r", [
    (0.02, 0.0, 0.01, 0.005), (-0.05, 0.01, -0.02, 0.01), (0.1, 0.12, 0.0, -0.02), (0.0, 0.0, 0.05, -0.03),
])
def test_heading_law_is_the_papers_equations_9_and_10(psi, com, v, r):
    sigma = 0.5847 * (psi - com) + 0.0297 * v + r
    expected_sign = -0.312 * v - 0.781 * r + 4.22 * 0.48 * math.copysign(1.0, sigma)
    expected_sat = -0.312 * v - 0.781 * r + 4.22 * 0.48 * max(-1.0, min(1.0, sigma / 0.1))
    expected_tanh = -0.312 * v - 0.781 * r + 4.22 * 0.48 * math.tanh(sigma / 0.1)
    big = math.radians(1000.0)  # no plane limit: compare the raw law
    for func, expected, tol in ((FUNC_SIGN, expected_sign, 1e-12), (FUNC_SAT, expected_sat, 1e-12),
                                (FUNC_TANH, expected_tanh, 1e-4)):
        delta, info = rudder(heading_params(func, lim=big), psi, com, v, r)
        assert info.sigma == pytest.approx(sigma)
        assert delta == pytest.approx(expected, abs=tol)


@pytest.mark.parametrize("ti, err, w, q", [(0.1, 0.02, 0.01, 0.001), (-0.3, -0.01, -0.02, 0.002),
                                          (0.0, 0.0, 0.0, -0.001)])
def test_pitch_law_is_the_papers_equations_14_and_15(ti, err, w, q):
    sigma = 0.0898 * ti + 0.557 * err - 0.0145 * w + q
    expected = 1.09 * err + 1.51 * w - 32.37 * q + 46.4 * 0.15 * max(-1.0, min(1.0, sigma / 0.1))
    p = pitch_params(FUNC_SAT, lim=math.radians(1000.0))
    n = FLOAT.num
    delta, _, info = smc_pitch_step(p, PitchSmcState(ti), n(err), n(0.0), n(w), n(q))
    assert info.sigma == pytest.approx(sigma)
    assert delta == pytest.approx(expected)


def test_boundary_layer_makes_the_switching_term_linear_near_the_surface():
    p = heading_params(FUNC_SAT, phi=0.1)
    small = 0.01 / 0.5847                         # sigma = 0.01 = phi / 10
    d_sat, _ = rudder(p, small, 0.0)
    d_sign, _ = rudder(heading_params(FUNC_SIGN), small, 0.0)
    assert d_sat == pytest.approx(4.22 * 0.48 * 0.1)
    assert d_sign == pytest.approx(LIM)          # sign() is bang-bang however small sigma is


@pytest.mark.parametrize("func", [FUNC_SIGN, FUNC_SAT, FUNC_TANH])
def test_outputs_are_saturated_at_the_plane_limits(func):
    for psi_com in (-3.0, 3.0):
        delta, info = rudder(heading_params(func), 0.0, psi_com, v=0.5, r=0.3)
        assert abs(delta) <= LIM + 1e-12
    p = pitch_params(func)
    n = FLOAT.num
    delta, _, info = smc_pitch_step(p, initial_pitch_state(p), n(0.0), n(0.0), n(0.0), n(0.05))
    assert abs(delta) == pytest.approx(LIM) and info.saturated   # -32.37 q saturates at q = 0.05 rad/s


def test_sign_of_zero_sigma_gives_no_switching_term():
    delta, info = rudder(heading_params(FUNC_SIGN), 0.0, 0.0)
    assert info.sigma == 0.0 and delta == 0.0


def test_theta_i_integrates_the_pitch_error():
    p = pitch_params(FUNC_SAT, lim=math.radians(1000.0))
    n = FLOAT.num
    s = initial_pitch_state(p)
    for _ in range(4):
        _, s, _ = smc_pitch_step(p, s, n(0.01), n(0.0), n(0.0), n(0.0))
    assert s.theta_i_rad_s == pytest.approx(4 * 0.01 * DT)


def test_theta_i_is_clamped():
    p = pitch_params(FUNC_SAT, ti_max=0.05, lim=math.radians(1000.0))
    n = FLOAT.num
    s = initial_pitch_state(p)
    for _ in range(50):
        _, s, _ = smc_pitch_step(p, s, n(0.02), n(0.0), n(0.0), n(0.0))
    assert s.theta_i_rad_s == pytest.approx(0.05)


def test_theta_i_does_not_wind_up_while_the_planes_are_saturated_but_may_shrink():
    p = pitch_params(FUNC_SIGN)
    n = FLOAT.num
    s = PitchSmcState(0.2)
    _, s1, info = smc_pitch_step(p, s, n(0.3), n(0.0), n(0.0), n(0.0))    # saturated, error would grow it
    assert info.saturated and s1.theta_i_rad_s == 0.2
    _, s2, info = smc_pitch_step(p, s, n(-0.3), n(0.0), n(0.0), n(0.0))   # saturated, error shrinks it
    assert info.saturated and s2.theta_i_rad_s == pytest.approx(0.2 - 0.3 * DT)


def test_mismatched_gain_vectors_are_refused():
    with pytest.raises(ValueError, match="3 terms but k has 4"):
        make_smc_params(FLOAT, (1, 2, 3), (1, 2, 3, 4), -1.0, 0.1, 0.1, FUNC_SAT, LIM, DT)
