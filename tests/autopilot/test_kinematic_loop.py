"""Guidance and sequencing flown around the reference mission by a KINEMATIC vehicle (not the plant).

The vehicle here turns and pitches toward the frame's psi_com / theta_com with a first-order lag
(tau = 3 s, standing in for the sliding-mode loops), moves at 1.5 m/s through the water and drifts with
the current; the SMC outputs are not used. This checks the guidance laws and the sequencer together:
every waypoint captured, the crab angles of the paper's Fig. 8 (from the integral with the paper's law,
GUID_CUR_FF = 0; from the current observer, the default), |psi'| <= 45 deg.
The closed loop with the real plant is the bench's job (auv-hil run).
"""
import dataclasses
import math

import pytest

from autopilot.frame import build_frame_config, frame_step, initial_frame_state
from autopilot.params import PAPER_LAW_PARAMS, ParamSet
from autopilot.reference import reference_mission, reference_nav

CURRENT_M_S = 0.7717                  # 1.5 kn toward 020 deg

TAU_S = 3.0
SUBSTEP_S = 0.1


def fly(current_m_s: float, arith: str = "float", params=None):
    cfg = build_frame_config(reference_mission(), params or ParamSet.default(), "paper_bian_wang", arith)
    state = initial_frame_state(cfg)
    n, e, d, psi, theta = 0.0, 30.0, 1.0, 0.0, 0.0
    cn, ce = current_m_s * math.cos(math.radians(20.0)), current_m_s * math.sin(math.radians(20.0))
    frames = []
    for k in range(1800):                                   # 900 s
        nav = dataclasses.replace(reference_nav(), t_us=k * cfg.frame_period_us, north_m=n, east_m=e, depth_m=d,
                                  heading_rad=psi, pitch_rad=theta)
        _, state, info = frame_step(cfg, state, nav)
        frames.append((k * 0.5, info))
        if info.mission_complete:
            break
        for _ in range(5):
            err = (info.psi_com_rad - psi + math.pi) % (2.0 * math.pi) - math.pi
            psi = (psi + err * SUBSTEP_S / TAU_S + math.pi) % (2.0 * math.pi) - math.pi
            theta += (info.theta_com_rad - theta) * SUBSTEP_S / TAU_S
            n += (1.5 * math.cos(theta) * math.cos(psi) + cn) * SUBSTEP_S
            e += (1.5 * math.cos(theta) * math.sin(psi) + ce) * SUBSTEP_S
            d -= 1.5 * math.sin(theta) * SUBSTEP_S
    return frames


def settled(frames, leg):
    rows = [(t, i) for t, i in frames if i.leg_index == leg and not i.mission_complete]
    t0 = rows[0][0]
    return [i for t, i in rows if t - t0 >= 60.0]


def rms(xs):
    return math.sqrt(sum(x * x for x in xs) / len(xs))


@pytest.fixture(scope="module")
def runs():
    return {c: fly(c) for c in (0.0, CURRENT_M_S)}


@pytest.mark.parametrize("current", [0.0, CURRENT_M_S], ids=["paper", "paper-current"])
def test_every_waypoint_is_captured_in_order(runs, current):
    reached = [i.reached_index for _, i in runs[current] if i.reached_index >= 0]
    assert reached == [1, 2, 3]
    assert runs[current][-1][1].mission_complete


@pytest.mark.parametrize("current", [0.0, CURRENT_M_S], ids=["paper", "paper-current"])
def test_heading_correction_never_exceeds_45_degrees(runs, current):
    assert max(abs(i.psi_corr_rad) for _, i in runs[current]) <= math.radians(45.0) + 1e-9


@pytest.mark.parametrize("current", [0.0, CURRENT_M_S], ids=["paper", "paper-current"])
def test_settled_track_errors_are_small_on_every_leg(runs, current):
    for leg in range(3):
        rows = settled(runs[current], leg)
        assert rms([i.d1_m for i in rows]) <= 0.5 and rms([i.d2_m for i in rows]) <= 0.5, leg


def _mean_deg(rows, value):
    return math.degrees(sum(value(i) for i in rows) / len(rows))


def _expected_crabs_deg():
    # current toward 020 deg: it pushes the vehicle right of the northbound legs AB, CD (heading offset to the
    # west) and left of the eastbound BC (offset to the south); asin(0.7717 sin(a) / 1.5)
    crab_20 = math.degrees(math.asin(CURRENT_M_S * math.sin(math.radians(20.0)) / 1.5))
    crab_70 = math.degrees(math.asin(CURRENT_M_S * math.sin(math.radians(70.0)) / 1.5))
    return [crab_20, -crab_70, crab_20]


def _check_crabs(mean_deg):
    expected = _expected_crabs_deg()
    for leg in range(3):
        assert mean_deg[leg] == pytest.approx(expected[leg], abs=3.0), leg
    assert abs(mean_deg[1]) > abs(mean_deg[0]) and abs(mean_deg[1]) > abs(mean_deg[2])


def test_with_the_papers_law_the_integral_learns_the_crab_angles_of_its_fig_8():
    frames = fly(CURRENT_M_S, params=ParamSet.default().with_values(PAPER_LAW_PARAMS))
    assert all(i.psi_crab_rad == 0.0 for _, i in frames)
    _check_crabs([_mean_deg(settled(frames, leg), lambda i: i.psi_corr_rad) for leg in range(3)])


def test_with_the_current_observer_the_crab_angles_come_from_the_estimate_and_psi_prime_is_small(runs):
    frames = runs[CURRENT_M_S]
    # the heading offset commanded from the course, psi0 - psi_com = psi' - crab, is the paper's psi' of Fig. 8
    _check_crabs([_mean_deg(settled(frames, leg), lambda i: i.psi_corr_rad - i.psi_crab_rad) for leg in range(3)])
    _check_crabs([_mean_deg(settled(frames, leg), lambda i: -i.psi_crab_rad) for leg in range(3)])
    for leg in range(3):
        assert abs(_mean_deg(settled(frames, leg), lambda i: i.psi_corr_rad)) < 2.0, leg
    final = frames[-1][1]
    assert (final.current_n_m_s, final.current_e_m_s) == pytest.approx(
        (CURRENT_M_S * math.cos(math.radians(20.0)), CURRENT_M_S * math.sin(math.radians(20.0))), abs=0.01)


def test_pitch_correction_is_near_zero_on_the_level_leg(runs):
    rows = settled(runs[CURRENT_M_S], 2)
    assert abs(math.degrees(sum(i.theta_corr_rad for i in rows) / len(rows))) < 1.0


def test_fixed_point_flight_tracks_the_float_flight_within_a_tenth_of_a_metre(runs):
    fixed = fly(CURRENT_M_S, arith="fixed")
    assert [i.reached_index for _, i in fixed if i.reached_index >= 0] == [1, 2, 3]
    floats = runs[CURRENT_M_S]
    n = min(len(fixed), len(floats))
    same_leg = [(a, b) for (_, a), (_, b) in zip(floats[:n], fixed[:n]) if a.leg_index == b.leg_index]
    assert len(same_leg) > 0.95 * n
    assert rms([a.d1_m - b.d1_m for a, b in same_leg]) < 0.1
    assert rms([a.d2_m - b.d2_m for a, b in same_leg]) < 0.1
    assert sum(i.sat_events for _, i in fixed) == 0
