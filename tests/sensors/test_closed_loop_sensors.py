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
