"""Speed schedule of the fin laws: s(u) = (u0/u)^2 from a table, clamped to its band, the same in Q16.16."""
import math

import pytest

from autopilot.arith import FIXED, FLOAT
from autopilot.gain_schedule import (SCHED_COMMANDED, SCHED_MEASURED, SCHED_OFF, SCHED_PIECES, gain_scale,
                                     make_gain_schedule)
from autopilot.gains import load_gains
from autopilot.smc import FUNC_SAT, make_smc_params, smc_heading_step, smc_pitch_step, initial_pitch_state

U0, ULO, UHI = 1.5, 0.8, 2.2


def scale(u, ar=FLOAT, u0=U0, lo=ULO, hi=UHI):
    g = make_gain_schedule(ar, SCHED_MEASURED, u0, lo, hi)
    return ar.to_float(gain_scale(g, ar.num(u)))


@pytest.mark.parametrize("u, expected", [
    (1.5, 1.0),                  # the design speed: the design's command
    (1.0, 2.25),                 # 1.5 m/s gains are 2.25 x too weak at 1.0 m/s
    (1.8, (1.5 / 1.8) ** 2),     # and 1.44 x too strong at 1.8 m/s
    (0.8, (1.5 / 0.8) ** 2),     # the band's ends are knots: exact
    (2.2, (1.5 / 2.2) ** 2),
])
def test_scale_is_design_speed_over_speed_squared(u, expected):
    assert scale(u) == pytest.approx(expected, rel=0.01)


@pytest.mark.parametrize("u, clamped_to", [(0.0, ULO), (0.3, ULO), (-1.0, ULO), (2.6, UHI), (30.0, UHI)])
def test_speed_outside_the_band_scales_as_at_its_edge(u, clamped_to):
    assert scale(u) == pytest.approx((U0 / clamped_to) ** 2, rel=1e-9)


def test_table_is_within_one_percent_of_the_exact_value_over_the_band():
    worst = max(abs(scale(u) / (U0 / u) ** 2 - 1.0) for u in (ULO + i * 0.001 for i in range(1401)))
    assert worst < 0.01
    assert worst > 0.0   # the pieces are straight: between knots the table is not exact


def test_scale_falls_monotonically_with_speed():
    values = [scale(ULO + i * 0.01) for i in range(141)]
    assert all(b < a for a, b in zip(values, values[1:]))


@pytest.mark.parametrize("u", [0.8, 0.93, 1.0, 1.21, 1.5, 1.77, 1.8, 2.05, 2.2])
def test_q16_16_and_float_agree(u):
    # table entries rounded to 1.5e-5 each, then one multiply-add: a few LSB of Q16.16 at most
    assert scale(u, FIXED) == pytest.approx(scale(u, FLOAT), abs=2e-4)


def test_q16_16_schedule_never_saturates_over_the_widest_band():
    g = make_gain_schedule(FIXED, SCHED_MEASURED, 2.5, 0.1, 5.0)
    for i in range(60):
        assert not FIXED.is_saturated(gain_scale(g, FIXED.num(i * 0.1)))


def test_off_builds_no_table_and_bad_bands_are_refused():
    assert make_gain_schedule(FLOAT, SCHED_OFF, U0, ULO, UHI) is None
    assert make_gain_schedule(FLOAT, SCHED_COMMANDED, U0, ULO, UHI) is not None
    assert len(make_gain_schedule(FLOAT, SCHED_COMMANDED, U0, ULO, UHI).table.values) == SCHED_PIECES
    for lo, hi in ((1.0, 1.0), (2.0, 1.0), (0.0, 1.0)):
        with pytest.raises(ValueError):
            make_gain_schedule(FLOAT, SCHED_MEASURED, U0, lo, hi)
    with pytest.raises(ValueError):
        make_gain_schedule(FLOAT, 7, U0, ULO, UHI)


GAINS = load_gains("nps_auv_u1p5")
LIM = math.radians(20.0)


def _laws(ar):
    h, p = GAINS.heading, GAINS.pitch
    return (make_smc_params(ar, h.h, h.k, h.hb_inv, h.eta, h.boundary_layer, FUNC_SAT, LIM, 0.5),
            make_smc_params(ar, p.h, p.k, p.hb_inv, p.eta, p.boundary_layer, FUNC_SAT, LIM, 0.5, ti_max_rad_s=1.0))


@pytest.mark.parametrize("ar", [FLOAT, FIXED], ids=["float", "fixed"])
def test_scaled_laws_multiply_the_command_before_the_limit(ar):
    ph, pp = _laws(ar)
    n, f = ar.num, ar.to_float
    base, _ = smc_heading_step(ph, n(0.02), n(0.0), n(0.0), n(0.0))
    doubled, info = smc_heading_step(ph, n(0.02), n(0.0), n(0.0), n(0.0), n(2.0))
    assert f(doubled) == pytest.approx(2.0 * f(base), abs=1e-4) and not info.saturated
    big, info = smc_heading_step(ph, n(0.02), n(0.0), n(0.0), n(0.0), n(1000.0))
    assert f(big) == pytest.approx(LIM, abs=1e-4) and info.saturated
    s0 = initial_pitch_state(pp)
    base, _, _ = smc_pitch_step(pp, s0, n(0.01), n(0.0), n(0.0), n(0.0))
    scaled, _, _ = smc_pitch_step(pp, s0, n(0.01), n(0.0), n(0.0), n(0.0), n(2.25))
    assert f(scaled) == pytest.approx(2.25 * f(base), abs=1e-4)


def test_scaled_laws_agree_in_float_and_q16_16_across_speeds():
    g_fl, g_fx = (make_gain_schedule(ar, SCHED_MEASURED, U0, ULO, UHI) for ar in (FLOAT, FIXED))
    (ph_fl, pp_fl), (ph_fx, pp_fx) = _laws(FLOAT), _laws(FIXED)
    for u in (0.8, 1.0, 1.3, 1.5, 1.8, 2.2):
        for err in (-0.05, -0.01, 0.003, 0.02):
            out = []
            for ar, g, ph, pp in ((FLOAT, g_fl, ph_fl, pp_fl), (FIXED, g_fx, ph_fx, pp_fx)):
                n = ar.num
                s = gain_scale(g, n(u))
                rud, _ = smc_heading_step(ph, n(err), n(0.0), n(0.01), n(-0.002), s)
                stn, _, _ = smc_pitch_step(pp, initial_pitch_state(pp), n(err), n(0.0), n(0.01), n(0.001), s)
                out.append((ar.to_float(rud), ar.to_float(stn)))
            (rf, sf), (rx, sx) = out
            assert rx == pytest.approx(rf, abs=2e-3) and sx == pytest.approx(sf, abs=2e-3)


def test_an_empty_speed_band_is_refused_naming_both_parameters():
    from autopilot.frame import build_frame_config
    from autopilot.params import ParamError, ParamSet
    from autopilot.reference import reference_mission
    params = ParamSet.default().with_values({"SMC_SCH_UMIN": 1.5, "SMC_SCH_UMAX": 1.2})
    with pytest.raises(ParamError, match="SMC_SCH_UMIN 1.5 m/s must be below SMC_SCH_UMAX 1.2"):
        build_frame_config(reference_mission(), params, "nps_auv_u1p5")
    build_frame_config(reference_mission(), params.with_value("SMC_SCHED", 0), "nps_auv_u1p5")   # off: no band
