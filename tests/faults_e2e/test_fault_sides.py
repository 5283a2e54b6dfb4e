"""`auv-hil run --fault ... --fault-side both`: the autopilot's link is wrapped too (its bound UDP port
still reaches the simulator), both processes count what they injected, and in lockstep the lost messages
change nothing: the run is the clean run."""
import pytest

from hil_sim.run_folder import build_metrics
from hil_sim.run_hil import run_two_process
from hil_sim.run_inproc import AutopilotSetup
from hil_sim.scenario import load_scenario

pytestmark = pytest.mark.slow

DURATION_S = 60.0


def test_faults_on_both_sides_in_lockstep_are_counted_by_both_and_change_nothing(tmp_path):
    scenario = load_scenario("paper")
    clean = build_metrics(run_two_process(scenario, AutopilotSetup(), link="udp", out_dir=tmp_path / "clean",
                                          duration_s=DURATION_S))
    lossy = build_metrics(run_two_process(scenario, AutopilotSetup(), link="udp", out_dir=tmp_path / "lossy",
                                          duration_s=DURATION_S, fault="loss=0.1,seed=4", fault_side="both",
                                          sim_args=("--lockstep-resend-ms", "20")))
    injected = lossy["link_stats"]["faults_injected"]
    assert set(injected) == {"sim", "autopilot"}
    for side in ("sim", "autopilot"):
        for direction in ("tx", "rx"):
            assert injected[side][direction]["dropped"] > 0, (side, direction)
    assert lossy["link_stats"]["resends"] > 0
    assert (lossy["sim_time_s"], lossy["frames"]) == (clean["sim_time_s"], clean["frames"]) == (DURATION_S, 120)
    for a, b in zip(clean["legs"], lossy["legs"]):
        assert a["xtrack_rms_m"] == b["xtrack_rms_m"] and a["vtrack_rms_m"] == b["vtrack_rms_m"]
