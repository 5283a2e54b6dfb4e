"""The cyclic executive: one static task table run on a fixed base frame, with absolute releases.

Frame k is released at t0 + k*T on the injected clock, computed from integers every time (never a
float that accumulates), so the schedule cannot drift. The table is run in its order each frame;
the executive does not know what the tasks do. The autopilot's table reads: latch inputs (one
consistent snapshot), guidance, control, write outputs, then telemetry and housekeeping marked
`slack=True`, which run only if their budget still fits before the next release.

Timing faults and what happens:
- a frame that finishes after the next release is an *overrun*: counted, logged (frame, how late,
  longest task), and the releases it covered are *skipped*: the next frame is the first release at
  or after the finish time. Missed releases are counted, never replayed in a burst.
- a wake-up later than the next release (the process was not scheduled) skips the missed
  releases the same way and runs the latest one that is due.
- a skipped frame runs no task, so the output task does not write: the actuators hold the last
  value written. Holding is the output task's (and the hardware's) job; the executive only
  guarantees it does not run a frame late or twice.
- a task that runs longer than its budget is counted against that task.
- a task that raises: the frame is still accounted (counted, next release computed, the task's
  `faults` counted) and the exception goes to the caller of `run`/`tick`, because what to do about a
  failed task (failsafe, restart) is the composition root's decision, not the scheduler's.

Two ways to drive it:
- `run(...)`: the wall-clock loop, sleeping until each absolute release with `clock.sleep_until_ns`.
- `tick(now_ns)` / `on_time(sim_time_ns)`: lockstep, where the caller says what time it is (the
  time stamp of the simulator's message). Frame k runs the first time the given time reaches
  t0 + k*T, exactly once; a repeated or older time runs nothing.

The clock (`now_ns()`, `sleep_until_ns(t_ns)`) and the execution-time source (`perf_ns()`) are
injected; this module never reads the time itself.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import Protocol

from autopilot.task_table import ExecutiveConfigError, Task, TaskFn, validate_table
from autopilot.timing_stats import FrameTrace, LogHistogram, OverrunLog

__all__ = ["BASE_PERIOD_NS", "Clock", "Executive", "ExecutiveConfigError", "PerfSource", "Task", "TaskFn",
           "period_for_rate_hz"]

BASE_PERIOD_NS = 500_000_000  # the autopilot's 2 Hz control frame


class Clock(Protocol):
    """The deadline clock: monotonic, integer nanoseconds."""

    def now_ns(self) -> int: ...

    def sleep_until_ns(self, t_ns: int) -> None: ...


class PerfSource(Protocol):
    """The execution-time source: a high-resolution counter in nanoseconds."""

    def perf_ns(self) -> int: ...


def _as_period(period_ns: int | Fraction) -> tuple[int, int]:
    """(numerator, denominator) in ns of a base period given as int or Fraction ns."""
    if isinstance(period_ns, bool) or not isinstance(period_ns, (int, Fraction)):
        raise ExecutiveConfigError(
            f"period_ns must be an int or Fraction of nanoseconds, got {period_ns!r}")
    period = Fraction(period_ns)
    if period < 1_000:
        raise ExecutiveConfigError(f"period_ns must be at least 1000 ns, got {period_ns!r}")
    return period.numerator, period.denominator


def period_for_rate_hz(rate_hz: int | Fraction) -> Fraction:
    """The exact base period in ns of a rate in Hz (1e9 / rate, kept as a fraction)."""
    if isinstance(rate_hz, bool) or not isinstance(rate_hz, (int, Fraction)) or rate_hz <= 0:
        raise ExecutiveConfigError(f"rate_hz must be a positive int or Fraction, got {rate_hz!r}")
    return Fraction(1_000_000_000) / Fraction(rate_hz)


class Executive:
    """A cyclic executive over a static task table; see the module docstring for the rules.

    tasks: the table, run in this order each frame (critical first, then slack).
    clock: deadline clock (`now_ns`, `sleep_until_ns`), integer ns.
    perf: execution-time source (`perf_ns`), integer ns.
    period_ns: the base frame, an int or an exact Fraction of ns (see `period_for_rate_hz`).
    t0_ns: release time of frame 0; None latches it from the clock at the first `run`, or from the
        time given to the first `tick`.
    overrun_log_size: how many recent overruns are kept for explanation.
    trace_size: keep the release/start/finish times of the last `trace_size` frames (0 = none),
        for benches and post-mortems; see `trace()`.
    """

    def __init__(self, tasks: Sequence[Task], clock: Clock, perf: PerfSource,
                 period_ns: int | Fraction = BASE_PERIOD_NS, *, t0_ns: int | None = None,
                 overrun_log_size: int = 16, trace_size: int = 0) -> None:
        self._num, self._den = _as_period(period_ns)
        tasks = tuple(tasks)
        validate_table(tasks, self._num, self._den)
        if t0_ns is not None and (isinstance(t0_ns, bool) or not isinstance(t0_ns, int)):
            raise ExecutiveConfigError(f"t0_ns must be an int or None, got {t0_ns!r}")
        self._tasks = tasks
        self._clock = clock
        self._perf = perf
        self._t0 = t0_ns
        # The table compiled into parallel tuples so the frame loop does no attribute look-ups.
        self._names = tuple(t.name for t in tasks)
        self._fns = tuple(t.fn for t in tasks)
        self._periods = tuple(t.period_frames for t in tasks)
        self._offsets = tuple(t.offset_frames for t in tasks)
        self._budgets_ns = tuple(t.budget_us * 1_000 for t in tasks)
        self._slack = tuple(t.slack for t in tasks)
        self._rows = tuple(range(len(tasks)))
        n = len(tasks)
        self._task_hist = tuple(LogHistogram() for _ in range(n))
        self._over_budget = [0] * n
        self._shed = [0] * n
        self._jitter = LogHistogram()
        self._frame_time = LogHistogram()
        self._overrun_log = OverrunLog(overrun_log_size)
        if isinstance(trace_size, bool) or not isinstance(trace_size, int) or trace_size < 0:
            raise ExecutiveConfigError(f"trace_size must be an int >= 0, got {trace_size!r}")
        self._trace = FrameTrace(trace_size) if trace_size else None
        self._faults = [0] * n
        self._next_k = 0  # the next release index that may run; frames + skips == _next_k
        self._last_tick_ns: int | None = None
        self.frames = 0
        self.overruns = 0
        self.skips = 0
        self.early_wakes = 0
        self.time_rejections = 0

    def start(self, t0_ns: int) -> None:
        """Fix the release time of frame 0 (ns on the clock) before the first frame runs."""
        if isinstance(t0_ns, bool) or not isinstance(t0_ns, int):
            raise TypeError(f"t0_ns must be an int of ns, got {t0_ns!r}")
        if self.frames or self.skips:
            raise RuntimeError("the executive has already run frames: t0 can no longer move")
        self._t0 = t0_ns

    # ---- schedule arithmetic (integers only) ----

    @property
    def t0_ns(self) -> int | None:
        """Release time of frame 0, or None before the executive has started."""
        return self._t0

    @property
    def period_ns(self) -> Fraction:
        """The base period in ns, exactly."""
        return Fraction(self._num, self._den)

    @property
    def next_frame(self) -> int:
        """Index of the next release that may run."""
        return self._next_k

    def release_ns(self, k: int) -> int:
        """Absolute release time of frame k: t0 + floor(k*T), in ns."""
        if self._t0 is None:
            raise RuntimeError("the executive has not started: t0 is unknown")
        return self._t0 + (k * self._num) // self._den

    def _first_release_at_or_after(self, t_ns: int) -> int:
        # smallest k with floor(k*num/den) >= d  <=>  k >= d*den/num
        return -(-((t_ns - self._t0) * self._den) // self._num)

    def _last_release_at_or_before(self, t_ns: int) -> int:
        # largest k with floor(k*num/den) <= d  <=>  k < (d+1)*den/num
        return -(-((t_ns - self._t0 + 1) * self._den) // self._num) - 1

    # ---- one frame ----

    def _run_frame(self, k: int, release: int, start: int, frozen_ns: int) -> None:
        """Run frame k (released at `release`, started at `start`); count and time everything.

        frozen_ns: a lower bound for the clock during the frame (the tick's time), because a
        simulation clock does not move while the autopilot computes.
        """
        late = start - release
        if late < 0:
            self.early_wakes += 1
            late = -late
        self._jitter.record(late)
        next_release = self._t0 + ((k + 1) * self._num) // self._den
        clock_now = self._clock.now_ns
        perf_ns = self._perf.perf_ns
        periods = self._periods
        offsets = self._offsets
        budgets = self._budgets_ns
        slack = self._slack
        fns = self._fns
        hists = self._task_hist
        longest_row = -1
        longest_ns = -1
        i = -1
        try:
            for i in self._rows:
                period = periods[i]
                if period != 1 and (k - offsets[i]) % period:
                    continue
                if slack[i]:
                    now = clock_now()
                    if now < frozen_ns:
                        now = frozen_ns
                    if now + budgets[i] > next_release:
                        self._shed[i] += 1
                        continue
                p0 = perf_ns()
                fns[i](k, release)
                spent = perf_ns() - p0
                hists[i].record(spent if spent > 0 else 0)
                if spent > budgets[i]:
                    self._over_budget[i] += 1
                if spent > longest_ns:
                    longest_ns = spent
                    longest_row = i
        except BaseException:
            # The frame is still accounted below, so a retry can never run frame k twice.
            self._faults[i] += 1
            raise
        finally:
            finish = clock_now()
            if finish < frozen_ns:
                finish = frozen_ns
            self._frame_time.record(finish - start if finish > start else 0)
            if self._trace is not None:
                self._trace.add(k, release, start, finish)
            self.frames += 1
            self._next_k = k + 1
            if finish > next_release:
                self.overruns += 1
                self._overrun_log.add(k, finish - next_release, longest_row, longest_ns)
                resume = self._first_release_at_or_after(finish)
                self.skips += resume - (k + 1)
                self._next_k = resume

    def _skip_to_latest_due(self, now_ns: int) -> int:
        """Count the releases missed up to `now_ns` as skipped; return the latest due frame."""
        k = self._last_release_at_or_before(now_ns)
        self.skips += k - self._next_k
        self._next_k = k
        return k

    # ---- wall-clock loop ----

    def run(self, n_frames: int | None = None, *, until_ns: int | None = None,
            should_stop: Callable[[], bool] | None = None) -> int:
        """Run frames on the clock, sleeping until each absolute release; returns frames run.

        Stops after `n_frames` frames have run, or before the first release at or after
        `until_ns` (clock time, ns), or when `should_stop()` returns True (checked before each
        sleep). At least one stop condition is required. Can be called again to continue.
        """
        if n_frames is None and until_ns is None and should_stop is None:
            raise ValueError("run() needs n_frames, until_ns or should_stop")
        if n_frames is not None and (isinstance(n_frames, bool) or not isinstance(n_frames, int)
                                     or n_frames < 0):
            raise ValueError(f"n_frames must be an int >= 0, got {n_frames!r}")
        clock = self._clock
        if self._t0 is None:
            self._t0 = clock.now_ns()
        t0, num, den = self._t0, self._num, self._den
        ran = 0
        while n_frames is None or ran < n_frames:
            if should_stop is not None and should_stop():
                break
            k = self._next_k
            release = t0 + (k * num) // den
            if until_ns is not None and release >= until_ns:
                break
            clock.sleep_until_ns(release)
            start = clock.now_ns()
            if start >= t0 + ((k + 1) * num) // den:
                # Woke up past the next release: the missed ones are skipped, not replayed.
                k = self._skip_to_latest_due(start)
                release = t0 + (k * num) // den
                if until_ns is not None and release >= until_ns:
                    break
            self._run_frame(k, release, start, start)
            ran += 1
        return ran

    # ---- lockstep ----

    def tick(self, now_ns: int) -> int | None:
        """Run the frame that is due at time `now_ns` (ns), if any; returns its index or None.

        Frame k runs the first time `now_ns` reaches its release. If the time jumped over several
        releases, the latest due frame runs and the ones before it are counted as skipped. A time
        earlier than the previous tick's is refused and counted in `time_rejections`.
        """
        if isinstance(now_ns, bool) or not isinstance(now_ns, int):
            raise TypeError(f"tick time must be an int of ns, got {now_ns!r}")
        if self._t0 is None:
            self._t0 = now_ns
        if self._last_tick_ns is not None and now_ns < self._last_tick_ns:
            self.time_rejections += 1
            return None
        self._last_tick_ns = now_ns
        k = self._next_k
        release = self._t0 + (k * self._num) // self._den
        if now_ns < release:
            return None
        if now_ns >= self._t0 + ((k + 1) * self._num) // self._den:
            k = self._skip_to_latest_due(now_ns)
            release = self._t0 + (k * self._num) // self._den
        self._run_frame(k, release, now_ns, now_ns)
        return k

    def on_time(self, sim_time_ns: int) -> int | None:
        """Lockstep entry for the HIL adapter: the simulator's time stamp, in ns. Same as `tick`."""
        return self.tick(sim_time_ns)

    # ---- statistics ----

    def trace(self) -> list[tuple[int, int, int, int]]:
        """(frame, release_ns, start_ns, finish_ns) of the last `trace_size` frames, oldest first."""
        return self._trace.entries() if self._trace is not None else []

    def stats_snapshot(self) -> dict:
        """A plain, JSON-ready dict of the timing statistics (µs as floats, counts as ints).

        Keys: frames, overruns, skips, early_wakes, time_rejections, period_us,
        jitter_us {p50, p99, max}, frame_us {p50, p99, max},
        tasks {name: {runs, p50_us, max_us, over_budget, shed, faults, budget_us, period_frames}},
        recent_overruns [{frame, late_us, longest_task, longest_us}].
        Allocates; call it from a slack task or after the run, not inside a critical task.
        """
        tasks = {}
        for i, name in enumerate(self._names):
            hist = self._task_hist[i]
            (p50,) = hist.percentiles((0.5,))
            tasks[name] = {
                "runs": hist.count,
                "p50_us": _us(p50),
                "max_us": _us(hist.max),
                "over_budget": self._over_budget[i],
                "shed": self._shed[i],
                "faults": self._faults[i],
                "budget_us": self._budgets_ns[i] // 1_000,
                "period_frames": self._periods[i],
            }
        recent = [
            {"frame": frame, "late_us": _us(late), "longest_task": self._names[row] if row >= 0 else "",
             "longest_us": _us(max(spent, 0))}
            for frame, late, row, spent in self._overrun_log.entries()
        ]
        return {
            "frames": self.frames,
            "overruns": self.overruns,
            "skips": self.skips,
            "early_wakes": self.early_wakes,
            "time_rejections": self.time_rejections,
            "period_us": round(self._num / self._den / 1_000, 3),
            "jitter_us": _p50_p99_max(self._jitter),
            "frame_us": _p50_p99_max(self._frame_time),
            "tasks": tasks,
            "recent_overruns": recent,
        }


def _us(ns: int) -> float:
    return round(ns / 1_000, 3)


def _p50_p99_max(hist: LogHistogram) -> dict:
    p50, p99 = hist.percentiles((0.5, 0.99))
    return {"p50": _us(p50), "p99": _us(p99), "max": _us(hist.max)}
