"""Sensor mode end to end: two real processes over real UDP sockets, lockstep, the same samples as in
process up to the wire's quantisation."""
import dataclasses
import json

import pytest

from hil_sim.run_folder import build_metrics
from hil_sim.run_hil import run_two_process
from hil_sim.run_inproc import AutopilotSetup, run_inproc
from hil_sim.scenario import load_scenario
from hil_sim.sensor_presets import MEMS


@pytest.mark.slow
def test_mems_over_udp_flies_on_sensor_messages_like_the_in_process_bench(tmp_path):
    scenario = dataclasses.replace(load_scenario("paper-current"), time_limit_s=60.0)
    setup = AutopilotSetup(sensors=MEMS, sensor_seed=3)
    record = run_two_process(scenario, setup, link="udp", out_dir=tmp_path, realtime=False,
                             scenario_ref="paper-current")
    stats = json.loads((tmp_path / "autopilot_stats.json").read_text())
    nav = stats["navigation"]
    assert nav["sensor_refused"] == {} and nav["sensor_samples_dropped"] == 0
    assert nav["sensor_decoded"]["ATTITUDE"] >= 1180 and nav["sensor_decoded"]["GPS_INPUT"] >= 11
    assert nav["nav_failsafe_frames"] == 0
    sim = json.loads((tmp_path / "sim_stats.json").read_text())
    assert sim["sensors"]["suite"] == "mems"
    udp = build_metrics(record)["navigation"]["horizontal_error_m"]["rms"]
    inproc = build_metrics(run_inproc(scenario, setup))["navigation"]["horizontal_error_m"]["rms"]
    assert udp == pytest.approx(inproc, abs=0.05)
