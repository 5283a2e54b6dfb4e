"""One source of actuator limits: a command limit above the gains file's full scale is refused everywhere."""
import subprocess
import sys

import pytest

from autopilot.frame import build_frame_config
from autopilot.gains import GainsError, load_gains
from autopilot.params import ParamSet
from autopilot.reference import reference_mission
from firmware_iface.hil_contract import DEFAULT_SCALING, scaling_from_limits
from hil_sim.run_inproc import AutopilotSetup
from hil_sim.scenario import load_scenario


@pytest.mark.parametrize("name,value", [("SMC_RUD_MAX_DEG", 25.0), ("SMC_STN_MAX_DEG", 20.5), ("SPD_RPM_MAX", 1600.0)])
def test_limit_above_full_scale_is_refused_naming_both_numbers(name, value):
    params = ParamSet.default().with_value(name, value)
    with pytest.raises(GainsError, match=rf"{name} = {value:g} .* full scale (20|1500) "):
        build_frame_config(reference_mission(), params, "nps_auv_u1p5")


def test_limit_at_or_below_full_scale_is_accepted():
    params = ParamSet.default().with_value("SMC_RUD_MAX_DEG", 20.0).with_value("SMC_STN_MAX_DEG", 12.0)
    build_frame_config(reference_mission(), params, "nps_auv_u1p5")


def test_remus_gains_params_apply_before_overrides_and_are_checked():
    scenario = load_scenario("paper-current")
    params = AutopilotSetup(gains="remus100_u1p5").params(scenario)
    assert params["SMC_RUD_MAX_DEG"] == 15.0 and params["SPD_RPM_MAX"] == 1525.0
    assert params["SPD_FF_RPM_MPS"] == 971.8
    with pytest.raises(GainsError, match="full scale 15 deg"):
        AutopilotSetup(gains="remus100_u1p5", param_overrides=(("SMC_RUD_MAX_DEG", 20.0),)).params(scenario)


def test_nps_full_scales_are_the_contract_defaults():
    lim = load_gains("nps_auv_u1p5").limits
    assert scaling_from_limits(lim.rudder_max_deg, lim.stern_max_deg, lim.rpm_max) == DEFAULT_SCALING


def test_auv_hil_run_refuses_in_one_line_with_exit_2(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "hil_sim.cli_hil", "run", "--scenario", "paper", "--param",
                           "SMC_RUD_MAX_DEG=25", "--out", str(tmp_path / "r")], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "SMC_RUD_MAX_DEG = 25 deg" in lines[0] and "full scale 20 deg" in lines[0]


def test_mismatched_gains_and_vehicle_are_refused(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "hil_sim.cli_hil", "run", "--scenario", "paper", "--vehicle",
                           "remus100", "--gains", "nps_auv_u1p5", "--out", str(tmp_path / "r")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "differs from vehicle remus100" in proc.stderr


def test_a_vehicle_name_selects_its_one_shipped_design():
    assert load_gains("remus100").origin.endswith("remus100_u1p5.toml")
    assert load_gains("nps_auv").origin.endswith("nps_auv_u1p5.toml")
    with pytest.raises(GainsError, match="no such file"):
        load_gains("no_such_vehicle")


def test_a_ground_station_limit_above_full_scale_is_refused_by_the_frame_builder():
    """PARAM_SET goes through build_frame_config (autopilot/app/gcs_link.py), which refuses with a ValueError."""
    params = ParamSet.default().with_values({"SMC_RUD_MAX_DEG": 15.0, "SMC_STN_MAX_DEG": 15.0, "SPD_RPM_MAX": 1525.0,
                                             "SPD_FF_RPM_MPS": 971.8})
    build_frame_config(reference_mission(), params, "remus100")
    with pytest.raises(ValueError, match="SMC_STN_MAX_DEG = 16 deg is above the stern plane's full scale 15 deg"):
        build_frame_config(reference_mission(), params.with_value("SMC_STN_MAX_DEG", 16.0), "remus100")
