"""Multi-mode guidance: P outside D_max, PID inside, limits, anti-windup, bumpless mode switches."""
import math

import pytest

from autopilot.arith import FIXED, FLOAT
from autopilot.guidance import MODE_P, MODE_PID, guidance_step, initial_guidance_state, make_guidance_params

KP, KI, KD, DMAX, DT, TAU = 0.05, 0.002, 0.3, 5.0, 0.5, 5.0
LIMIT = math.radians(45.0)
ILIM = math.radians(40.0)


def params(ar=FLOAT, **kw):
    args = dict(kp=KP, ki=KI, kd=KD, d_max_m=DMAX, limit_rad=LIMIT, i_limit_rad=ILIM, dt_s=DT, bump_tau_s=TAU)
    args.update(kw)
    return make_guidance_params(ar, **args)


def run(p, ds, state=None):
    """Feed a sequence of track errors; returns [(corr, info, state_after)]."""
    s = state or initial_guidance_state(p)
    out = []
    for d in ds:
        corr, s, info = guidance_step(p, s, p.ar.num(d))
        out.append((p.ar.to_float(corr), info, s))
    return out


@pytest.mark.parametrize("d, expected_sign", [(30.0, 1), (3.0, 1), (-3.0, -1), (-30.0, -1)])
def test_positive_error_gives_positive_correction(d, expected_sign):
    # right of track (d1 > 0) -> psi' > 0 -> psi_com = psi0 - psi' turns left; above (d2 > 0) -> pitch down
    corr = run(params(), [d])[0][0]
    assert math.copysign(1.0, corr) == expected_sign


@pytest.mark.parametrize("d, mode", [
    (5.0, MODE_PID),       # |d| == D_max is PID: the typo of Eq. 12 fixed (|d| <= D_max)
    (-5.0, MODE_PID),
    (4.99, MODE_PID),
    (5.01, MODE_P),
    (-5.01, MODE_P),
    (0.0, MODE_PID),
])
def test_mode_switches_at_d_max(d, mode):
    assert run(params(), [d])[0][1].mode == mode


def test_proportional_mode_is_kp_times_d_only():
    ds = [15.0, 13.0, 11.0, 9.0, 7.0, 6.0]   # Kp d stays below the 45 deg limit
    for d, (corr, info, _) in zip(ds, run(params(), ds)):
        assert info.mode == MODE_P
        assert corr == pytest.approx(KP * d)


@pytest.mark.parametrize("d", [17.0, 100.0, -100.0])
def test_correction_is_limited(d):
    corr, info, _ = run(params(), [d])[0]
    assert abs(corr) <= LIMIT + 1e-12
    assert info.saturated == (abs(KP * d) > LIMIT)


def test_theta_limit_is_its_own_parameter():
    lim = math.radians(15.0)
    corr, info, _ = run(params(limit_rad=lim), [-10.0])[0]
    assert corr == pytest.approx(-lim) and info.saturated


def test_pid_integrates_a_constant_error():
    n = 20
    out = run(params(), [2.0] * n)
    for k, (corr, _info, _) in enumerate(out, start=1):
        assert corr == pytest.approx(KP * 2.0 + KI * 2.0 * DT * k)  # d_dot = 0 for a constant error


def test_derivative_uses_successive_samples_at_the_frame_period():
    out = run(params(), [1.0, 2.0])
    first, second = out[0][1], out[1][1]
    assert first.d_dot_m_s == 0.0                    # no history: no derivative kick
    assert second.d_dot_m_s == pytest.approx(2.0)    # (2 - 1) / 0.5 s
    assert out[1][0] == pytest.approx(KP * 2.0 + KD * 2.0 + KI * (1.0 + 2.0) * DT)


def test_integral_term_is_clamped():
    ki = 0.05
    out = run(params(ki=ki, kp=0.0, kd=0.0), [4.0] * 400)
    corr, info, s = out[-1]
    assert info.i_term_rad == pytest.approx(ILIM)
    assert corr == pytest.approx(ILIM)


