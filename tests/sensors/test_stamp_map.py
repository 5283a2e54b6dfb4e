"""The real-time sensor mode's clock map: offset = the recent minimum of (receive time - stamp)."""
import pytest

from autopilot.app.stamp_map import StampMap


def test_the_offset_is_the_smallest_delay_seen():
    m = StampMap()
    for stamp, rx in ((0, 1_000_300), (50_000, 1_050_200), (100_000, 1_104_000)):   # 0.3, 0.2, 4 ms late
        m.observe(stamp, rx)
    assert m.offset_us == 1_000_200
    assert m.to_local_us(200_000) == 1_200_200 and m.to_simulator_us(1_200_200) == 200_000


def test_a_late_burst_does_not_move_the_offset():
    m = StampMap()
    m.observe(0, 1_000_200)
    m.roll()
    for k in range(1, 20):                 # a stall: 20 samples read together 250 ms late
        m.observe(k * 10_000, 1_000_200 + k * 10_000 + 250_000)
    m.roll()
    assert m.offset_us == 1_000_200


def test_the_offset_follows_a_lasting_shift_after_the_window():
    m = StampMap(window=4)
    m.observe(0, 1_000_200)
    m.roll()
    for frame in range(1, 5):             # the simulator gave up 2 s of steps: its time now lags by 2 s more
        m.observe(frame * 500_000, 1_000_200 + frame * 500_000 + 2_000_000)
        m.roll()
        assert m.offset_us == (1_000_200 if frame < 4 else 3_000_200)


def test_before_any_observation_simulator_time_is_zero_and_a_bad_window_is_refused():
    assert StampMap().to_simulator_us(123) == 0
    with pytest.raises(ValueError, match="window"):
        StampMap(window=0)


def test_reset_forgets_the_offset():
    m = StampMap()
    m.observe(0, 500)
    m.reset()
    assert m.offset_us is None
