"""The paper mission in 2 kn (1.03 m/s, 69 % of the cruise speed), flown closed-loop against the full plant with
the default heading law (closing rate, GUID_LAW 3) and scored from truth (hil_sim/mission_scores.py)."""
import dataclasses
import functools
import math

import pytest

from hil_sim.run_folder import mission_scores
from hil_sim.run_inproc import AutopilotSetup, run_inproc
from hil_sim.scenario import KNOT_M_S, load_scenario

pytestmark = pytest.mark.slow


@functools.cache
def flown(toward_deg: float):
    sc = dataclasses.replace(load_scenario("paper"), current_speed_m_s=2.0 * KNOT_M_S,
                             current_toward_rad=math.radians(toward_deg), time_limit_s=2500.0)
    rec = run_inproc(sc, AutopilotSetup())
    return mission_scores(rec, rec.frames.as_dict(), rec.mission_complete)


def test_a_2_kn_current_setting_toward_the_first_leg_is_held_within_1_m_on_every_leg():
    # toward 270: the current sets the vehicle (30 m right of AB) onto AB and across it; measured 0.16/0.00/0.03
    s = flown(270.0)
    assert s["complete"] and s["all_passed"]
    assert [leg["settled_xtrack_rms_m"] <= 1.0 for leg in s["legs"]] == [True, True, True]
    assert s["time_ratio"] <= 1.2

