"""ESTIMATOR_STATUS end to end: a pymavlink ground station on `auv-autopilot --gcs udpout:` (a real UDP
socket) during a real two-process lockstep run in sensor mode reads the filter's health and accuracy, and
they are the run's own (frames.csv)."""
import csv
import math

import pytest

from gcs_session import GcsSession, mavlink

from hil_sim.sensor_presets import SURVEY

pytestmark = pytest.mark.slow

GOOD = (mavlink.ESTIMATOR_ATTITUDE | mavlink.ESTIMATOR_VELOCITY_HORIZ | mavlink.ESTIMATOR_VELOCITY_VERT
        | mavlink.ESTIMATOR_POS_HORIZ_REL | mavlink.ESTIMATOR_POS_HORIZ_ABS | mavlink.ESTIMATOR_POS_VERT_ABS)


def test_a_ground_station_reads_the_filters_status_once_a_second_of_its_clock(tmp_path):
    with GcsSession(tmp_path, scenario="paper-current", duration_s=20.0, sensors=SURVEY) as s:
        while s.running:
            s.drain(0.1)
    got = s.messages("ESTIMATOR_STATUS")
    # lockstep: the service's clock is the samples' time (wall time while they do not come, so a slow
    # start-up on a loaded machine costs the first few seconds): at most 1 Hz of it over 20 s
    assert 5 <= len(got) <= 21
    assert all(m.get_srcSystem() == 1 and m.get_srcComponent() == 1 for m in got)
    assert all(m.flags & GOOD == GOOD for m in got)
    # its time_usec is the service's clock: every other 500 ms frame, never faster
    steps = sorted(b.time_usec - a.time_usec for a, b in zip(got, got[1:]))
    assert steps[0] >= 750_000 and steps[len(steps) // 2] == 1_000_000, steps
    with open(tmp_path / "frames.csv") as fh:
        sigmas = [float(row["nav_pos_sigma_m"]) for row in csv.DictReader(fh)]
    # each reported horizontal accuracy is sqrt(2) x one frame's per-axis one-sigma (float32 on the wire)
    for m in got:
        assert 0.05 < m.pos_horiz_accuracy < 5.0
        assert min(abs(m.pos_horiz_accuracy - math.sqrt(2.0) * sig) for sig in sigmas) < 1e-5
        assert 0.0 < m.pos_vert_accuracy < 0.05          # survey depth sensor: 0.01 m
