"""Lockstep survives a lossy link: lost samples and answers are re-sent, never a deadlock, same result.

Real processes over real UDP, with the simulator's link dropping 10 % of the datagrams it sends and 10 % of
those it receives (so both the state samples and the actuator answers are lost).
"""
import json
from concurrent.futures import ThreadPoolExecutor

import pytest

from hil_sim.run_folder import build_metrics
from hil_sim.run_hil import run_two_process
from hil_sim.run_inproc import AutopilotSetup
from hil_sim.scenario import load_scenario

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def clean_and_lossy(tmp_path_factory):
    scenario = load_scenario("paper-current")
    lossy_dir = tmp_path_factory.mktemp("lossy")
    # each lockstep run keeps about one core busy (its two processes take turns): run the pair side by side
    with ThreadPoolExecutor(2) as pool:
        clean = pool.submit(run_two_process, scenario, AutopilotSetup(), link="udp",
                            out_dir=tmp_path_factory.mktemp("clean"))
        lossy = pool.submit(run_two_process, scenario, AutopilotSetup(), link="udp", out_dir=lossy_dir,
                            sim_args=("--fault", "loss=0.1,seed=11", "--lockstep-resend-ms", "20"))
        clean, lossy = clean.result(), lossy.result()
    return build_metrics(clean), build_metrics(lossy), json.loads((lossy_dir / "sim_stats.json").read_text())


def test_paper_current_completes_with_every_waypoint_under_ten_percent_loss_each_way(clean_and_lossy):
    _, lossy, sim_stats = clean_and_lossy
    assert lossy["all_reached"]
    faults = sim_stats["link_faults"]
    assert faults["tx"]["dropped"] > 0.05 * faults["tx"]["packets"]
    assert faults["rx"]["dropped"] > 0.05 * faults["rx"]["packets"]
    assert lossy["link_stats"]["resends"] > 0


def test_lost_messages_change_nothing_in_lockstep(clean_and_lossy):
    clean, lossy, _ = clean_and_lossy
    assert lossy["sim_time_s"] == clean["sim_time_s"]
    for a, b in zip(clean["legs"], lossy["legs"]):
        assert a["settled_xtrack_rms_m"] == b["settled_xtrack_rms_m"]
        assert a["settled_vtrack_rms_m"] == b["settled_vtrack_rms_m"]
    assert [w["t_s"] for w in clean["waypoints"]] == [w["t_s"] for w in lossy["waypoints"]]


def test_a_duplicate_sample_is_answered_from_the_stored_answer_not_by_a_second_frame(clean_and_lossy):
    clean, lossy, _ = clean_and_lossy
    # a lost answer makes the simulator re-send the same sample; the autopilot must not run that frame again
    assert lossy["link_stats"]["duplicates_answered"] > 0
    assert lossy["frames"] == clean["frames"]
