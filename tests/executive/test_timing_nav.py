"""The navigation timing of `auv-hil bench timing`: a recorded mems flight replayed through the firmware's
navigation task and frame, in both arithmetics (behaviour only; the figures are the bench's)."""
from time import perf_counter_ns

import pytest

from autopilot.nav.samples import AhrsSample, DepthSample, DvlSample, FixSample
from hil_sim.bench.timing_nav import record_batches, time_with_navigation

FRAMES = 40


@pytest.fixture(scope="module")
def recorded():
    return record_batches(FRAMES)


def test_the_recorded_flight_brings_every_sensor_at_the_mems_rates(recorded):
    batches, _build = recorded
    assert len(batches) == FRAMES
    kinds = [type(s) for b in batches for s in b]
    # 20 s: AHRS 20 Hz, depth 10 Hz, DVL 5 Hz (+ the t = 0 samples), the launch GPS fix and USBL fixes
    assert kinds.count(AhrsSample) == 20 * (FRAMES - 1) // 2 + 1
    assert kinds.count(DepthSample) == 10 * (FRAMES - 1) // 2 + 1
    assert kinds.count(DvlSample) == 5 * (FRAMES - 1) // 2 + 1
    assert kinds.count(FixSample) >= 3
    # frame 0 holds only the t = 0 samples; the others about 18
    assert all(16 <= len(b) <= 19 for b in batches[1:])


@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_the_replay_runs_the_filter_and_the_laws_in_every_frame(recorded, arith):
    batches, build = recorded
    r = time_with_navigation(batches, build, arith, perf_counter_ns)
    assert r["frames"] == FRAMES and r["laws_ran"] == FRAMES and r["nav_failsafe_frames"] == 0
    assert 0 < r["navigation_only"]["p50"] <= r["p50"] <= r["p99"] <= r["max"]
    assert 17 <= r["samples_per_frame"] <= 18
