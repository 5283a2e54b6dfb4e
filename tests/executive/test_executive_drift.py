"""Fake clock: a million frames with wake-up jitter and a 1/3 s period stay exactly on the grid."""
import pytest
from fractions import Fraction

from firmware_iface.platform.clocks import FakeClock
from autopilot.executive import Executive, Task, period_for_rate_hz
from executive_helpers import MS

N_FRAMES = 1_000_000


def _checker(clock, t0_ns, period: Fraction, latency):
    """A task that counts frames whose start is not release + scripted latency (no allocation)."""
    num, den = period.numerator, period.denominator
    state = {"bad": 0, "last_start": None}

    def check(frame, release_ns):
        start = clock.now_ns()
        if release_ns != t0_ns + (frame * num) // den or start != release_ns + latency(frame):
            state["bad"] += 1
        state["last_start"] = start

    return check, state


@pytest.mark.slow
def test_a_million_frames_at_500_ms_do_not_drift_by_a_nanosecond():
    t0 = 7 * MS
    latency = lambda n: (n % 7) * 1_000  # noqa: E731  0..6 µs of wake-up jitter, never accumulated
    clock = FakeClock(t_ns=0, wake_latency_ns=latency)
    check, state = _checker(clock, t0, Fraction(500 * MS), latency)
    ex = Executive([Task("work", 1, 1_000, clock.task(300_000, check))], clock, clock, 500 * MS, t0_ns=t0)
    assert ex.run(N_FRAMES) == N_FRAMES
    assert state["bad"] == 0
    assert state["last_start"] == t0 + (N_FRAMES - 1) * 500 * MS + latency(N_FRAMES - 1)
    snap = ex.stats_snapshot()
    assert (snap["frames"], snap["overruns"], snap["skips"]) == (N_FRAMES, 0, 0)
    assert snap["jitter_us"]["max"] == 6.0


def test_a_third_of_a_second_period_lands_on_whole_seconds_every_third_frame():
    # An integer period of 333_333_333 ns would lose 1 ns every 3 frames (333 µs per million).
    clock = FakeClock()
    period = period_for_rate_hz(3)
    check, state = _checker(clock, 0, period, lambda n: 0)
    ex = Executive([Task("work", 1, 1_000, check)], clock, clock, period, t0_ns=0)
    ex.run(300_001)
    assert state["bad"] == 0
    assert state["last_start"] == 100_000 * 1_000_000_000  # frame 300000 at exactly 100000 s
