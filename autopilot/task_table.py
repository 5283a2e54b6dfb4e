"""The executive's static task table: one row per task, checked once when the executive is built.

A row says what runs (a body called as fn(frame_index, release_ns)), how often (every
`period_frames` base frames, at `offset_frames`), how long it may take (`budget_us`) and whether it
is slack work that may be shed when the frame runs late. The checks prove, before the first frame,
that the critical rows fit in a frame even if all of them fall in the same one.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

TaskFn = Callable[[int, int], None]
"""A task body: called as fn(frame_index, release_ns); returns nothing."""


class ExecutiveConfigError(ValueError):
    """A task table or executive setting that cannot be scheduled; the message names it."""


@dataclass(frozen=True, slots=True)
class Task:
    """One row of the static task table.

    name: unique, used in the statistics.
    period_frames: runs every `period_frames` base frames (1 = every frame).
    budget_us: the execution time allowed to one run, in µs; longer runs are counted.
    fn: the body, called as fn(frame_index, release_ns).
    offset_frames: runs in frames k with (k - offset_frames) % period_frames == 0, to spread
        slow-rate tasks over frames.
    slack: True for work that may be shed (telemetry, housekeeping): it runs only when its budget
        still fits before the next release, otherwise it is counted as shed for that frame.
    """

    name: str
    period_frames: int
    budget_us: int
    fn: TaskFn
    offset_frames: int = 0
    slack: bool = False


def validate_table(tasks: Sequence[Task], period_num: int, period_den: int) -> None:
    """Refuse (ExecutiveConfigError naming the row) a table that cannot be scheduled on a base
    period of period_num / period_den ns."""
    if not tasks:
        raise ExecutiveConfigError("the task table is empty")
    seen: set[str] = set()
    slack_started = ""
    critical_budget_us = 0
    for task in tasks:
        if not isinstance(task, Task):
            raise ExecutiveConfigError(f"task table entry {task!r} is not a Task")
        if not isinstance(task.name, str) or not task.name:
            raise ExecutiveConfigError(f"task name must be a non-empty string, got {task.name!r}")
        if task.name in seen:
            raise ExecutiveConfigError(f"task {task.name!r} appears twice in the table")
        seen.add(task.name)
        if isinstance(task.period_frames, bool) or not isinstance(task.period_frames, int) \
                or task.period_frames < 1:
            raise ExecutiveConfigError(
                f"task {task.name!r}: period_frames must be an int >= 1, got {task.period_frames!r}")
        if isinstance(task.offset_frames, bool) or not isinstance(task.offset_frames, int) \
                or not 0 <= task.offset_frames < task.period_frames:
            raise ExecutiveConfigError(
                f"task {task.name!r}: offset_frames must be an int in 0..period_frames-1, "
                f"got {task.offset_frames!r}")
        if isinstance(task.budget_us, bool) or not isinstance(task.budget_us, int) \
                or task.budget_us < 1:
            raise ExecutiveConfigError(
                f"task {task.name!r}: budget_us must be an int >= 1, got {task.budget_us!r}")
        if not callable(task.fn):
            raise ExecutiveConfigError(f"task {task.name!r}: fn is not callable")
        if task.slack:
            slack_started = slack_started or task.name
        else:
            if slack_started:
                raise ExecutiveConfigError(
                    f"task {task.name!r} is not slack but comes after slack task {slack_started!r}: "
                    "slack work runs after the frame's critical work")
            critical_budget_us += task.budget_us
    # Worst case every critical task falls in the same frame: their budgets must fit in it.
    if critical_budget_us * 1_000 * period_den > period_num:
        raise ExecutiveConfigError(
            f"the critical tasks' budgets add up to {critical_budget_us} µs, more than the base "
            f"period of {period_num / period_den / 1000:.1f} µs")
