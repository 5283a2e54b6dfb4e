"""Real clock: frames released near t0 + k*T with no cumulative drift, an injected slow task caught as
an overrun with the next release on schedule, and the same under a busy process on every core.

The machine is shared and virtual (the hypervisor sometimes stops it for tens of ms), so the bounds
are generous and robust: most frames near their release, every frame inside its own period, few
skips. The tight figures come from `auv-hil bench timing`, not from here.
"""
import os
import statistics
import time

import pytest

from firmware_iface.platform.clocks import WallClock
from autopilot.executive import Executive, Task, period_for_rate_hz
from hil_sim.bench.timing_load import CpuLoad

pytestmark = pytest.mark.slow

MS = 1_000_000


def _run_wall(rate_hz, seconds, slow_frame=None, slow_ns=0):
    """Run a two-task table on the wall clock; returns (executive, runs, slow {"t", "frame"})."""
    clock = WallClock()
    runs = []  # (frame, release, start)
    slow_finish = {}

    def record(frame, release_ns):
        runs.append((frame, release_ns, clock.now_ns()))

    def slow(frame, release_ns):
        # the first frame from slow_frame on (that one may itself be skipped by a machine stall)
        if slow_frame is not None and frame >= slow_frame and not slow_finish:
            time.sleep(slow_ns / 1e9)
            slow_finish["t"] = clock.now_ns()
            slow_finish["frame"] = frame

    period = period_for_rate_hz(rate_hz)
    ex = Executive([Task("record", 1, 1_000, record), Task("slow", 1, 5_000, slow)],
                   clock, clock, period, trace_size=4096)
    ex.start(clock.now_ns() + 5 * MS)
    ex.run(until_ns=ex.t0_ns + int(seconds * 1e9))
    return ex, runs, slow_finish


def _check_schedule(ex, runs, period_ns, median_bound_ns, skip_fraction):
    releases = ex.next_frame
    lates = [start - release for _, release, start in runs]
    # every release is exactly on the grid, and the executive started every frame inside its own period
    # (its own start stamp: a task's stamp can fall after a hypervisor stall that hit between the two)
    assert all(release == ex.t0_ns + (k * period_ns.numerator) // period_ns.denominator
               for k, release, _ in runs)
    trace = ex.trace()
    assert len(trace) == ex.frames
    assert all(0 <= start - release < period_ns for _, release, start, _ in trace)
    assert all(late >= 0 for late in lates)
    assert statistics.median(lates) < median_bound_ns
    assert ex.frames + ex.skips == releases
    assert ex.skips <= skip_fraction * releases
    return lates


def _check_no_drift(lates, bound_ns):
    # a relative-sleep loop would add each wake-up's overshoot: the lateness would grow with k
    third = max(1, len(lates) // 3)
    assert statistics.median(lates[-third:]) - statistics.median(lates[:third]) < bound_ns


def _check_slow_frame_caught(ex, runs, slow, period_ns, start_bound_ns):
    slow_frame, slow_finish = slow["frame"], slow["t"]
    assert ex.overruns >= 1
    assert slow_frame in [o["frame"] for o in ex.stats_snapshot()["recent_overruns"]]
    assert any(o["longest_task"] == "slow" for o in ex.stats_snapshot()["recent_overruns"])
    frames = [k for k, _, _ in runs]
    after = frames[frames.index(slow_frame) + 1]
    first_release_after_finish = -(-((slow_finish - ex.t0_ns) * period_ns.denominator)
                                   // period_ns.numerator)
    assert after in (first_release_after_finish, first_release_after_finish + 1)
    assert slow_frame + 1 not in frames  # the covered release was skipped, not run late
    k, release, start = runs[frames.index(slow_frame) + 1]
    assert start - release < start_bound_ns  # the next frame is on schedule (half a period)


def test_at_2_hz_frames_start_near_their_release_for_a_few_seconds():
    ex, runs, _ = _run_wall(2, 3.01)
    lates = _check_schedule(ex, runs, period_for_rate_hz(2), median_bound_ns=5 * MS, skip_fraction=0.25)
    assert len(runs) >= 5
    assert min(lates) >= 0


def test_at_50_hz_frames_start_near_their_release_without_cumulative_drift():
    ex, runs, _ = _run_wall(50, 3.0)
    lates = _check_schedule(ex, runs, period_for_rate_hz(50), median_bound_ns=2 * MS, skip_fraction=0.25)
    _check_no_drift(lates, 2 * MS)
    assert ex.frames >= 130


def test_an_injected_slow_task_is_an_overrun_and_the_next_release_is_on_schedule():
    period = period_for_rate_hz(50)
    ex, runs, slow = _run_wall(50, 1.0, slow_frame=20, slow_ns=30 * MS)
    _check_slow_frame_caught(ex, runs, slow, period, start_bound_ns=10 * MS)
    assert ex.stats_snapshot()["tasks"]["slow"]["over_budget"] >= 1


@pytest.fixture
def busy_cores():
    load = CpuLoad(max_seconds=60)
    load.start()
    pids = load.pids
    assert len(pids) == len(load.cpus)
    try:
        yield load
    finally:
        load.stop()
        time.sleep(0.05)
        for pid in pids:  # every worker is gone after stop
            with pytest.raises(ProcessLookupError):
                os.kill(pid, 0)


def test_under_load_at_2_hz_frames_still_start_near_their_release(busy_cores):
    ex, runs, _ = _run_wall(2, 2.01)
    _check_schedule(ex, runs, period_for_rate_hz(2), median_bound_ns=20 * MS, skip_fraction=0.25)
    assert len(runs) >= 4


def test_under_load_at_50_hz_no_drift_and_a_slow_task_is_still_caught(busy_cores):
    period = period_for_rate_hz(50)
    ex, runs, slow = _run_wall(50, 2.5, slow_frame=60, slow_ns=30 * MS)
    lates = _check_schedule(ex, runs, period, median_bound_ns=10 * MS, skip_fraction=0.25)
    _check_no_drift(lates, 10 * MS)
    _check_slow_frame_caught(ex, runs, slow, period, start_bound_ns=10 * MS)
