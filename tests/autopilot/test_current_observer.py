"""The ocean-current observer and the crab angle it gives a leg, on synthetic kinematics (position over the
ground = water velocity rotated by the heading + current), in float and in Q16.16."""
import math

import numpy as np
import pytest

from autopilot.arith import FIXED, FLOAT
from autopilot.current_observer import (CURRENT_ABS_MAX_M_S, crab_angle, current_observer_step,
                                        initial_current_observer_state, make_current_observer_params,
                                        water_velocity_ne)
from autopilot.track_geometry import leg_geometry

BOTH = [FLOAT, FIXED]
DT_S = 0.5
PERIOD_US = 500_000
TAU_S = 20.0
KNOT = 0.514444
PAPER_CURRENT = (0.7717 * math.cos(math.radians(20.0)), 0.7717 * math.sin(math.radians(20.0)))  # N, E m/s


def fly(ar, frames, heading_of_k, current_ne, u=1.5, v=0.0, noise_m=0.0, seed=0, pitch=0.0, w=0.0):
    """Run the observer over `frames` frames of a vehicle at (u, v, w) through the water with heading
    heading_of_k(k) (rad) and a constant pitch, drifting with current_ne; returns (state, params)."""
    states = list(fly_states(ar, frames, heading_of_k, current_ne, u, v, noise_m, seed, pitch, w))
    return states[-1]


def fly_states(ar, frames, heading_of_k, current_ne, u=1.5, v=0.0, noise_m=0.0, seed=0, pitch=0.0, w=0.0):
    """As fly, yielding (state, params) after every frame."""
    p = make_current_observer_params(ar, TAU_S, DT_S, 1.5, True)
    s = initial_current_observer_state(p)
    rng = np.random.default_rng(seed)
    north = east = 0.0
    prev_vw = None
    for k in range(frames):
        psi = heading_of_k(k)
        fwd = u * math.cos(pitch) + w * math.sin(pitch)        # level roll: the horizontal part of (u, w)
        vw = (fwd * math.cos(psi) - v * math.sin(psi), fwd * math.sin(psi) + v * math.cos(psi))
        if prev_vw is not None:
            north += ((prev_vw[0] + vw[0]) / 2 + current_ne[0]) * DT_S
            east += ((prev_vw[1] + vw[1]) / 2 + current_ne[1]) * DT_S
        prev_vw = vw
        measured = (north + rng.normal(0, noise_m), east + rng.normal(0, noise_m)) if noise_m else (north, east)
        s = current_observer_step(p, s, k * PERIOD_US, ar.num(measured[0]), ar.num(measured[1]), ar.num(0.0),
                                  ar.num(pitch), ar.num(math.remainder(psi, 2 * math.pi)), ar.num(u), ar.num(v),
                                  ar.num(w))
        yield s, p


def estimate(ar, s):
    return ar.to_float(s.cn_hat_m_s), ar.to_float(s.ce_hat_m_s)


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_a_steady_current_is_found_within_one_percent_after_eight_time_constants(ar):
    # double pole: 1 - (1 + t/tau) exp(-t/tau) of the step is left after t; 0.3 % at 8 tau
    s, _ = fly(ar, int(8 * TAU_S / DT_S), lambda k: math.radians(-10.0), PAPER_CURRENT)
    cn, ce = estimate(ar, s)
    assert cn == pytest.approx(PAPER_CURRENT[0], rel=0.01) and ce == pytest.approx(PAPER_CURRENT[1], rel=0.01)


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_the_estimate_follows_the_time_constant_not_faster(ar):
    # after one time constant of a double pole at 1/tau the step response is 1 - 2/e = 26 %
    s, _ = fly(ar, int(TAU_S / DT_S), lambda k: 0.0, (1.0, 0.0))
    assert 0.15 < estimate(ar, s)[0] < 0.4


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_turning_with_sideslip_in_still_water_gives_no_current(ar):
    # a 3.6 deg/s turn for 200 s, with a sideslip velocity: the water velocity alone explains the track
    s, _ = fly(ar, 400, lambda k: math.radians(3.6 * DT_S * k), (0.0, 0.0), v=-0.12)
    cn, ce = estimate(ar, s)
    assert math.hypot(cn, ce) < 0.01


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_a_pitched_vehicle_in_still_water_gives_no_current(ar):
    # diving at 10 deg with some heave: the horizontal speed is u cos(theta) + w sin(theta), not u
    s, _ = fly(ar, 400, lambda k: math.radians(30.0), (0.0, 0.0), pitch=math.radians(-10.0), w=0.05)
    assert math.hypot(*estimate(ar, s)) < 0.005


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_the_water_velocity_is_the_body_velocity_rotated_to_north_and_east(ar):
    phi, theta, psi, u, v, w = 0.3, -0.2, 2.5, 1.4, -0.2, 0.1
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi),
                              math.sin(psi))
    expected = (cp * ct * u + (cp * st * sf - sp * cf) * v + (cp * st * cf + sp * sf) * w,
                sp * ct * u + (sp * st * sf + cp * cf) * v + (sp * st * cf - cp * sf) * w)
    got = water_velocity_ne(ar, *(ar.num(x) for x in (phi, theta, psi, u, v, w)))
    assert [ar.to_float(x) for x in got] == pytest.approx(expected, abs=5e-4)


