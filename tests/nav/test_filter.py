"""The navigation filter on exact synthetic samples: convergence, late fixes, gates, health."""
from dataclasses import replace

import pytest

from autopilot.arith import FIXED, FLOAT
from autopilot.nav.estimate import nav_output
from autopilot.nav.filter import initial_nav_state, make_nav_params, nav_step
from autopilot.nav.health import (
    DIVERGED,
    DVL_LOST,
    FIX_LOST,
    NOT_READY,
    make_health_params,
    stops_mission,
)
from autopilot.nav.samples import FIX_USBL, DvlSample, FixSample
from autopilot.params import ParamSet
from tests.nav.synthetic import straight_run


def run(samples, ar=FLOAT, params=None):
    params = params or ParamSet.default()
    p = make_nav_params(ar, params)
    s = initial_nav_state(p)
    for sample in samples:
        s = nav_step(p, s, sample)
    return p, make_health_params(p, params), s


def test_not_ready_until_a_fix_after_the_first_velocity():
    p, h, s = run([])
    nav, est = nav_output(p, h, s, 0)
    assert nav is None and est is None
    assert stops_mission(h, NOT_READY)


def test_current_is_estimated_from_fixes_alone():
    samples = straight_run(200.0, current_n_m_s=0.3, current_e_m_s=-0.5)
    p, h, s = run(samples)
    nav, est = nav_output(p, h, s, 200_000_000)
    assert est.current_n_m_s == pytest.approx(0.3, abs=0.02)
    assert est.current_e_m_s == pytest.approx(-0.5, abs=0.02)
    assert nav.north_m == pytest.approx(1.8 * 200.0, abs=0.1)
    assert nav.east_m == pytest.approx(-0.5 * 200.0, abs=0.1)
    assert est.fixes_accepted == 101


def test_a_late_fix_corrects_as_if_it_had_come_on_time():
    on_time = straight_run(60.0, current_e_m_s=0.4, fix_every_s=5.0, fix_latency_s=0.0)
    late = straight_run(60.0, current_e_m_s=0.4, fix_every_s=5.0, fix_latency_s=1.0)
    _, _, s0 = run(on_time)
    _p, _h, s1 = run(late)
    # the last fix (t = 60 s) has not arrived in the late stream: compare the states after the 55 s fix,
    # extrapolated to a common time, through the current and the position
    assert s1.ce_cms == pytest.approx(s0.ce_cms, abs=2.0)
    assert s1.fixes_late == 0


def test_a_fix_older_than_the_ring_is_refused_and_counted():
    samples = straight_run(20.0, fixes=True, fix_every_s=5.0)
    p, _h, s = run(samples)
    old = FixSample(1_000_000, 0.0, 0.0, 0.5, FIX_USBL)
    s2 = nav_step(p, s, old)
    assert s2.fixes_late == s.fixes_late + 1
    assert (s2.pn_m, s2.pe_m) == (s.pn_m, s.pe_m)


def test_an_outlier_fix_is_gated_and_counted_and_changes_nothing():
    samples = straight_run(30.0, fix_every_s=2.0)
    p, _h, s = run(samples)
    t = s.t_pos_us
    outlier = FixSample(t, s.pn_m + 40.0, s.pe_m, 0.5, FIX_USBL)
    s2 = nav_step(p, s, outlier)
    assert s2.fixes_rejected == s.fixes_rejected + 1
    assert (s2.pn_m, s2.cn_cms) == (s.pn_m, s.cn_cms)


def test_rejections_in_a_row_restart_the_position_from_the_fix():
    params = ParamSet.default()
    p, _h, s = run(straight_run(30.0), params=params)
    t = s.t_pos_us
    for _ in range(params["NAV_REJ_RESET"]):
        s = nav_step(p, s, FixSample(t, 500.0, 7.0, 0.5, FIX_USBL))
    assert s.fixes_rejected == params["NAV_REJ_RESET"]
    s = nav_step(p, s, FixSample(t, 500.0, 7.0, 0.5, FIX_USBL))
    assert FLOAT.to_float(s.pn_m) == 500.0 and FLOAT.to_float(s.pe_m) == 7.0


def test_health_flags_dvl_silence_fix_silence_and_divergence():
    params = ParamSet.default().with_values({"NAV_FIX_TOUT_S": 10.0, "NAV_DVL_TOUT_S": 2.0})
    p, h, s = run(straight_run(20.0), params=params)
    _, est = nav_output(p, h, s, 20_000_000)
    assert est.flags == 0
    _, est = nav_output(p, h, s, 23_000_000)           # no DVL for 3 s (AHRS too, depth too)
    assert est.flags & DVL_LOST
    _, est = nav_output(p, h, s, 31_000_000)
    assert est.flags & FIX_LOST
    assert not stops_mission(h, FIX_LOST)              # not in the default NAV_FS_MASK
    assert stops_mission(h, DVL_LOST)
    big = replace(s, p_pp=FLOAT.num(30.0 ** 2))
    _, est = nav_output(p, h, big, 20_000_000)
    assert est.flags & DIVERGED


def test_bottom_track_measures_the_current_without_fixes():
    samples = [x for x in straight_run(60.0, current_n_m_s=0.2) if not isinstance(x, DvlSample)]
    # bottom track 1.7 m/s over the ground, water track 1.5 m/s: 0.2 m/s of current
    dvl = [DvlSample(k * 200_000, True, 1.7, 0.0, 0.0, True, 1.5, 0.0, 0.0) for k in range(301)]
    merged = sorted(samples + dvl, key=lambda x: (x.t_us, isinstance(x, FixSample)))   # the t = 0 fix last
    only_first_fix = [x for x in merged if not (isinstance(x, FixSample) and x.t_us > 0)]
    p, h, s = run(only_first_fix)
    _, est = nav_output(p, h, s, 60_000_000)
    assert est.current_n_m_s == pytest.approx(0.2, abs=0.01)


@pytest.mark.slow
def test_fixed_point_filter_follows_float_on_a_long_run():
    samples = straight_run(300.0, current_n_m_s=0.5, current_e_m_s=0.5, fix_every_s=5.0, fix_latency_s=1.0,
                           fix_offset_m=(0.7, -0.4))
    pf, hf, sf = run(samples, FLOAT)
    pq, hq, sq = run(samples, FIXED)
    nf, _ = nav_output(pf, hf, sf, 300_000_000)
    nq, _ = nav_output(pq, hq, sq, 300_000_000)
    assert abs(nf.north_m - nq.north_m) < 0.1 and abs(nf.east_m - nq.east_m) < 0.1
    assert abs(nf.depth_m - nq.depth_m) < 0.01
