"""NAV_LOITER_TIME in a current, closed loop in simulated time (hil_sim.run_inproc), scored from the plant's TRUE
state by `auv-hil bench loiter`'s scorer: once on its circle the vehicle stays within a few metres of it for the
loiter time, and the circle does not drift with the current (the full-rudder circle this replaced drifted 153 m
from the waypoint in 1 kn over 300 s)."""
import pytest

from autopilot.loiter import LOITER_RADIUS_FACTOR
from autopilot.params import ParamSet
from hil_sim.bench.loiter import B_NED, fly_loiter, loiter_mission, score_loiter
from hil_sim.run_inproc import AutopilotSetup

pytestmark = pytest.mark.slow

LOITER_S = 300.0
RADIUS_M = LOITER_RADIUS_FACTOR * ParamSet.default()["WP_TURN_R_M"]
JOIN_WITHIN_S = 150.0      # the entry from the centre (measured 101 s in 1 kn across the entry)
HELD_BAND_M = 3.0          # "a few metres" (measured 1.28 m)
CENTRE_TOLERANCE_M = 2.0   # measured 0.45 m


def test_a_loiter_in_one_knot_across_holds_its_circle_about_the_waypoint(tmp_path):
    record = fly_loiter(loiter_mission(tmp_path, LOITER_S), 1.0, 90.0, AutopilotSetup())
    assert record.mission_complete                      # the loiter ended and C was reached
    s = score_loiter(record, B_NED, RADIUS_M, LOITER_S)
    assert s["next_capture_after_s"] >= LOITER_S         # it circled the whole time before going on
    assert s["joined"] and s["join_s"] <= JOIN_WITHIN_S, s
    assert s["held_s"] >= LOITER_S - JOIN_WITHIN_S
    assert s["held_max_m"] <= HELD_BAND_M, s
    assert s["centre_off_m"] <= CENTRE_TOLERANCE_M and abs(s["fitted_radius_m"] - RADIUS_M) <= HELD_BAND_M, s
    assert s["held_depth_err_max_m"] <= 0.5
    print(s)
