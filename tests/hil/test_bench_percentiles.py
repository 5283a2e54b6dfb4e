"""The bench's one percentile (hil_sim.percentiles): nearest rank, and the same rank as the firmware's histogram."""
import pytest
from hypothesis import given
from hypothesis import strategies as st

from autopilot.timing_stats import LogHistogram
from hil_sim.percentiles import nearest_rank, percentile, summary


@pytest.mark.parametrize("fraction, count, rank", [
    (0.5, 1, 1), (0.0, 10, 1), (0.5, 4, 2), (0.5, 5, 3), (0.7, 10, 7), (0.99, 100, 99), (0.99, 101, 100),
    (0.99, 1000, 990), (1.0, 7, 7), (0.07, 100, 7),
])
def test_the_rank_is_the_ceiling_of_fraction_times_count(fraction, count, rank):
    assert nearest_rank(fraction, count) == rank


def test_a_percentile_is_a_measured_value_not_an_interpolation():
    assert percentile([10, 20, 30, 40], 0.5) == 20
    assert percentile([10, 20, 30, 40], 0.99) == 40


def test_the_summary_scales_counts_and_says_empty():
    assert summary([3000, 1000, 2000], per_unit=1000) == {"p50": 2.0, "p99": 3.0, "max": 3.0, "count": 3}
    assert summary([]) == {"p50": None, "p99": None, "max": None, "count": 0}
    assert summary([], empty=0.0)["p99"] == 0.0


@pytest.mark.parametrize("fraction", [-0.1, 1.5])
def test_a_fraction_outside_zero_to_one_is_refused(fraction):
    with pytest.raises(ValueError, match="fraction"):
        nearest_rank(fraction, 10)


@given(st.lists(st.integers(min_value=0, max_value=255), min_size=1, max_size=200),
       st.sampled_from([0.0, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0]))
def test_the_firmware_histogram_reads_out_the_same_rank_where_its_bins_are_exact(samples, fraction):
    hist = LogHistogram()
    for s in samples:
        hist.record(s)
    assert hist.percentiles((fraction,)) == (percentile(sorted(samples), fraction),)
