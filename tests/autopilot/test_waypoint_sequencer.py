"""Waypoint capture by sphere and by plane, leg switching, and the end of the mission."""
import pytest

from autopilot.arith import FIXED, FLOAT
from autopilot.track_geometry import leg_geometry, track_errors
from autopilot.waypoints import SequencerState, initial_sequencer_state, make_sequencer_params, sequencer_step

A, B, C = (0.0, 0.0, 5.0), (300.0, 0.0, 30.0), (300.0, 300.0, 40.0)


def step(capture, point, ar=FLOAT, state=None, radius=10.0, leg_count=2, leg=(A, B)):
    p = make_sequencer_params(ar, radius, capture, leg_count)
    g = leg_geometry(ar, *leg)
    pos = tuple(ar.num(v) for v in point)
    s = state or initial_sequencer_state()
    return sequencer_step(p, s, g, track_errors(g, *pos), *pos)


@pytest.mark.parametrize("ar", [FLOAT, FIXED], ids=["float", "fixed"])
@pytest.mark.parametrize("capture, point, captured", [
    ("sphere", (295.0, 5.0, 29.0), True),      # 7.1 m from B, still before B's plane
    ("plane", (295.0, 5.0, 29.0), False),
    ("either", (295.0, 5.0, 29.0), True),
    ("sphere", (305.0, 40.0, 30.0), False),    # beyond B's plane but 40 m off: missed the sphere
    ("plane", (305.0, 40.0, 30.0), True),
    ("either", (305.0, 40.0, 30.0), True),
    ("sphere", (291.0, 0.0, 30.0), True),      # 9 m: inside the 10 m sphere
    ("sphere", (289.0, 0.0, 30.0), False),     # 11 m: outside
    ("either", (150.0, 0.0, 17.5), False),     # half way
    ("either", (-5000.0, 9000.0, 5.0), False),  # far away: no overflow in fixed point
])
def test_capture_by_sphere_plane_or_either(ar, capture, point, captured):
    state, info = step(capture, point, ar)
    assert (info.reached_index == 1) == captured
    assert state.leg_index == (1 if captured else 0)


def test_capture_switches_to_the_next_leg_and_reports_the_waypoint_index():
    state, info = step("either", (299.0, 0.0, 30.0), leg_count=3)
    assert (state.leg_index, info.reached_index, state.mission_complete) == (1, 1, False)
    state, info = step("either", (300.0, 299.0, 40.0), state=state, leg_count=3, leg=(B, C))
    assert (state.leg_index, info.reached_index) == (2, 2)


def test_capturing_the_last_waypoint_completes_the_mission():
    state, info = step("either", (300.0, 299.0, 40.0), state=SequencerState(1, False), leg_count=2, leg=(B, C))
    assert info.reached_index == 2 and state.mission_complete and state.leg_index == 1


def test_nothing_more_is_captured_after_the_mission_is_complete():
    done = SequencerState(1, True)
    state, info = step("either", (300.0, 300.0, 40.0), state=done, leg_count=2, leg=(B, C))
    assert state == done and info.reached_index == -1


def test_sphere_radius_is_a_parameter():
    assert step("sphere", (280.0, 0.0, 30.0), radius=25.0)[1].reached_index == 1
    assert step("sphere", (280.0, 0.0, 30.0), radius=15.0)[1].reached_index == -1


@pytest.mark.parametrize("capture", ["circle", 7, None])
def test_unknown_capture_mode_is_refused(capture):
    with pytest.raises(ValueError, match="capture mode"):
        make_sequencer_params(FLOAT, 10.0, capture, 2)
