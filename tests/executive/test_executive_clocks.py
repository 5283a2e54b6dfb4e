"""The clocks: fake time is exact and scriptable; the wall clock never wakes before the target."""
import time

import pytest

from firmware_iface.platform.clocks import FakeClock, PerfCounter, SimClock, WallClock
from executive_helpers import MS


def test_fake_sleep_jumps_to_the_target_plus_the_scripted_latency():
    clock = FakeClock(t_ns=100, wake_latency_ns=lambda n: [5, 0, 9][n])
    clock.sleep_until_ns(1_000)
    clock.sleep_until_ns(2_000)
    clock.sleep_until_ns(1_500)  # in the past: returns at once, no latency, not counted
    clock.sleep_until_ns(3_000)
    assert (clock.now_ns(), clock.perf_ns(), clock.sleeps) == (3_009, 3_009, 3)


def test_a_fake_task_shows_its_body_the_start_time_then_takes_its_cost():
    clock = FakeClock(t_ns=50)
    seen = []
    run = clock.task(lambda frame: frame * 100, lambda frame, release: seen.append(clock.now_ns()))
    run(3, 0)
    run(1, 0)
    assert seen == [50, 350]
    assert clock.now_ns() == 450


@pytest.mark.parametrize("make", [
    lambda: FakeClock(wake_latency_ns=-1),
    lambda: FakeClock().advance_ns(-5),
    lambda: FakeClock().task(-1),
    lambda: WallClock(spin_ns=-1),
    lambda: WallClock(spin_ns=0.3),
])
def test_negative_or_non_integer_times_are_refused(make):
    with pytest.raises((ValueError, TypeError)):
        make()


def test_the_sim_clock_only_moves_forward():
    sim = SimClock(t_ns=10)
    assert sim.set_time_ns(10) is True  # a repeated stamp is fine (lockstep re-sends)
    assert sim.set_time_ns(20) is True
    assert sim.set_time_ns(15) is False
    assert (sim.now_ns(), sim.rejected) == (20, 1)


def test_the_wall_clock_never_returns_before_the_target_and_not_long_after():
    clock = WallClock(spin_ns=300_000)
    lates = []
    for _ in range(10):
        target = clock.now_ns() + 5 * MS
        clock.sleep_until_ns(target)
        lates.append(clock.now_ns() - target)
    assert min(lates) >= 0
    assert sorted(lates)[len(lates) // 2] < 2 * MS  # generous: the median wake-up


def test_the_wall_clock_is_the_monotonic_clock_and_perf_the_perf_counter():
    clock = WallClock()
    a = time.monotonic_ns()
    b = clock.now_ns()
    assert 0 <= b - a < 50 * MS
    assert abs(PerfCounter().perf_ns() - time.perf_counter_ns()) < 50 * MS
