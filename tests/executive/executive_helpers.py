"""Shared pieces of the executive tests: a recorder task and table builders."""
from __future__ import annotations

from firmware_iface.platform.clocks import FakeClock
from autopilot.executive import Executive, Task

MS = 1_000_000  # ns
US = 1_000  # ns


class Recorder:
    """A task body that notes (frame, release_ns, clock time at entry) for every run."""

    def __init__(self, clock) -> None:
        self.clock = clock
        self.runs: list[tuple[int, int, int]] = []

    def __call__(self, frame: int, release_ns: int) -> None:
        self.runs.append((frame, release_ns, self.clock.now_ns()))

    @property
    def frames(self) -> list[int]:
        return [frame for frame, _, _ in self.runs]


def fake_executive(cost_ns=0, period_ns=100 * MS, budget_us=None, latency_ns=0, t0_ns=0,
                   extra_tasks=()):
    """A one-task executive on a FakeClock; the task costs `cost_ns` (int or fn(frame))."""
    clock = FakeClock(t_ns=t0_ns, wake_latency_ns=latency_ns)
    rec = Recorder(clock)
    budget = budget_us if budget_us is not None else period_ns // US
    table = [Task("work", 1, budget, clock.task(cost_ns, rec)), *extra_tasks]
    return Executive(table, clock, clock, period_ns, t0_ns=t0_ns), clock, rec
