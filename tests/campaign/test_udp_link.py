"""A `link = "udp"` case flies auv-sim and auv-autopilot over real UDP sockets and scores like in process."""
from __future__ import annotations

import math

import pytest

from hil_sim.campaign.cases import expand
from hil_sim.campaign.execute import run_case
from hil_sim.campaign.spec import load_spec

SPEC = """
name = "udp-sample"
scenario = "paper"
link = "{link}"
time_limit_s = 30
[factors]
current_kn = [1.5]
current_toward_deg = [20]
model_error_pct = [20]
seed = 5
"""


@pytest.mark.slow
def test_a_udp_case_with_model_error_matches_the_same_case_in_process(write_spec):
    (udp,) = expand(load_spec(write_spec(SPEC.format(link="udp"), "udp.toml")))
    (inproc,) = expand(load_spec(write_spec(SPEC.format(link="inproc"), "inproc.toml")))
    assert udp.case != inproc.case and udp.seed == inproc.seed          # same draw of the model error
    over_udp, in_process = run_case(udp), run_case(inproc)
    assert over_udp["status"] == "ok", over_udp["error"]
    for key in ("worst_xtrack_max_abs_m", "worst_vtrack_max_abs_m", "sim_time_s"):
        # the simulator process logs its truth with 7 significant digits
        assert math.isclose(over_udp[key], in_process[key], rel_tol=1e-5), key
    assert over_udp["rudder_reversals_per_min"] == in_process["rudder_reversals_per_min"]
