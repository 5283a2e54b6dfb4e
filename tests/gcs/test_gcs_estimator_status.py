"""ESTIMATOR_STATUS: the navigation filter's health flags and accuracy as a ground station reads them
(builder field by field, then the service's rate and its silence without a filter)."""
import math
from dataclasses import replace

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.nav.estimate import NavEstimate
from autopilot.nav.health import AHRS_LOST, DEPTH_LOST, DIVERGED, DVL_LOST, FIX_LOST, NOT_READY
from firmware_iface.gcs_telemetry import estimator_flags, estimator_status_message
from gcs_helpers import COMMAND, Bench, decoded, frame_info, nav_sample

A = mavlink
ATT = A.ESTIMATOR_ATTITUDE
VEL = A.ESTIMATOR_VELOCITY_HORIZ | A.ESTIMATOR_VELOCITY_VERT
REL = A.ESTIMATOR_POS_HORIZ_REL | A.ESTIMATOR_PRED_POS_HORIZ_REL
ABS = A.ESTIMATOR_POS_HORIZ_ABS | A.ESTIMATOR_PRED_POS_HORIZ_ABS
VERT = A.ESTIMATOR_POS_VERT_ABS

ESTIMATE = NavEstimate(t_us=5_000_000, north_m=10.0, east_m=20.0, depth_m=30.0, heading_rad=0.1, vn_m_s=1.4,
                       ve_m_s=0.3, vd_m_s=0.0, current_n_m_s=0.7, current_e_m_s=0.26, pos_var_m2=0.18,
                       current_var_m2_s2=1e-4, flags=0, fixes_accepted=3, fixes_rejected=0, fixes_late=0,
                       bottom_rejected=0, depth_rejected=0)


@pytest.mark.parametrize("nav_flags, expected", [
    (0, ATT | VEL | REL | ABS | VERT),
    (NOT_READY, 0),
    (NOT_READY | AHRS_LOST, 0),
    (AHRS_LOST, VERT),                         # no attitude: body DVL velocity cannot be rotated
    (DVL_LOST, ATT | VERT),
    (FIX_LOST, ATT | VEL | REL | VERT),        # dead reckoning: relative position only
    (DIVERGED, ATT | VEL | VERT),
    (DEPTH_LOST, ATT | VEL | REL | ABS),
    (DVL_LOST | DEPTH_LOST | FIX_LOST, ATT),
])
def test_health_flags_map_to_estimator_flags(nav_flags, expected):
    assert estimator_flags(nav_flags) == expected


def test_a_refused_fix_reads_as_a_gps_glitch():
    assert estimator_flags(0, fix_rejected=True) == ATT | VEL | REL | ABS | VERT | A.ESTIMATOR_GPS_GLITCH


def test_accuracies_are_the_horizontal_radius_and_the_depth_sigma():
    msg = decoded(estimator_status_message(1_234_567, ESTIMATE, 0.015), (1, 1))
    assert msg.time_usec == 1_234_567
    assert msg.pos_horiz_accuracy == pytest.approx(math.sqrt(2 * 0.18), rel=1e-6)
    assert msg.pos_vert_accuracy == pytest.approx(0.015, rel=1e-6)
    assert msg.flags == ATT | VEL | REL | ABS | VERT
    assert (msg.vel_ratio, msg.pos_horiz_ratio, msg.pos_vert_ratio) == (0.0, 0.0, 0.0)


def test_a_non_finite_variance_goes_out_as_nan_not_an_error():
    msg = decoded(estimator_status_message(0, replace(ESTIMATE, pos_var_m2=math.nan), math.inf), (1, 1))
    assert math.isnan(msg.pos_horiz_accuracy) and math.isnan(msg.pos_vert_accuracy)


def _estimator_messages(bench, frames, estimate_for):
    got = []
    for k in range(frames):
        bench.now_us += 500_000
        bench.service.publish(bench.now_us, nav_sample(), frame_info(), COMMAND, estimate=estimate_for(k),
                              depth_sigma_m=0.01)
        got += [m for m in bench.gcs.poll() if m.get_type() == "ESTIMATOR_STATUS"]
    return got


def test_the_service_sends_it_at_1_hz_while_the_filter_runs():
    got = _estimator_messages(Bench.make(), 10, lambda k: ESTIMATE)
    assert len(got) == 5
    assert [m.time_usec for m in got] == [got[0].time_usec + 1_000_000 * i for i in range(5)]


def test_no_filter_no_estimator_status():
    assert _estimator_messages(Bench.make(), 10, lambda k: None) == []


def test_gps_glitch_is_raised_once_per_report_with_new_refusals():
    counts = [0, 0, 1, 1, 1, 1, 3, 3]       # fixes_rejected seen at each frame; reports at frames 0, 2, 4, 6
    got = _estimator_messages(Bench.make(), 8, lambda k: replace(ESTIMATE, fixes_rejected=counts[k]))
    assert [bool(m.flags & A.ESTIMATOR_GPS_GLITCH) for m in got] == [False, True, False, True]
