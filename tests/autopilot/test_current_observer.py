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


def fly(ar, frames, heading_of_k, current_ne, u=1.5, v=0.0, noise_m=0.0, seed=0, pitch=0.0, w=0.0, tau_s=TAU_S,
        tau0_s=None):
    """Run the observer over `frames` frames of a vehicle at (u, v, w) through the water with heading
    heading_of_k(k) (rad) and a constant pitch, drifting with current_ne; returns (state, params)."""
    states = list(fly_states(ar, frames, heading_of_k, current_ne, u, v, noise_m, seed, pitch, w, tau_s, tau0_s))
    return states[-1]


def fly_states(ar, frames, heading_of_k, current_ne, u=1.5, v=0.0, noise_m=0.0, seed=0, pitch=0.0, w=0.0,
               tau_s=TAU_S, tau0_s=None):
    """As fly, yielding (state, params) after every frame (tau0_s: the fast start's first time constant)."""
    p = make_current_observer_params(ar, tau_s, DT_S, 1.5, True, tau0_s)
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


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
@pytest.mark.parametrize("frames, fast_at_least, slow_at_most", [(10, 0.90, 0.12), (20, 0.98, 0.30)])
def test_the_fast_start_finds_a_current_in_seconds_where_the_steady_gains_take_a_minute(ar, frames, fast_at_least,
                                                                                        slow_at_most):
    # 1 m/s across the heading from the first sample: 5 s and 10 s later, tau0 = 1 s against tau = 10 s alone
    fast, _ = fly(ar, frames + 1, lambda k: 0.3, (0.0, 1.0), tau_s=10.0, tau0_s=1.0)
    slow, _ = fly(ar, frames + 1, lambda k: 0.3, (0.0, 1.0), tau_s=10.0)
    assert estimate(ar, fast)[1] >= fast_at_least
    assert estimate(ar, slow)[1] <= slow_at_most


def test_the_fast_start_ends_in_the_steady_gains():
    p = make_current_observer_params(FLOAT, 10.0, DT_S, 1.5, True, 1.0)
    # tau_n = max(1, 0.3 n dt) < 10 s for n < 67: a table of 66 updates, then the steady gains
    assert len(p.start_gains) == 66
    assert p.start_gains[-1][1] > p.k_cur_per_s
    s, _ = fly(FLOAT, 100, lambda k: 0.0, (0.3, 0.0), tau_s=10.0, tau0_s=1.0)
    assert s.updates == 66
    assert make_current_observer_params(FLOAT, 10.0, DT_S, 1.5, True, 20.0).start_gains == ()


def test_the_fast_start_noise_is_close_to_a_least_squares_fit_of_the_same_samples():
    # 0.3 m position noise, still water: the spread of the estimate over 40 runs after 5 s and 10 s, against
    # the spread of the slope of a straight line fitted to the same position samples
    for frames in (10, 20):
        estimates, slopes = [], []
        for seed in range(40):
            s, _ = fly(FLOAT, frames + 1, lambda k: 0.0, (0.0, 0.0), noise_m=0.3, seed=seed, tau_s=10.0, tau0_s=1.0)
            estimates.append(estimate(FLOAT, s)[0])
            rng = np.random.default_rng(seed)      # the same north noise as fly_states drew (north, east alternate)
            north_noise = rng.normal(0, 0.3, size=2 * (frames + 1))[0::2]
            slopes.append(np.polyfit(np.arange(frames + 1) * DT_S, north_noise, 1)[0])
        assert np.std(estimates) < 1.5 * np.std(slopes)


@pytest.mark.parametrize("ar", BOTH, ids=lambda a: a.name)
def test_a_gap_during_the_fast_start_keeps_the_estimate_and_goes_to_the_steady_gains(ar):
    s, p = fly(ar, 6, lambda k: 0.0, (0.5, 0.0), tau_s=10.0, tau0_s=1.0)
    z = ar.num(0.0)
    s = current_observer_step(p, s, s.t_prev_us + 3_000_000, ar.num(50.0), z, z, z, z, ar.num(1.5), z, z)
    assert s.updates == len(p.start_gains)


def test_fixed_point_follows_the_float_estimate_through_the_fast_start():
    heading = lambda k: math.radians(40.0 + 20.0 * math.sin(k / 30.0))  # noqa: E731
    for frames in (4, 12, 80):
        sf, _ = fly(FLOAT, frames, heading, PAPER_CURRENT, tau_s=10.0, tau0_s=1.0)
        sq, _ = fly(FIXED, frames, heading, PAPER_CURRENT, tau_s=10.0, tau0_s=1.0)
        assert np.allclose(estimate(FLOAT, sf), estimate(FIXED, sq), atol=0.005)
