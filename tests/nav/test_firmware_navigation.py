"""The navigation task in the executive table: samples in, estimate latched, health to the failsafe;
guidance's cross-track rate from the filter's velocity."""

import pytest

from autopilot.firmware import Firmware
from autopilot.frame import build_frame_config, frame_guidance, initial_frame_state
from autopilot.mission_file import parse_qgc_wpl
from autopilot.nav.samples import DepthSample, DvlSample
from autopilot.params import ParamSet
from autopilot.records import NEUTRAL_STOP, NavInput
from hil_sim.scenario import load_scenario
from tests.nav.synthetic import straight_run


def config(params=None):
    mission = parse_qgc_wpl(load_scenario("paper").mission_path.read_text()).mission
    return build_frame_config(mission, params or ParamSet.default(), "nps_auv_u1p5")


def test_navigation_task_heads_the_table_only_with_navigation():
    assert Firmware(config()).task_table()[0].name == "latch_inputs"
    assert Firmware(config(), navigation=True).task_table()[0].name == "navigation"


def run_frames(fw, samples, seconds):
    by_frame = {}
    for s in samples:
        by_frame.setdefault(-(-s.t_us // 500_000) * 500_000, []).append(s)
    for k in range(int(seconds * 2) + 1):
        t = k * 500_000
        fw.offer_samples(by_frame.get(t, []))
        for task in fw.task_table():
            task.fn(k, t * 1000)


def test_the_filter_flies_the_frame_and_a_silent_dvl_takes_the_failsafe():
    fw = Firmware(config(), navigation=True)
    run_frames(fw, straight_run(10.0), 10.0)
    assert fw.latched is not None and fw.frames_run > 0
    assert fw.latched.north_m == pytest.approx(15.0, abs=0.05)
    before = fw.nav_failsafe_frames
    no_dvl = [s for s in straight_run(20.0) if not isinstance(s, DvlSample) and s.t_us > 10_000_000]
    by_frame = {}
    for s in no_dvl:
        by_frame.setdefault(-(-s.t_us // 500_000) * 500_000, []).append(s)
    for k in range(21, 41):
        t = k * 500_000
        fw.offer_samples(by_frame.get(t, []))
        for task in fw.task_table():
            task.fn(k, t * 1000)
    assert fw.nav_flags & 2                                 # dvl_lost after NAV_DVL_TOUT_S
    assert fw.nav_failsafe_frames > before and fw.output == NEUTRAL_STOP


def test_samples_beyond_the_bound_are_dropped_and_counted():
    fw = Firmware(config(), navigation=True)
    fw.offer_samples([DepthSample(k, 1.0) for k in range(300)])
    assert fw.samples_dropped == 300 - 256


def test_guidance_derivative_is_the_filtered_velocity_on_the_leg_normals():
    cfg = config(ParamSet.default().with_value("GUID_LAW", 0))     # the paper's PID heading law uses d_dot
    state = initial_frame_state(cfg)
    nav = NavInput(0, 0.0, 30.0, 1.0, 0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0)
    g0 = frame_guidance(cfg, state, nav)
    from dataclasses import replace
    state = replace(state, guid_h=g0.guid_h, guid_v=g0.guid_v)
    nav2 = replace(nav, t_us=500_000, north_m=0.75, east_m=30.3)     # positions say 0.6 m/s to the east
    g1 = frame_guidance(cfg, state, nav2, ground_velocity_ned=(1.5, -0.2, 0.1))
    leg = g1.leg
    assert g1.gh_info.d_dot_m_s == pytest.approx(1.5 * leg.right_n + -0.2 * leg.right_e, abs=1e-9)
    assert g1.gv_info.d_dot_m_s == pytest.approx(1.5 * leg.up_n - 0.2 * leg.up_e + 0.1 * leg.up_d, abs=1e-9)
    g_plain = frame_guidance(cfg, state, nav2)
    assert g_plain.gh_info.d_dot_m_s == pytest.approx((g_plain.err.d1_m - g0.err.d1_m) / 0.5, abs=1e-9)
