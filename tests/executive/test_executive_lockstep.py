"""Lockstep: frames are released by the simulation clock (the simulator's time stamps), exactly once."""
import pytest

from firmware_iface.platform.clocks import LockstepSleepError, PerfCounter, SimClock
from autopilot.executive import Executive, Task
from executive_helpers import MS, Recorder

T = 500 * MS


def _lockstep(t0_ns=None, period_ns=T):
    sim = SimClock()
    rec = Recorder(sim)
    slack_rec = Recorder(sim)
    table = [Task("control", 1, 100_000, rec), Task("telemetry", 1, 100_000, slack_rec, slack=True)]
    return Executive(table, sim, PerfCounter(), period_ns, t0_ns=t0_ns), sim, rec, slack_rec


def _feed(ex, sim, times_ns):
    ran = []
    for t in times_ns:
        sim.set_time_ns(t)
        k = ex.on_time(t)
        if k is not None:
            ran.append((k, t))
    return ran


def test_a_100_hz_simulation_releases_frame_k_at_exactly_k_times_500_ms():
    ex, sim, rec, _ = _lockstep()
    ran = _feed(ex, sim, range(0, 5_000 * MS + 1, 10 * MS))
    assert ran == [(k, k * T) for k in range(11)]
    assert rec.runs == [(k, k * T, k * T) for k in range(11)]
    snap = ex.stats_snapshot()
    assert (snap["jitter_us"]["max"], snap["overruns"], snap["skips"]) == (0.0, 0, 0)


def test_a_repeated_time_stamp_runs_nothing_so_a_resent_sample_never_runs_a_frame_twice():
    ex, sim, rec, _ = _lockstep()
    ran = _feed(ex, sim, [0, 0, 10 * MS, T, T, T, T + 10 * MS])
    assert ran == [(0, 0), (1, T)]
    assert rec.frames == [0, 1]


def test_steps_that_do_not_divide_the_frame_release_at_the_first_stamp_past_it_without_drift():
    ex, sim, rec, _ = _lockstep()
    ran = _feed(ex, sim, range(0, 3_001 * MS, 30 * MS))  # 30 ms steps: 510, 1020, 1500, 2010 ...
    assert ran == [(0, 0), (1, 510 * MS), (2, 1_020 * MS), (3, 1_500 * MS), (4, 2_010 * MS),
                   (5, 2_520 * MS), (6, 3_000 * MS)]
    assert [release for _, release, _ in rec.runs] == [k * T for k in range(7)]
    assert ex.stats_snapshot()["jitter_us"]["max"] == 20_000.0


def test_a_jump_over_several_releases_runs_the_latest_due_frame_and_counts_the_skips():
    ex, sim, rec, _ = _lockstep()
    ran = _feed(ex, sim, [0, 1_700 * MS, 2_000 * MS])
    assert ran == [(0, 0), (3, 1_700 * MS), (4, 2_000 * MS)]
    assert ex.skips == 2


def test_an_older_time_stamp_is_refused_and_counted_by_clock_and_executive():
    ex, sim, rec, _ = _lockstep()
    _feed(ex, sim, [0, T])
    assert sim.set_time_ns(T - 1) is False
    assert ex.on_time(T - 1) is None
    assert (sim.rejected, ex.time_rejections, sim.now_ns()) == (1, 1, T)
    assert ex.on_time(2 * T) == 2


def test_time_does_not_pass_inside_a_lockstep_frame_so_slack_work_always_fits():
    ex, sim, rec, slack = _lockstep(period_ns=200 * MS)
    _feed(ex, sim, range(0, 2_000 * MS + 1, 10 * MS))
    assert slack.frames == rec.frames == list(range(11))
    assert ex.overruns == 0


def test_the_first_time_stamp_is_frame_0_unless_t0_is_given():
    ex, sim, rec, _ = _lockstep(t0_ns=250 * MS)
    ran = _feed(ex, sim, range(0, 1_300 * MS, 10 * MS))
    assert ran == [(0, 250 * MS), (1, 750 * MS), (2, 1_250 * MS)]


def test_sleeping_on_the_simulation_clock_is_an_error():
    ex, sim, _, _ = _lockstep(t0_ns=0)
    with pytest.raises(LockstepSleepError, match="tick"):
        ex.run(2)


@pytest.mark.parametrize("bad", [1.5, "0", None, True])
def test_a_time_stamp_that_is_not_integer_ns_is_a_type_error(bad):
    ex, sim, _, _ = _lockstep()
    with pytest.raises(TypeError):
        ex.on_time(bad)
    with pytest.raises(TypeError):
        sim.set_time_ns(bad)
