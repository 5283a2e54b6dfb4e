"""HIL_STATE_QUATERNION's lat/lon come from the one geodesy (autopilot.geo), wrapped at the antimeridian."""
import pytest

from firmware_iface.hil_contract import Home
from firmware_iface.hil_messages import decode_hil_state_quaternion, hil_state_quaternion_from_snapshot
from link_helpers import FakeSnapshot


def test_a_position_across_the_antimeridian_goes_on_the_wire_in_the_western_hemisphere():
    home = Home(lat_deg=36.80, lon_deg=179.999, alt_m=0.0)
    message = hil_state_quaternion_from_snapshot(FakeSnapshot(north_m=0.0, east_m=1000.0, depth_m=5.0), home)
    assert message.lon == pytest.approx(-1_799_898_000, abs=200)
    state, reason = decode_hil_state_quaternion(message, home)
    assert reason is None
    assert (state.north_m, state.east_m, state.depth_m) == pytest.approx((0.0, 1000.0, 5.0), abs=0.02)
