"""Fixed-size timing statistics for the executive: nothing grows while the loop runs.

`LogHistogram` counts non-negative integer samples (nanoseconds) in log-linear bins, the way HDR
histograms do: exact below 256 ns, then 128 bins per octave, so every bin is at most 1/128 (0.8 %)
of its value wide. All bins are allocated up front (about 35 kB for the default range of 2**40 ns,
18 minutes), recording is a few integer operations, and percentiles are read out only when a
snapshot is asked for. A percentile is reported as the upper edge of the bin that holds it, capped
at the exact maximum, so it never under-states a latency.

`OverrunLog` is a ring of the last few overruns (frame, lateness, longest task) so that every
overrun counted can be explained, and `FrameTrace` an optional ring of the last frames' release,
start and finish times, both in preallocated parallel arrays.
"""
from __future__ import annotations

from array import array
from bisect import bisect_left
from itertools import accumulate

_EXACT_LIMIT = 256  # below this every integer value has its own bin
_SUB_BITS = 7  # 2**7 = 128 bins per octave above the exact range


def bin_index(value: int) -> int:
    """Index of the bin that holds `value` (>= 0) in an unbounded log-linear histogram."""
    if value < _EXACT_LIMIT:
        return value
    shift = value.bit_length() - (_SUB_BITS + 1)
    return (shift << _SUB_BITS) + (value >> shift)


def bin_upper_edge(index: int) -> int:
    """Largest value that falls into bin `index` (inverse of `bin_index`)."""
    if index < _EXACT_LIMIT:
        return index
    shift = (index >> _SUB_BITS) - 1
    mantissa = index - (shift << _SUB_BITS)
    return ((mantissa + 1) << shift) - 1


class LogHistogram:
    """Counts of integer samples (ns) with at most 0.8 % bin width; fixed memory, O(1) record.

    Samples above 2**max_bits - 1 land in the last bin (counted in `overflow`); the exact maximum
    is always kept. Negative samples are a caller bug and are refused with ValueError.
    """

    __slots__ = ("_counts", "_last", "count", "max", "overflow")

    def __init__(self, max_bits: int = 40) -> None:
        if not 9 <= max_bits <= 62:
            raise ValueError(f"LogHistogram max_bits must be in 9..62, got {max_bits!r}")
        self._last = bin_index((1 << max_bits) - 1)
        self._counts = array("q", bytes(8 * (self._last + 1)))
        self.count = 0
        self.max = 0
        self.overflow = 0

    def record(self, value: int) -> None:
        """Add one sample, in ns (>= 0)."""
        if value < _EXACT_LIMIT:
            if value < 0:
                raise ValueError(f"LogHistogram sample must be >= 0, got {value}")
            index = value
        else:
            shift = value.bit_length() - (_SUB_BITS + 1)
            index = (shift << _SUB_BITS) + (value >> shift)
            if index > self._last:
                index = self._last
                self.overflow += 1
        self._counts[index] += 1
        self.count += 1
        if value > self.max:
            self.max = value

    def percentiles(self, fractions: tuple[float, ...]) -> tuple[int, ...]:
        """Values (ns) at the given fractions in [0, 1] (0.5 = median); all 0 while empty.

        Each is the upper edge of the bin holding the ceil(f * count)-th smallest sample, capped at
        the exact maximum. Allocates: call it from a snapshot, not from the frame.
        """
        if self.count == 0:
            return tuple(0 for _ in fractions)
        top = min(bin_index(self.max), self._last)
        cumulative = list(accumulate(self._counts[: top + 1]))
        out = []
        for fraction in fractions:
            if not 0.0 <= fraction <= 1.0:
                raise ValueError(f"percentile fraction must be in [0, 1], got {fraction!r}")
            # integer ceil(fraction * count), the fraction taken to 1 ppm: 0.7 * 10 must be 7, not 8
            rank = max(1, -(-(round(fraction * 1_000_000) * self.count) // 1_000_000))
            index = bisect_left(cumulative, rank)
            # the last bin also holds the overflow, whose only known bound is the maximum
            out.append(self.max if index >= self._last else min(bin_upper_edge(index), self.max))
        return tuple(out)

    def reset(self) -> None:
        """Forget every sample (keeps the memory)."""
        for i in range(len(self._counts)):
            self._counts[i] = 0
        self.count = 0
        self.max = 0
        self.overflow = 0


class OverrunLog:
    """The last `size` overruns: frame index, how late the frame finished, the longest task."""

    __slots__ = ("_frame", "_late_ns", "_task", "_task_ns", "_next", "total")

    def __init__(self, size: int = 16) -> None:
        if size < 1:
            raise ValueError(f"OverrunLog size must be >= 1, got {size!r}")
        self._frame = array("q", bytes(8 * size))
        self._late_ns = array("q", bytes(8 * size))
        self._task = array("q", bytes(8 * size))
        self._task_ns = array("q", bytes(8 * size))
        self._next = 0
        self.total = 0

    def add(self, frame: int, late_ns: int, task_index: int, task_ns: int) -> None:
        """Record one overrun: frame `frame` finished `late_ns` after the next release."""
        i = self._next
        self._frame[i] = frame
        self._late_ns[i] = late_ns
        self._task[i] = task_index
        self._task_ns[i] = task_ns
        self._next = (i + 1) % len(self._frame)
        self.total += 1

    def entries(self) -> list[tuple[int, int, int, int]]:
        """(frame, late_ns, task_index, task_ns) of the kept overruns, oldest first."""
        size = len(self._frame)
        kept = min(self.total, size)
        start = (self._next - kept) % size
        return [
            (self._frame[j], self._late_ns[j], self._task[j], self._task_ns[j])
            for j in ((start + n) % size for n in range(kept))
        ]


class FrameTrace:
    """The last `size` frames: index, release, start and finish times (ns), oldest first."""

    __slots__ = ("_frame", "_release", "_start", "_finish", "_next", "total")

    def __init__(self, size: int) -> None:
        if size < 1:
            raise ValueError(f"FrameTrace size must be >= 1, got {size!r}")
        self._frame = array("q", bytes(8 * size))
        self._release = array("q", bytes(8 * size))
        self._start = array("q", bytes(8 * size))
        self._finish = array("q", bytes(8 * size))
        self._next = 0
        self.total = 0

    def add(self, frame: int, release_ns: int, start_ns: int, finish_ns: int) -> None:
        """Record one frame that ran."""
        i = self._next
        self._frame[i] = frame
        self._release[i] = release_ns
        self._start[i] = start_ns
        self._finish[i] = finish_ns
        self._next = (i + 1) % len(self._frame)
        self.total += 1

    def entries(self) -> list[tuple[int, int, int, int]]:
        """(frame, release_ns, start_ns, finish_ns) of the kept frames, oldest first."""
        size = len(self._frame)
        kept = min(self.total, size)
        begin = (self._next - kept) % size
        return [
            (self._frame[j], self._release[j], self._start[j], self._finish[j])
            for j in ((begin + n) % size for n in range(kept))
        ]
