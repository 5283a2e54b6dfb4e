"""Python's own sources of loop jitter, and what the autopilot process does about each.

`apply_realtime` applies, each only when the process may: SCHED_FIFO priority (with
SCHED_RESET_ON_FORK so that children do not inherit it), CPU affinity, mlockall, the kernel's
timer slack, a CPU wake-up latency request (/dev/cpu_dma_latency) and a shorter GIL switch interval.
What cannot be applied falls back to the ordinary behaviour with ONE clear log line. It returns a
`RealtimeRecord` of what was applied (for the run's metrics), which also undoes it on `close()`.

`GcGuard` takes the garbage collector out of the loop: collect and freeze after start-up (the
start-up objects are never scanned again), disable automatic collection while the loop runs, and
collect in the slack (a housekeeping task), timing every pause.

docs/executive.md lists the jitter sources and the measured effect of each remedy.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import gc
import logging
import os
import struct
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

log = logging.getLogger(__name__)

_MCL_CURRENT = 1
_MCL_FUTURE = 2
_PR_SET_TIMERSLACK = 29
_CPU_LATENCY_PATH = "/dev/cpu_dma_latency"


@dataclass
class RealtimeRecord:
    """What `apply_realtime` applied. None/False = not applied (see `fallbacks` for why)."""

    sched_fifo_priority: int | None = None
    cpu_affinity: tuple[int, ...] | None = None
    memory_locked: bool = False
    timer_slack_ns: int | None = None
    cpu_latency_us: int | None = None
    switch_interval_s: float | None = None
    fallbacks: tuple[str, ...] = ()
    _undo: list[Callable[[], None]] = field(default_factory=list, repr=False, compare=False)

    def as_dict(self) -> dict:
        """A JSON-ready dict of the applied settings and the fallback lines."""
        return {
            "sched_fifo_priority": self.sched_fifo_priority,
            "cpu_affinity": list(self.cpu_affinity) if self.cpu_affinity is not None else None,
            "memory_locked": self.memory_locked,
            "timer_slack_ns": self.timer_slack_ns,
            "cpu_latency_us": self.cpu_latency_us,
            "switch_interval_s": self.switch_interval_s,
            "fallbacks": list(self.fallbacks),
        }

    def close(self) -> None:
        """Undo what was applied (scheduler, affinity, locks, latency request), newest first."""
        while self._undo:
            undo = self._undo.pop()
            try:
                undo()
            except OSError as exc:  # undoing is best effort; the process is usually exiting
                log.warning("realtime: could not undo a setting: %s", exc)

    def __enter__(self) -> RealtimeRecord:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()


def _load_libc():
    name = ctypes.util.find_library("c")
    return ctypes.CDLL(name, use_errno=True) if name else None


def apply_realtime(*, priority: int | None = 80, cpus: Sequence[int] | None = None,
                   lock_memory: bool = True, timer_slack_ns: int | None = 1,
                   cpu_latency_us: int | None = None, switch_interval_s: float | None = 0.0005,
                   os_api=os, libc_loader: Callable[[], object] = _load_libc,
                   latency_path: str = _CPU_LATENCY_PATH) -> RealtimeRecord:
    """Apply the real-time settings this process may use; returns what was applied.

    priority: SCHED_FIFO priority 1..99, or None to stay SCHED_OTHER.
    cpus: CPUs to pin the process to, or None to leave the affinity alone.
    lock_memory: mlockall(MCL_CURRENT | MCL_FUTURE) so no page fault stalls the loop.
    timer_slack_ns: prctl(PR_SET_TIMERSLACK): how late the kernel may fire our sleeps (default
        50 µs); None leaves it.
    cpu_latency_us: hold a wake-up latency request on /dev/cpu_dma_latency (0 keeps CPUs out of
        deep idle states, machine-wide, while held); None leaves it.
    switch_interval_s: sys.setswitchinterval: how long another thread may hold the GIL before
        the loop gets it back (default 5 ms); None leaves it.
    os_api, libc_loader, latency_path: injected for tests.
    Each setting that cannot be applied logs one warning line and is recorded as a fallback.
    """
    record = RealtimeRecord()
    fallbacks: list[str] = []

    def fallback(line: str) -> None:
        log.warning("realtime: %s", line)
        fallbacks.append(line)

    if priority is not None:
        if isinstance(priority, bool) or not isinstance(priority, int) or not 1 <= priority <= 99:
            raise ValueError(f"SCHED_FIFO priority must be an int in 1..99, got {priority!r}")
        try:
            old_policy = os_api.sched_getscheduler(0)
            old_param = os_api.sched_getparam(0)
            os_api.sched_setscheduler(0, os_api.SCHED_FIFO | os_api.SCHED_RESET_ON_FORK,
                                      os_api.sched_param(priority))
        except (OSError, AttributeError) as exc:
            fallback(f"SCHED_FIFO priority {priority} not applied ({_why(exc)}); "
                     "running SCHED_OTHER, so other processes can delay a release")
        else:
            record.sched_fifo_priority = priority
            record._undo.append(lambda: os_api.sched_setscheduler(0, old_policy, old_param))

    if cpus is not None:
        wanted = tuple(sorted(set(int(c) for c in cpus)))
        if not wanted:
            raise ValueError("cpus must name at least one CPU")
        try:
            old_cpus = os_api.sched_getaffinity(0)
            os_api.sched_setaffinity(0, wanted)
        except (OSError, AttributeError, ValueError) as exc:
            fallback(f"CPU affinity {list(wanted)} not applied ({_why(exc)}); "
                     "the loop may migrate between CPUs")
        else:
            record.cpu_affinity = wanted
            record._undo.append(lambda: os_api.sched_setaffinity(0, old_cpus))

    libc = None
    if lock_memory or timer_slack_ns is not None:
        try:
            libc = libc_loader()
        except OSError as exc:
            libc = None
            fallback(f"libc not loadable ({_why(exc)})")

    if lock_memory:
        if libc is None:
            fallback("mlockall not applied (no libc); page faults can stall the loop")
        elif libc.mlockall(_MCL_CURRENT | _MCL_FUTURE) != 0:
            fallback(f"mlockall not applied ({_errno_text()}); "
                     "page faults can stall the loop")
        else:
            record.memory_locked = True
            record._undo.append(lambda: _munlockall(libc))

    if timer_slack_ns is not None:
        if isinstance(timer_slack_ns, bool) or not isinstance(timer_slack_ns, int) or timer_slack_ns < 1:
            raise ValueError(f"timer_slack_ns must be an int >= 1, got {timer_slack_ns!r}")
        if libc is None:
            fallback("timer slack not set (no libc); sleeps may fire up to 50 µs late")
        elif libc.prctl(_PR_SET_TIMERSLACK, ctypes.c_ulong(timer_slack_ns), 0, 0, 0) != 0:
            fallback(f"timer slack not set ({_errno_text()}); "
                     "sleeps may fire up to 50 µs late")
        else:
            record.timer_slack_ns = timer_slack_ns

    if cpu_latency_us is not None:
        if isinstance(cpu_latency_us, bool) or not isinstance(cpu_latency_us, int) or cpu_latency_us < 0:
            raise ValueError(f"cpu_latency_us must be an int >= 0, got {cpu_latency_us!r}")
        try:
            fd = os_api.open(latency_path, os.O_WRONLY)
            try:
                os_api.write(fd, struct.pack("i", cpu_latency_us))
            except OSError:
                os_api.close(fd)
                raise
        except OSError as exc:
            fallback(f"CPU wake-up latency request not held ({_why(exc)}); idle CPUs may wake slowly")
        else:
            record.cpu_latency_us = cpu_latency_us
            record._undo.append(lambda: os_api.close(fd))  # the request lasts while fd is open

    if switch_interval_s is not None:
        if not 0.0 < switch_interval_s <= 1.0:
            raise ValueError(f"switch_interval_s must be in (0, 1], got {switch_interval_s!r}")
        old_interval = sys.getswitchinterval()
        sys.setswitchinterval(switch_interval_s)
        record.switch_interval_s = sys.getswitchinterval()
        record._undo.append(lambda: sys.setswitchinterval(old_interval))

    record.fallbacks = tuple(fallbacks)
    return record


def _munlockall(libc) -> None:
    libc.munlockall()


def _errno_text() -> str:
    errno = ctypes.get_errno()
    return os.strerror(errno) if errno else "refused"


def _why(exc: BaseException) -> str:
    return exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc) or type(exc).__name__


class GcGuard:
    """Keeps the garbage collector out of the frames: freeze after start-up, collect in the slack.

    perf_ns: the clock the pauses are timed with (ns).
    generation: what `collect` collects (2 = everything not frozen).
    """

    def __init__(self, perf_ns: Callable[[], int] = time.perf_counter_ns, generation: int = 2) -> None:
        if generation not in (0, 1, 2):
            raise ValueError(f"gc generation must be 0, 1 or 2, got {generation!r}")
        self._perf_ns = perf_ns
        self._generation = generation
        self._was_enabled: bool | None = None
        self.frozen_objects = 0
        self.collections = 0
        self.collected_objects = 0
        self.last_pause_ns = 0
        self.max_pause_ns = 0
        self.total_pause_ns = 0

    def freeze(self) -> int:
        """Collect once, then move every live object to the permanent generation; returns how many.

        Call it once after start-up (imports, tables, parameters loaded), before the loop.
        """
        gc.collect()
        gc.freeze()
        self.frozen_objects = gc.get_freeze_count()
        return self.frozen_objects

    def enter_loop(self) -> None:
        """Disable automatic collection: from here on only `collect` (in the slack) runs it."""
        self._was_enabled = gc.isenabled()
        gc.disable()

    def exit_loop(self) -> None:
        """Give the collector back its automatic schedule (as it was before enter_loop)."""
        if self._was_enabled:
            gc.enable()
        self._was_enabled = None

    def collect(self, frame: int = 0, release_ns: int = 0) -> int:
        """Collect now and time the pause (ns, returned). Has the task signature fn(frame, release_ns)."""
        t0 = self._perf_ns()
        found = gc.collect(self._generation)
        pause = self._perf_ns() - t0
        self.collections += 1
        self.collected_objects += found
        self.last_pause_ns = pause
        self.total_pause_ns += pause
        if pause > self.max_pause_ns:
            self.max_pause_ns = pause
        return pause

    def stats(self) -> dict:
        """JSON-ready pause statistics (µs)."""
        return {
            "frozen_objects": self.frozen_objects,
            "collections": self.collections,
            "collected_objects": self.collected_objects,
            "last_pause_us": round(self.last_pause_ns / 1_000, 3),
            "max_pause_us": round(self.max_pause_ns / 1_000, 3),
            "mean_pause_us": round(self.total_pause_ns / self.collections / 1_000, 3)
            if self.collections else 0.0,
        }

    def __enter__(self) -> GcGuard:
        self.enter_loop()
        return self

    def __exit__(self, *exc_info) -> None:
        self.exit_loop()
