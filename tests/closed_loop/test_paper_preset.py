"""What the paper's own constants (a vehicle other than ours) do when flown on the NPS AUV.

With sign(sigma) both surfaces bang between their limits (the paper's pitch law would be unstable as a linear
law on this vehicle); with the boundary layer the saturated switching term dominates and the mission is flown.
"""
import pytest

pytestmark = pytest.mark.slow


def test_paper_constants_with_sign_chatter_the_planes_between_their_limits(fly):
    _, m = fly("paper", gains="paper_bian_wang", overrides=(("SMC_FUNC", 0),))
    assert m["stern_reversals_per_min"] > 50
    assert m["rudder_reversals_per_min"] > 30
    assert m["saturation_fraction"] > 0.5


def test_paper_constants_with_the_boundary_layer_fly_the_mission(fly):
    _, m = fly("paper", gains="paper_bian_wang")
    assert m["all_reached"]
