"""REMUS 100 flies the paper's missions with its designed gains (in process, simulated time, scored on truth)."""
import dataclasses

import pytest

from hil_sim.design.model_error import scaled_vehicle
from hil_sim.design.robustness import DIVING_DERIVATIVES
from hil_sim.run_folder import build_metrics
from hil_sim.run_inproc import AutopilotSetup, run_inproc
from hil_sim.scenario import load_scenario
from hil_sim.vehicle import load_vehicle


def _fly(scenario_name, gains="remus100_u1p5", vehicle=None):
    scenario = dataclasses.replace(load_scenario(scenario_name), vehicle="remus100")
    return build_metrics(run_inproc(scenario, AutopilotSetup(gains=gains), vehicle=vehicle))


def _worst_settled(m):
    return max(max(leg["settled_xtrack_rms_m"], leg["settled_vtrack_rms_m"]) for leg in m["legs"])


@pytest.mark.slow
def test_remus_paper_current_meets_the_tracking_and_activity_bars():
    m = _fly("paper-current")
    assert m["all_reached"]
    assert _worst_settled(m) <= 0.5
    assert m["rudder_reversals_per_min"] <= 6.0 and m["stern_reversals_per_min"] <= 6.0


@pytest.mark.slow
def test_remus_with_the_nps_gains_chatters_as_the_issue_measured():
    """The NPS design on REMUS (limits lowered to REMUS's 15 deg) bangs the fins: many reversals a minute."""
    scenario = dataclasses.replace(load_scenario("paper-current"), vehicle="remus100", time_limit_s=200.0)
    setup = AutopilotSetup(gains="nps_auv_u1p5", param_overrides=(("SMC_RUD_MAX_DEG", 15.0), ("SMC_STN_MAX_DEG", 15.0),
                                                                  ("SPD_RPM_MAX", 1500.0), ("SPD_FF_RPM_MPS", 971.8)))
    m = build_metrics(run_inproc(scenario, setup))
    assert m["rudder_reversals_per_min"] > 20.0


@pytest.mark.slow
def test_remus_weak_planes_corner_still_tracks():
    """Stern plane 20 % weaker and pitch damping 20 % lower: every waypoint, settled RMS within the 0.5 m bar."""
    weak = scaled_vehicle(load_vehicle("remus100"), 0.8, 0.8, DIVING_DERIVATIVES)
    m = _fly("paper-current", vehicle=weak)
    assert m["all_reached"] and _worst_settled(m) <= 0.5


@pytest.mark.slow
def test_auv_hil_run_vehicle_remus_over_udp_two_processes(tmp_path):
    """`auv-hil run --scenario paper-current --vehicle remus100 --link udp`: the simulator flies the REMUS
    plant (--vehicle passed on), the autopilot the shipped REMUS gains, full scales 15 deg on both sides."""
    import json
    import subprocess
    import sys

    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "hil_sim.cli_hil", "run", "--scenario", "paper-current", "--vehicle",
                           "remus100", "--link", "udp", "--out", str(out), "--duration-s", "150"],
                          capture_output=True, text=True, timeout=240)
    assert proc.returncode in (0, 1), proc.stderr          # 1: D not reached in the shortened run
    argv = json.loads((out / "hil_processes.json").read_text())
    assert "--vehicle" in argv["simulator"]["argv"] and "remus100" in argv["simulator"]["argv"]
    assert "remus100_u1p5" in argv["autopilot"]["argv"]
    m = json.loads((out / "metrics.json").read_text())
    assert m["waypoints"][0]["reached"]                      # B at about 122 s
    assert m["link_stats"]["actuator_refused"] == 0
