"""Percentiles of the bench's measurements, one definition: the nearest rank.

The p-th percentile of n samples is the ceil(p * n)-th smallest (at least the first), with p taken to
1 ppm so that 0.7 of 10 samples is the 7th, not the 8th: always a value that was measured, never an
interpolation. The firmware's own histogram (autopilot.timing_stats.LogHistogram) reads out the same
rank, from fixed memory with integer operations only, as a bin's upper edge.
"""
from __future__ import annotations

from collections.abc import Iterable


def nearest_rank(fraction: float, count: int) -> int:
    """1-based rank of the `fraction` (0..1) percentile among `count` >= 1 ordered samples."""
    if not 0.0 <= fraction <= 1.0:
        raise ValueError(f"percentile fraction must be in [0, 1], got {fraction!r}")
    return max(1, -(-(round(fraction * 1_000_000) * count) // 1_000_000))


def percentile(ordered: list, fraction: float):
    """The `fraction` percentile of the non-empty, ascending `ordered` samples."""
    return ordered[nearest_rank(fraction, len(ordered)) - 1]


def summary(values: Iterable, per_unit: float = 1.0, empty=None) -> dict:
    """{"p50", "p99", "max", "count"} of `values`, each value divided by `per_unit` (1000 for ns -> us);
    the three figures are `empty` when there are no samples."""
    ordered = sorted(values)
    if not ordered:
        return {"p50": empty, "p99": empty, "max": empty, "count": 0}
    return {"p50": float(percentile(ordered, 0.5)) / per_unit, "p99": float(percentile(ordered, 0.99)) / per_unit,
            "max": float(ordered[-1]) / per_unit, "count": len(ordered)}
