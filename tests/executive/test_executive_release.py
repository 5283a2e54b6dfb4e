"""Fake clock: frames are released exactly at t0 + k*T, in table order, at their task rates."""
from fractions import Fraction

import pytest

from firmware_iface.platform.clocks import FakeClock
from autopilot.executive import Executive, Task, period_for_rate_hz
from executive_helpers import MS, US, Recorder, fake_executive


def test_frame_k_starts_exactly_at_t0_plus_k_periods():
    ex, clock, rec = fake_executive(cost_ns=3 * MS, period_ns=500 * MS, t0_ns=1_000 * MS)
    assert ex.run(6) == 6
    assert rec.runs == [(k, 1_000 * MS + k * 500 * MS, 1_000 * MS + k * 500 * MS) for k in range(6)]
    assert ex.stats_snapshot()["jitter_us"] == {"p50": 0.0, "p99": 0.0, "max": 0.0}


def test_release_of_a_fractional_period_is_floor_of_k_times_the_exact_period():
    clock = FakeClock()
    rec = Recorder(clock)
    ex = Executive([Task("work", 1, 1_000, rec)], clock, clock, period_for_rate_hz(3), t0_ns=0)
    ex.run(7)
    assert [release for _, release, _ in rec.runs] == \
        [0, 333_333_333, 666_666_666, 1_000_000_000, 1_333_333_333, 1_666_666_666, 2_000_000_000]


def test_wake_up_latency_is_jitter_and_does_not_move_later_releases():
    latencies = [0, 7 * US, 2 * US, 40 * US, 0, 1 * US]
    ex, clock, rec = fake_executive(period_ns=500 * MS, latency_ns=lambda n: latencies[n])
    ex.start(10 * MS)
    ex.run(6)
    assert [start - release for _, release, start in rec.runs] == latencies
    assert [release for _, release, _ in rec.runs] == [10 * MS + k * 500 * MS for k in range(6)]
    assert ex.stats_snapshot()["jitter_us"]["max"] == 40.0


@pytest.mark.parametrize("stop, expected_frames", [
    ({"n_frames": 4}, [0, 1, 2, 3]),
    ({"until_ns": 300 * MS}, [0, 1, 2]),          # the release at 300 ms is not run
    ({"until_ns": 300 * MS + 1}, [0, 1, 2, 3]),
    ({"n_frames": 0}, []),
])
def test_run_stops_on_frame_count_or_before_the_release_at_until(stop, expected_frames):
    ex, clock, rec = fake_executive(period_ns=100 * MS)
    ex.run(**stop)
    assert rec.frames == expected_frames


def test_run_stops_when_should_stop_says_so_before_sleeping():
    ex, clock, rec = fake_executive(period_ns=100 * MS)
    ex.run(should_stop=lambda: len(rec.runs) >= 3)
    assert rec.frames == [0, 1, 2]
    assert clock.now_ns() == 200 * MS  # no sleep towards frame 3


def test_run_without_a_stop_condition_is_refused():
    ex, _, _ = fake_executive()
    with pytest.raises(ValueError, match="n_frames, until_ns or should_stop"):
        ex.run()


def test_a_second_run_continues_the_same_schedule():
    ex, clock, rec = fake_executive(period_ns=100 * MS)
    ex.run(2)
    clock.advance_ns(30 * MS)  # time passes between the calls, within frame 1
    ex.run(2)
    assert [(f, r) for f, r, _ in rec.runs] == [(k, k * 100 * MS) for k in range(4)]


def test_t0_is_taken_from_the_clock_at_the_first_run_when_not_given():
    clock = FakeClock(t_ns=123_456_789)
    rec = Recorder(clock)
    ex = Executive([Task("work", 1, 1_000, rec)], clock, clock, 100 * MS)
    ex.run(2)
    assert ex.t0_ns == 123_456_789
    assert rec.runs[1][1] == 123_456_789 + 100 * MS


def test_t0_cannot_move_once_frames_have_run():
    ex, _, _ = fake_executive()
    ex.run(1)
    with pytest.raises(RuntimeError, match="already run"):
        ex.start(5)


def test_tasks_run_in_table_order_at_their_period_and_offset():
    clock = FakeClock()
    order = []

    def task(name):
        return lambda frame, release: order.append((frame, name))

    table = [
        Task("latch", 1, 100, task("latch")),
        Task("guidance", 1, 100, task("guidance")),
        Task("control", 1, 100, task("control")),
        Task("write", 1, 100, task("write")),
        Task("telemetry", 2, 100, task("telemetry"), slack=True),
        Task("housekeeping", 4, 100, task("housekeeping"), offset_frames=1, slack=True),
    ]
    Executive(table, clock, clock, 500 * MS, t0_ns=0).run(6)
    critical = ["latch", "guidance", "control", "write"]
    assert order == [
        *[(0, n) for n in critical], (0, "telemetry"),
        *[(1, n) for n in critical], (1, "housekeeping"),
        *[(2, n) for n in critical], (2, "telemetry"),
        *[(3, n) for n in critical],
        *[(4, n) for n in critical], (4, "telemetry"),
        *[(5, n) for n in critical], (5, "housekeeping"),
    ]


def test_the_period_is_kept_exactly_as_a_fraction():
    clock = FakeClock()
    ex = Executive([Task("work", 1, 10, lambda f, r: None)], clock, clock, period_for_rate_hz(3))
    assert ex.period_ns == Fraction(1_000_000_000, 3)
    assert ex.stats_snapshot()["period_us"] == 333333.333
