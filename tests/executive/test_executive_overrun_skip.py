"""Fake clock: an overrun is counted, the releases it covered are skipped (never replayed), and the
next frame runs on the original grid."""
import pytest

from firmware_iface.platform.clocks import FakeClock
from autopilot.executive import Executive, Task
from executive_helpers import MS, fake_executive

T = 100 * MS


@pytest.mark.parametrize("cost_in_frame_3_ms, frames_run, overruns, skips", [
    # cost   frames that run (10 releases' worth)           overruns skips
    (50,     [0, 1, 2, 3, 4, 5, 6, 7, 8, 9],                0,       0),
    (100,    [0, 1, 2, 3, 4, 5, 6, 7, 8, 9],                0,       0),  # ends at the release: on time
    (101,    [0, 1, 2, 3, 5, 6, 7, 8, 9, 10],               1,       1),
    (250,    [0, 1, 2, 3, 6, 7, 8, 9, 10, 11],              1,       2),  # ends at 550 ms: 4 and 5 skipped
    (300,    [0, 1, 2, 3, 6, 7, 8, 9, 10, 11],              1,       2),  # ends exactly at release 6
])
def test_a_long_frame_is_an_overrun_and_the_missed_releases_are_skipped(
        cost_in_frame_3_ms, frames_run, overruns, skips):
    ex, clock, rec = fake_executive(cost_ns=lambda k: cost_in_frame_3_ms * MS if k == 3 else MS,
                                    period_ns=T)
    ex.run(10)
    assert rec.frames == frames_run
    assert (ex.overruns, ex.skips) == (overruns, skips)
    # every frame that ran started exactly at its own release on the original grid: no burst
    assert all(start == release == k * T for k, release, start in rec.runs)


def test_frames_plus_skips_account_for_every_release():
    ex, clock, rec = fake_executive(cost_ns=lambda k: 350 * MS if k % 10 == 5 else MS, period_ns=T)
    ex.run(50)
    assert ex.frames + ex.skips == ex.next_frame
    assert ex.skips == 3 * ex.overruns


def test_the_overrun_is_explained_by_frame_lateness_and_longest_task():
    clock = FakeClock()
    table = [
        Task("latch", 1, 1_000, clock.task(MS)),
        Task("control", 1, 20_000, clock.task(lambda k: 130 * MS if k == 2 else 2 * MS)),
        Task("write", 1, 1_000, clock.task(MS)),
    ]
    ex = Executive(table, clock, clock, T, t0_ns=0)
    ex.run(5)
    (overrun,) = ex.stats_snapshot()["recent_overruns"]
    # frame 2 started at 200 ms and took 1 + 130 + 1 ms: it ended 32 ms after the 300 ms release
    assert overrun == {"frame": 2, "late_us": 32_000.0, "longest_task": "control", "longest_us": 130_000.0}


def test_a_late_wake_up_skips_the_missed_releases_and_runs_only_the_latest_due():
    # the third sleep (towards frame 2) wakes 250 ms late, at 450 ms
    ex, clock, rec = fake_executive(period_ns=T, latency_ns=lambda n: 250 * MS if n == 1 else 0)
    ex.run(5)
    assert [(k, start) for k, _, start in rec.runs] == \
        [(0, 0), (1, 100 * MS), (4, 450 * MS), (5, 500 * MS), (6, 600 * MS)]
    assert (ex.overruns, ex.skips) == (0, 2)
    assert ex.stats_snapshot()["jitter_us"]["max"] == 50_000.0  # frame 4 ran 50 ms after its release


def test_a_skipped_frame_writes_no_output_so_the_actuators_hold():
    clock = FakeClock()
    actuator = {"written_in_frame": None, "writes": 0}

    def write(frame, release_ns):
        actuator["written_in_frame"] = frame
        actuator["writes"] += 1

    seen_during_gap = []
    table = [
        Task("control", 1, 90_000, clock.task(lambda k: 180 * MS if k == 1 else MS)),
        Task("write", 1, 1_000, write),
    ]
    ex = Executive(table, clock, clock, T, t0_ns=0)
    ex.run(2)  # frames 0 and 1; frame 1 ends at 281 ms, so release 2 is skipped
    seen_during_gap.append(actuator["written_in_frame"])
    clock.advance_ns(290 * MS - clock.now_ns())  # inside frame 2's slot, before frame 3
    seen_during_gap.append(actuator["written_in_frame"])
    ex.run(1)
    assert seen_during_gap == [1, 1]  # the value of the last frame that ran is held
    assert actuator == {"written_in_frame": 3, "writes": 3}
    assert ex.skips == 1


def test_slack_tasks_are_shed_when_their_budget_no_longer_fits_and_critical_ones_are_not():
    clock = FakeClock()
    table = [
        Task("control", 1, 60_000, clock.task(lambda k: 60 * MS if k == 1 else 10 * MS)),
        Task("telemetry", 1, 30_000, clock.task(MS), slack=True),  # fits only if 30 ms remain
        Task("housekeeping", 1, 5_000, clock.task(MS), slack=True),
    ]
    ex = Executive(table, clock, clock, T, t0_ns=0)
    ex.run(3)
    tasks = ex.stats_snapshot()["tasks"]
    # frame 1: control ends at 160 ms; telemetry needs 30 ms before 200 ms: fits (160+30 <= 200)
    assert (tasks["telemetry"]["runs"], tasks["telemetry"]["shed"]) == (3, 0)
    ex2 = Executive([
        Task("control", 1, 80_000, clock.task(lambda k: 75 * MS if k == 1 else 10 * MS)),
        Task("telemetry", 1, 30_000, clock.task(MS), slack=True),
        Task("housekeeping", 1, 5_000, clock.task(MS), slack=True),
    ], clock, clock, T)
    ex2.run(3)
    tasks = ex2.stats_snapshot()["tasks"]
    assert (tasks["control"]["runs"], tasks["control"]["shed"]) == (3, 0)
    assert (tasks["telemetry"]["runs"], tasks["telemetry"]["shed"]) == (2, 1)
    assert (tasks["housekeeping"]["runs"], tasks["housekeeping"]["shed"]) == (3, 0)
    assert ex2.overruns == 0