def test_position_noise_is_filtered_to_a_few_centimetres_per_second():
    # 0.2 m (1 sigma) on each position sample: after 8 tau, the estimate's worst error over 120 s more
    errors = [math.hypot(cn - PAPER_CURRENT[0], ce - PAPER_CURRENT[1])
              for k, (s, _) in enumerate(fly_states(FLOAT, 560, lambda k: 0.3, PAPER_CURRENT, noise_m=0.2, seed=4))
              if k >= 320 for cn, ce in [estimate(FLOAT, s)]]
    assert max(errors) < 0.02      # measured 0.004


def test_fixed_point_follows_the_float_estimate():
    heading = lambda k: math.radians(40.0 + 20.0 * math.sin(k / 30.0))  # noqa: E731
    sf, _ = fly(FLOAT, 300, heading, PAPER_CURRENT)
    sq, _ = fly(FIXED, 300, heading, PAPER_CURRENT)
    assert np.allclose(estimate(FLOAT, sf), estimate(FIXED, sq), atol=0.005)


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_a_gap_in_the_samples_restarts_the_position_estimate_and_keeps_the_current(ar):
    s, p = fly(ar, 300, lambda k: 0.0, PAPER_CURRENT)
    before = estimate(ar, s)
    # the next sample comes 3 s later and 40 m away (a failsafe gap): nothing of that jump is taken as current
    z = ar.num(0.0)
    s = current_observer_step(p, s, s.t_prev_us + 3_000_000, ar.num(500.0), ar.num(40.0), z, z, z,
                              ar.num(1.5), z, z)
    assert estimate(ar, s) == before
    assert ar.to_float(s.pn_hat_m) == 500.0 and ar.to_float(s.pe_hat_m) == 40.0


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_a_navigation_jump_cannot_drive_the_estimate_beyond_its_clamp(ar):
    p = make_current_observer_params(ar, 2.0, DT_S, 1.5, True)
    s = initial_current_observer_state(p)
    for k in range(200):
        z = ar.num(0.0)
        s = current_observer_step(p, s, k * PERIOD_US, ar.num(1000.0 * k), z, z, z, z, ar.num(1.5), z, z)
    assert estimate(ar, s)[0] == pytest.approx(CURRENT_ABS_MAX_M_S, abs=1e-4)


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
@pytest.mark.parametrize("leg_end, expected_deg", [
    ((300.0, 300.0, 40.0), 28.9),    # BC, course 090: the current sets the vehicle to the left -> crab right
    ((600.0, 0.0, 40.0), -10.1),     # course 000: set to the right -> crab left
    ((0.0, 0.0, 40.0), 10.1),        # course 180
])
def test_the_crab_angle_cancels_the_current_across_the_leg(ar, leg_end, expected_deg):
    leg = leg_geometry(ar, (300.0, 0.0, 30.0), leg_end)
    p = make_current_observer_params(ar, TAU_S, DT_S, 1.5, True)
    s = initial_current_observer_state(p)
    s = s.__class__(**{**s.__dict__, "cn_hat_m_s": ar.num(PAPER_CURRENT[0]), "ce_hat_m_s": ar.num(PAPER_CURRENT[1])})
    crab, clamped = crab_angle(p, s, leg.right_n, leg.right_e)
    assert not clamped
    assert math.degrees(ar.to_float(crab)) == pytest.approx(expected_deg, abs=0.1)
    off = make_current_observer_params(ar, TAU_S, DT_S, 1.5, False)
    assert ar.to_float(crab_angle(off, s, leg.right_n, leg.right_e)[0]) == 0.0
    stopped = make_current_observer_params(ar, TAU_S, DT_S, 0.0, True)
    assert ar.to_float(crab_angle(stopped, s, leg.right_n, leg.right_e)[0]) == 0.0
