"""The clocks the executive can run on: wall, simulation (lockstep) and fake (tests).

Each has `now_ns()` and `sleep_until_ns(t_ns)` (the deadline clock) and the wall and fake clocks
also `perf_ns()` (the execution-time source). All times are integer nanoseconds.
"""
from __future__ import annotations

import time
from collections.abc import Callable

DEFAULT_SPIN_NS = 500_000  # time.sleep wakes ~50-100 µs late (timer slack, VM wake-up); spin the rest


class LockstepSleepError(RuntimeError):
    """Something tried to sleep on the simulation clock: in lockstep only the simulator moves time."""


class WallClock:
    """The monotonic wall clock (time.monotonic_ns) with a precise absolute sleep.

    `sleep_until_ns` sleeps coarsely with time.sleep until `spin_ns` before the target, then spins
    on the clock, because a plain sleep wakes late by the kernel's timer slack and scheduling
    latency. The spin holds the CPU (and the GIL) for at most about `spin_ns` per frame.
    """

    __slots__ = ("spin_ns", "now_ns", "perf_ns")

    def __init__(self, spin_ns: int = DEFAULT_SPIN_NS) -> None:
        if isinstance(spin_ns, bool) or not isinstance(spin_ns, int) or not 0 <= spin_ns <= 50_000_000:
            raise ValueError(f"WallClock spin_ns must be an int in 0..50_000_000, got {spin_ns!r}")
        self.spin_ns = spin_ns
        self.now_ns = time.monotonic_ns
        self.perf_ns = time.perf_counter_ns

    def sleep_until_ns(self, t_ns: int) -> None:
        """Return at or just after monotonic time `t_ns` (ns); at once if it has passed."""
        now = time.monotonic_ns
        remaining = t_ns - now()
        if remaining > self.spin_ns:
            time.sleep((remaining - self.spin_ns) / 1e9)
        while now() < t_ns:
            pass


class PerfCounter:
    """The execution-time source alone (time.perf_counter_ns), for use beside a SimClock."""

    __slots__ = ("perf_ns",)

    def __init__(self) -> None:
        self.perf_ns = time.perf_counter_ns


class SimClock:
    """Simulation time, set by the HIL adapter from the simulator's message time stamps.

    Time never goes backwards: an older stamp is refused (returns False) and counted in
    `rejected`. Sleeping on it raises LockstepSleepError: in lockstep the simulator moves time and
    the executive is driven with `tick`/`on_time`, never with `run`.
    """

    __slots__ = ("_t_ns", "rejected")

    def __init__(self, t_ns: int = 0) -> None:
        self._t_ns = _check_int("SimClock start time", t_ns)
        self.rejected = 0

    def set_time_ns(self, t_ns: int) -> bool:
        """Move to time `t_ns` (ns) if it is not older than now; False (and counted) otherwise."""
        _check_int("SimClock time", t_ns)
        if t_ns < self._t_ns:
            self.rejected += 1
            return False
        self._t_ns = t_ns
        return True

    def now_ns(self) -> int:
        """The latest simulation time set, in ns."""
        return self._t_ns

    def sleep_until_ns(self, t_ns: int) -> None:
        """Always an error: see the class docstring."""
        raise LockstepSleepError(
            f"sleep_until_ns({t_ns}) on the simulation clock (now {self._t_ns} ns): in lockstep the "
            "executive must be driven by tick()/on_time() from the simulator's time stamps")


class FakeClock:
    """A manual clock for tests: deadline time and execution time are the same fake time line.

    sleep_until_ns(t) jumps to t, plus a scripted wake-up latency (an int, or a function of the
    sleep's sequence number 0, 1, 2 ... returning ns). Tasks made with `task(cost)` advance the time
    by a scripted execution time, so budgets and overruns happen exactly where a test puts them.
    """

    __slots__ = ("_t_ns", "_latency", "sleeps")

    def __init__(self, t_ns: int = 0, wake_latency_ns: int | Callable[[int], int] = 0) -> None:
        self._t_ns = _check_int("FakeClock start time", t_ns)
        if not callable(wake_latency_ns):
            _check_non_negative("FakeClock wake_latency_ns", wake_latency_ns)
        self._latency = wake_latency_ns
        self.sleeps = 0

    def now_ns(self) -> int:
        """Fake time, ns."""
        return self._t_ns

    def perf_ns(self) -> int:
        """Fake execution-time counter: the same time line as now_ns."""
        return self._t_ns

    def sleep_until_ns(self, t_ns: int) -> None:
        """Jump to t_ns plus the scripted latency; a target in the past returns at once."""
        if t_ns > self._t_ns:
            latency = self._latency
            if callable(latency):
                latency = _check_non_negative("FakeClock wake latency", latency(self.sleeps))
            self._t_ns = t_ns + latency
            self.sleeps += 1

    def advance_ns(self, dt_ns: int) -> None:
        """Let dt_ns (>= 0) of fake time pass."""
        self._t_ns += _check_non_negative("FakeClock advance", dt_ns)

    def task(self, cost_ns: int | Callable[[int], int],
             body: Callable[[int, int], None] | None = None) -> Callable[[int, int], None]:
        """A task body that calls `body(frame, release_ns)` (if given, so it sees the start time)
        and then takes `cost_ns` of fake time (an int, or a function of the frame index)."""
        if not callable(cost_ns):
            _check_non_negative("FakeClock task cost", cost_ns)

        def run(frame: int, release_ns: int) -> None:
            if body is not None:
                body(frame, release_ns)
            cost = cost_ns(frame) if callable(cost_ns) else cost_ns
            self._t_ns += _check_non_negative("FakeClock task cost", cost)

        return run


def _check_int(what: str, value: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{what} must be an int of ns, got {value!r}")
    return value


def _check_non_negative(what: str, value: int) -> int:
    if _check_int(what, value) < 0:
        raise ValueError(f"{what} must be >= 0 ns, got {value}")
    return value