def test_integral_cannot_grow_while_the_output_is_saturated():
    # Kp d = 0.049 rad, each frame adds Ki d dt = 0.1225 rad: the 20 deg limit is reached on frame 3
    p = params(kp=0.01, ki=0.05, kd=0.0, limit_rad=math.radians(20.0), i_limit_rad=math.radians(45.0))
    out = run(p, [4.9] * 30)
    assert [info.saturated for _, info, _ in out[:3]] == [False, False, True]
    integ = [s.integ_m_s for _, _, s in out]
    assert integ[1] == pytest.approx(2 * 4.9 * DT)
    assert all(x == integ[1] for x in integ[2:])         # frozen, not wound up
    assert all(c == pytest.approx(math.radians(20.0)) for c, _, _ in out[2:])   # and the command at its limit


def test_saturated_integral_may_shrink_when_the_error_reverses():
    p = params(kp=0.01, ki=0.05, kd=0.0, limit_rad=math.radians(20.0), i_limit_rad=math.radians(45.0))
    wound = run(p, [4.9] * 30)[-1][2]
    corr, info, s = run(p, [-1.0], state=wound)[0]
    assert s.integ_m_s == pytest.approx(wound.integ_m_s - 1.0 * DT)


def test_transfer_term_is_bounded_by_the_output_limit():
    # a 19 m jump of d in one frame (a navigation glitch) must not leave a huge transfer term behind
    p = params()
    s = run(p, [20.0, 20.0])[-1][2]
    _, info, s = run(p, [1.0], state=s)[0]
    assert abs(info.bump_rad) <= LIMIT + 1e-12


def test_entering_pid_does_not_kick_the_command():
    # approaching the track fast: the D term alone would change psi' by KD * d_dot = 0.3 * -2 = -0.6 rad
    p = params()
    ds = [9.0, 8.0, 7.0, 6.0, 5.0, 4.0]
    out = run(p, ds)
    switch = 4
    assert out[switch - 1][1].mode == MODE_P and out[switch][1].mode == MODE_PID
    corr_at_switch = out[switch][0]
    assert corr_at_switch == pytest.approx(KP * ds[switch])          # what P would have commanded
    naive = KP * ds[switch] + KD * (-2.0) + KI * ds[switch] * DT     # without the transfer term
    assert abs(naive - corr_at_switch) > 0.5


def test_leaving_pid_keeps_the_command_then_relaxes_to_proportional():
    p = params(kd=0.1)
    before = run(p, [2.0] * 100 + [3.0, 4.0, 5.0])[-1][2]
    out = run(p, [5.5] * 81, state=before)
    corr_at_switch, info, _ = out[0]
    assert info.mode == MODE_P and not info.saturated
    # continuity: the old PID output at this frame, Kp d + Kd d_dot + Ki integral
    old_pid = KP * 5.5 + 0.1 * (5.5 - 5.0) / DT + KI * before.integ_m_s
    assert corr_at_switch == pytest.approx(old_pid)
    assert corr_at_switch - KP * 5.5 > 0.25          # a plain switch would have dropped this much at once
    # the transfer term decays with tau = 5 s: after 40 s only exp(-8) of it is left
    assert out[-1][0] == pytest.approx(KP * 5.5, abs=1e-3)


def test_integral_restarts_from_zero_after_a_proportional_phase():
    p = params()
    s = run(p, [2.0] * 50)[-1][2]
    s = run(p, [6.0, 5.5], state=s)[-1][2]
    assert s.integ_m_s == 0.0 and s.mode == MODE_P
    _, info, s = run(p, [4.5], state=s)[0]
    assert info.mode == MODE_PID and not info.saturated
    assert s.integ_m_s == pytest.approx(4.5 * DT)


def test_zero_ki_disables_the_integral():
    out = run(params(ki=0.0), [2.0] * 10)
    assert all(s.integ_m_s == 0.0 for _, _, s in out)
    assert out[-1][0] == pytest.approx(KP * 2.0)


def test_fixed_point_follows_the_float_law():
    ds = [12.0, 9.5, 7.1, 5.2, 4.1, 3.0, 2.2, 1.4, 0.9, 0.2, -0.4, -0.7, -0.5, -0.1] * 3
    f_out = run(params(FLOAT), ds)
    q_out = run(params(FIXED), ds)
    for (cf, inf_f, _), (cq, inf_q, _) in zip(f_out, q_out):
        assert inf_f.mode == inf_q.mode
        assert cq == pytest.approx(cf, abs=2e-4)
