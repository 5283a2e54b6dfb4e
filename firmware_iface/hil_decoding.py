"""What every HIL decoder shares: the result shape, the never-raise guard, the refusal counters,
and the time-stamp check of the encoders."""
from __future__ import annotations

import functools
import operator
from collections import Counter
from dataclasses import dataclass, field

MAX_TIME_USEC = 1 << 53     # time stamps beyond this lose integer exactness in a double

Decoded = tuple  # (record | None, reason | None)


def never_raises(decoder):
    """Decoders see whatever a peer (or a fuzzer) builds: a malformed object is a counted refusal."""
    @functools.wraps(decoder)
    def guarded(msg, *args):
        try:
            return decoder(msg, *args)
        except (AttributeError, IndexError, TypeError, ValueError, OverflowError):
            return None, "malformed"
    return guarded


@dataclass
class DecodeCounters:
    """Accepted samples and refusals by reason."""

    accepted: int = 0
    rejected: Counter = field(default_factory=Counter)

    @property
    def rejected_total(self) -> int:
        return sum(self.rejected.values())


def count_result(counters: DecodeCounters, reason: str | None) -> None:
    """Add one decode outcome (None = accepted) to `counters`."""
    if reason is None:
        counters.accepted += 1
    else:
        counters.rejected[reason] += 1


def checked_time_usec(t_us) -> int:
    """An encoder's time stamp as an int in 0..2**53 µs; ValueError for anything else."""
    try:
        value = operator.index(t_us)   # accepts numpy integers too, refuses floats
    except TypeError:
        value = None
    if isinstance(t_us, bool) or value is None or not 0 <= value <= MAX_TIME_USEC:
        raise ValueError(f"time stamp must be an integer number of µs in 0..2**53, got {t_us!r}")
    return value
