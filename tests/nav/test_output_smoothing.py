"""What guidance sees of a correction: fix steps reach the output smoothly, evenly from frame to frame;
the current's variance reopens when the vehicle turns."""
import math
from dataclasses import replace

from autopilot.arith import FLOAT
from autopilot.nav.estimate import nav_output
from autopilot.nav.filter import initial_nav_state, make_nav_params, nav_step
from autopilot.nav.health import make_health_params
from autopilot.nav.samples import AhrsSample, FixSample
from autopilot.params import ParamSet
from tests.nav.synthetic import straight_run

FRAME_US = 500_000
TAU_S = 5.0


def _frames_after_a_fix_jump(jump_east_m=1.0, frames=16):
    """East output at frame times after one fix `jump_east_m` off the converged estimate (2 sigma of the
    filter's innovation there: a larger jump is gated as an outlier)."""
    params = ParamSet.default().with_value("NAV_OUT_TAU_S", TAU_S)
    p = make_nav_params(FLOAT, params)
    h = make_health_params(p, params)
    s = initial_nav_state(p)
    samples = straight_run(120.0 + frames * 0.5, fix_every_s=2.0)
    t_jump = 120_000_000
    out, frame_t = [], t_jump + FRAME_US
    for sample in samples:
        if isinstance(sample, FixSample) and sample.t_us >= t_jump:
            if sample.t_us > t_jump:
                continue                       # one correction only: no fixes after the jump
            sample = replace(sample, east_m=sample.east_m + jump_east_m)
        while sample.t_us > frame_t and frame_t > t_jump:
            nav, _ = nav_output(p, h, s, frame_t)
            out.append(nav.east_m)
            frame_t += FRAME_US
        s = nav_step(p, s, sample)
    return out


def test_a_fix_correction_reaches_guidance_with_no_step_in_its_rate():
    east = _frames_after_a_fix_jump()
    moves = [b - a for a, b in zip(east, east[1:])]
    assert moves[0] > 0.0
    assert moves[0] < moves[1] < moves[2]      # the rate builds up from zero (a first-order lag starts fastest)


def test_the_output_moves_evenly_though_frames_hold_two_or_three_dvl_samples():
    east = _frames_after_a_fix_jump()
    moves = [b - a for a, b in zip(east, east[1:])]
    # two smoothing stages of tau: the moves rise and then fall once, never alternating frame to frame
    turns = sum(1 for a, b, c in zip(moves, moves[1:], moves[2:]) if (b - a) * (c - b) < 0)
    assert turns <= 1


def _pcc_after_turning(dr_err_cms, yaw_rate_rad_s=0.1, seconds=20.0):
    # the rate filter as a random walk (no steering model: a turn with the rudder at 0 is not its model)
    params = ParamSet.default().with_values({"NAV_DR_ERR_CMS": dr_err_cms, "NAV_ANG_ACC_DPS2": 1.0,
                                             **{f"NAV_M_{k}": 0.0 for k in ("VV", "VR", "VD", "RV", "RR", "RD")}})
    p = make_nav_params(FLOAT, params)
    s = initial_nav_state(p)
    for sample in straight_run(60.0 + seconds, fix_every_s=2.0):
        if isinstance(sample, AhrsSample) and sample.t_us > 60_000_000:
            t = (sample.t_us - 60_000_000) * 1e-6
            sample = replace(sample, heading_rad=math.remainder(yaw_rate_rad_s * t, 2 * math.pi),
                             r_rad_s=yaw_rate_rad_s)
        if isinstance(sample, FixSample) and sample.t_us > 60_000_000:
            continue
        s = nav_step(p, s, sample)
    return s.p_cc


def test_the_current_variance_reopens_by_the_angle_turned():
    straight = _pcc_after_turning(3.0, yaw_rate_rad_s=0.0)
    no_term = _pcc_after_turning(0.0)
    turned = _pcc_after_turning(3.0)
    assert no_term == straight
    # 2 rad turned at (3 cm/s)^2 per rad: about 18 (cm/s)^2 more
    assert 15.0 < turned - straight < 20.0
