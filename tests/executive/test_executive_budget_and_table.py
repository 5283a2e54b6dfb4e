"""Fake clock: per-task budget accounting, the table's static checks, and a task that raises."""
import pytest

from firmware_iface.platform.clocks import FakeClock
from autopilot.executive import Executive, ExecutiveConfigError, Task
from executive_helpers import MS, US

T = 100 * MS


def test_a_task_over_its_budget_is_counted_against_that_task_only():
    clock = FakeClock()
    table = [
        Task("latch", 1, 500, clock.task(500 * US)),  # exactly at budget: not over
        Task("guidance", 1, 2_000, clock.task(lambda k: 2_001 * US if k in (1, 4) else 1_000 * US)),
        Task("control", 1, 3_000, clock.task(lambda k: 9_000 * US if k == 2 else 100 * US)),
        Task("write", 1, 500, clock.task(10 * US)),
    ]
    ex = Executive(table, clock, clock, T, t0_ns=0)
    ex.run(6)
    over = {name: s["over_budget"] for name, s in ex.stats_snapshot()["tasks"].items()}
    assert over == {"latch": 0, "guidance": 2, "control": 1, "write": 0}
    assert ex.overruns == 0  # over budget is not an overrun while the frame still fits


def test_task_statistics_report_median_and_max_execution_time():
    clock = FakeClock()
    costs_us = [100, 200, 300, 400, 5_000]
    table = [Task("control", 1, 10_000, clock.task(lambda k: costs_us[k] * US))]
    ex = Executive(table, clock, clock, T, t0_ns=0)
    ex.run(5)
    control = ex.stats_snapshot()["tasks"]["control"]
    assert control["runs"] == 5
    assert 300.0 <= control["p50_us"] <= 300.0 * 1.008  # bin width <= 0.8 %, never below
    assert control["max_us"] == 5_000.0


def _noop(frame, release_ns):
    return None


@pytest.mark.parametrize("table, message", [
    ([], "empty"),
    ([Task("a", 1, 10, _noop), Task("a", 1, 10, _noop)], "'a' appears twice"),
    ([Task("", 1, 10, _noop)], "non-empty"),
    ([Task("a", 0, 10, _noop)], "'a': period_frames"),
    ([Task("a", 2, 10, _noop, offset_frames=2)], "'a': offset_frames"),
    ([Task("a", 1, 0, _noop)], "'a': budget_us"),
    ([Task("a", 1, 1.5, _noop)], "'a': budget_us"),
    ([Task("a", 1, 10, "not callable")], "'a': fn is not callable"),
    ([Task("tm", 1, 10, _noop, slack=True), Task("ctl", 1, 10, _noop)], "'ctl' is not slack"),
    ([Task("a", 1, 60_000, _noop), Task("b", 1, 40_001, _noop)], "add up to 100001 µs"),
    (["row"], "not a Task"),
])
def test_a_table_that_cannot_be_scheduled_is_refused_naming_the_problem(table, message):
    clock = FakeClock()
    with pytest.raises(ExecutiveConfigError, match=message):
        Executive(table, clock, clock, T)


def test_slack_budgets_do_not_count_against_the_frame():
    clock = FakeClock()
    control, telemetry = Task("ctl", 1, 100_000, _noop), Task("tm", 1, 100_000, _noop, slack=True)
    ex = Executive([control, telemetry], clock, clock, T, t0_ns=0)   # 100 ms of firm budget in a 100 ms frame
    ex.run(2)
    assert {name: s["runs"] for name, s in ex.stats_snapshot()["tasks"].items()} == {"ctl": 2, "tm": 2}
    firm = Task("tm", 1, 100_000, _noop)                              # the same budget, not slack
    with pytest.raises(ExecutiveConfigError, match="add up to 200000 µs"):
        Executive([control, firm], clock, clock, T)


@pytest.mark.parametrize("period", [999, 0, -5, 1.5, True, "500ms"])
def test_an_unusable_base_period_is_refused(period):
    clock = FakeClock()
    with pytest.raises(ExecutiveConfigError, match="period_ns"):
        Executive([Task("a", 1, 1, _noop)], clock, clock, period)


def test_a_task_that_raises_still_has_its_frame_accounted_and_is_never_rerun():
    clock = FakeClock()
    ran = []

    def flaky(frame, release_ns):
        ran.append(frame)
        if frame == 1:
            raise RuntimeError("sensor decode failed")

    table = [Task("latch", 1, 1_000, flaky), Task("write", 1, 1_000, lambda f, r: ran.append(("w", f)))]
    ex = Executive(table, clock, clock, T, t0_ns=0)
    assert ex.tick(0) == 0
    with pytest.raises(RuntimeError, match="sensor decode failed"):
        ex.tick(T)
    assert ex.tick(T) is None  # the same time again: frame 1 is done, not repeated
    assert ex.tick(2 * T) == 2
    assert ran == [0, ("w", 0), 1, 2, ("w", 2)]
    snap = ex.stats_snapshot()
    assert snap["frames"] == 3
    assert snap["tasks"]["latch"]["faults"] == 1
