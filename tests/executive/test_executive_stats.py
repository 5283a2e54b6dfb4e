"""The fixed-size statistics: histogram bins and percentiles, the overrun ring, the snapshot."""
import json
import tracemalloc

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from firmware_iface.platform.clocks import FakeClock
from autopilot.executive import Executive, Task
from autopilot.timing_stats import LogHistogram, OverrunLog, bin_index, bin_upper_edge
from executive_helpers import MS, fake_executive


@pytest.mark.parametrize("value, index, upper", [
    (0, 0, 0),
    (255, 255, 255),
    (256, 256, 257),          # first 2-wide bin
    (511, 383, 511),
    (512, 384, 515),          # first 4-wide bin
    (1_000_000, 1780, 1_003_519),
])
def test_bins_are_exact_below_256_then_128_per_octave(value, index, upper):
    assert bin_index(value) == index
    assert bin_upper_edge(index) == upper


@given(st.integers(min_value=0, max_value=(1 << 40) - 1))
def test_every_value_lies_in_its_bin_and_the_bin_is_at_most_0_8_percent_wide(value):
    index = bin_index(value)
    upper = bin_upper_edge(index)
    lower = bin_upper_edge(index - 1) + 1 if index else 0
    assert lower <= value <= upper
    assert upper - lower + 1 <= max(1, value / 128 + 1)


@settings(max_examples=60)
@given(st.lists(st.integers(min_value=0, max_value=10**9), min_size=1, max_size=300),
       st.sampled_from([0.0, 0.5, 0.9, 0.99, 1.0]))
def test_a_percentile_is_never_below_the_exact_one_and_at_most_0_8_percent_above(samples, fraction):
    hist = LogHistogram()
    for s in samples:
        hist.record(s)
    ordered = sorted(samples)
    rank = max(1, -(-(round(fraction * 1_000_000) * len(samples)) // 1_000_000))
    exact = ordered[rank - 1]
    (got,) = hist.percentiles((fraction,))
    assert exact <= got <= max(exact + 1, exact * (1 + 1 / 128))
    assert hist.max == ordered[-1]


def test_seven_tenths_of_ten_samples_is_the_seventh():
    hist = LogHistogram()
    for s in range(1, 11):
        hist.record(s)
    assert hist.percentiles((0.7, 0.5, 1.0)) == (7, 5, 10)


def test_an_empty_histogram_reads_zero_and_a_negative_sample_is_refused():
    hist = LogHistogram()
    assert hist.percentiles((0.5, 0.99)) == (0, 0)
    with pytest.raises(ValueError, match=">= 0"):
        hist.record(-1)


def test_samples_beyond_the_range_are_counted_as_overflow_with_the_exact_max_kept():
    hist = LogHistogram(max_bits=20)
    hist.record(5)
    hist.record(10**9)
    assert (hist.overflow, hist.max, hist.count) == (1, 10**9, 2)
    assert hist.percentiles((1.0,)) == (10**9,)


def test_the_overrun_log_keeps_the_most_recent_entries_oldest_first():
    log = OverrunLog(size=3)
    for frame in range(5):
        log.add(frame, frame * 10, 0, 1)
    assert [e[0] for e in log.entries()] == [2, 3, 4]
    assert log.total == 5


def test_the_snapshot_is_plain_json_with_the_keys_telemetry_and_metrics_need():
    ex, clock, _ = fake_executive(cost_ns=lambda k: 150 * MS if k == 2 else MS, period_ns=100 * MS)
    ex.run(5)
    snap = json.loads(json.dumps(ex.stats_snapshot()))
    assert {"frames", "overruns", "skips", "jitter_us", "tasks"} <= set(snap)
    assert set(snap["jitter_us"]) == {"p50", "p99", "max"}
    assert {"p50_us", "max_us", "over_budget"} <= set(snap["tasks"]["work"])
    assert (snap["frames"], snap["overruns"], snap["skips"]) == (5, 1, 1)


@pytest.mark.slow
def test_running_frames_does_not_grow_memory():
    clock = FakeClock()
    table = [Task("control", 1, 1_000, clock.task(lambda k: (k % 13) * 10_000)),
             Task("telemetry", 3, 1_000, clock.task(5_000), slack=True)]
    ex = Executive(table, clock, clock, 100 * MS, t0_ns=0)
    ex.run(2_000)  # warm everything up first
    tracemalloc.start()
    try:
        before, _ = tracemalloc.get_traced_memory()
        ex.run(20_000)
        after, _ = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert after - before < 2_000  # bytes: nothing per frame (a few stray ints at most)


def test_the_frame_trace_keeps_release_start_and_finish_of_the_last_frames():
    clock = FakeClock(wake_latency_ns=lambda n: n * 1_000)  # frame k (k >= 1) wakes (k-1) µs late
    ex = Executive([Task("work", 1, 5_000, clock.task(2 * MS))], clock, clock, 100 * MS, t0_ns=0,
                   trace_size=3)
    ex.run(5)
    starts = {k: k * 100 * MS + (k - 1) * 1_000 for k in (2, 3, 4)}
    assert ex.trace() == [(k, k * 100 * MS, starts[k], starts[k] + 2 * MS) for k in (2, 3, 4)]


def test_without_a_trace_size_there_is_no_trace():
    ex, _, _ = fake_executive()
    ex.run(3)
    assert ex.trace() == []
