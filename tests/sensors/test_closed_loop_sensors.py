"""The mission flown in process on the navigation filter fed by the sensor models (true-state scoring)."""
import dataclasses

import pytest

from hil_sim.run_folder import build_metrics
from hil_sim.run_inproc import AutopilotSetup, run_inproc
from hil_sim.scenario import load_scenario
from hil_sim.sensor_presets import MEMS


@pytest.mark.slow
def test_mems_flies_the_first_leg_with_a_bounded_navigation_error():
    sc = dataclasses.replace(load_scenario("paper-current"), time_limit_s=150.0)
    record = run_inproc(sc, AutopilotSetup(sensors=MEMS, sensor_seed=2))
    m = build_metrics(record)
    nav = m["navigation"]
    assert m["waypoints"][1]["reached"]                      # B, by the truth
    assert nav["horizontal_error_m"]["rms"] < 3.0
    assert nav["depth_error_m"]["rms"] < 0.1
    assert nav["counts"]["fixes_accepted"] >= 25
    assert m["legs"][0]["settled_xtrack_rms_m"] < 3.0
    assert len(m["leg_activity"]) == len(m["legs"])


@pytest.mark.slow
def test_ideal_is_the_navigation_solution_and_logs_no_filter():
    sc = dataclasses.replace(load_scenario("paper-current"), time_limit_s=30.0)
    record = run_inproc(sc, AutopilotSetup())
    m = build_metrics(record)
    assert m["sensors"] == "ideal"
    assert m["navigation"]["horizontal_error_m"]["max"] < 1e-9


@pytest.mark.slow
def test_fixes_withheld_take_the_no_fix_failsafe_only_when_configured():
    """NAV_FS_MASK 31 adds fix_lost to the failsafe: with the USBL silent from 20 s and NAV_FIX_TOUT_S 20, the
    frames from about 40 s on fail safe (propeller stopped: the TRUE speed through the water decays); the default
    mask flies on."""
    sc = dataclasses.replace(load_scenario("paper-current"), time_limit_s=120.0)
    runs = {}
    for mask in (27, 31):
        setup = AutopilotSetup(sensors=MEMS, sensor_seed=1, withhold_fixes_s=(20.0, 300.0),
                               param_overrides=(("NAV_FS_MASK", float(mask)), ("NAV_FIX_TOUT_S", 20.0)))
        runs[mask] = run_inproc(sc, setup)
    at_start = runs[27].firmware_counts["nav_failsafe_frames"]          # not_ready until the first fix
    assert at_start <= 10
    no_fix = runs[31].firmware_counts["nav_failsafe_frames"] - at_start
    # the last fix delivered was measured at 15 s: fix_lost from 35 s, 2 Hz to 120 s = 170 frames
    assert 164 <= no_fix <= 172
    truth = {mask: runs[mask].truth.as_dict() for mask in runs}
    assert truth[27]["u_water_m_s"][-1] > 1.2
    assert truth[31]["u_water_m_s"][-1] < 1.0       # coasting down from 1.5 m/s
