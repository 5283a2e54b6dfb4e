"""Real-time sensor mode: the simulator's sample stamps on this process's monotonic clock.

    offset_us = min over the last `window` frames of (receive time - stamp)
    local_us = stamp + offset_us;  simulator_us = local_us - offset_us

Observed only on samples the simulator sends when they fall due (AHRS, depth, DVL, the boundary marker),
not on position fixes, whose stamp is their earlier measurement time. The minimum is the clocks' offset
plus the link's smallest delivery time (about 0.1-0.3 ms on loopback UDP): a datagram delayed by a stall
or read in a burst reads larger and does not move it. The window lets the offset follow a simulator that
gave up steps after a long stop (its time then stays behind the wall): with 8 frames of 500 ms, within 4 s.
A new lower value takes effect at once.
"""
from __future__ import annotations

from collections import deque

WINDOW_FRAMES = 8


class StampMap:
    """Offset between the simulator's sample time and the local monotonic clock (integer µs)."""

    def __init__(self, window: int = WINDOW_FRAMES) -> None:
        if window < 1:
            raise ValueError(f"window must be at least one frame, got {window!r}")
        self._frame_mins: deque = deque(maxlen=window)
        self._current: int | None = None
        self.offset_us: int | None = None
        self.observations = 0

    def observe(self, stamp_us: int, rx_us: int) -> None:
        """A sample stamped `stamp_us` (simulator time) was read at local `rx_us`."""
        d = rx_us - stamp_us
        if self._current is None or d < self._current:
            self._current = d
        if self.offset_us is None or d < self.offset_us:
            self.offset_us = d
        self.observations += 1

    def roll(self) -> None:
        """Close the frame's observations (once per frame): the offset is the window's minimum."""
        if self._current is not None:
            self._frame_mins.append(self._current)
            self._current = None
        if self._frame_mins:
            self.offset_us = min(self._frame_mins)

    def reset(self) -> None:
        """A new stream: nothing known."""
        self._frame_mins.clear()
        self._current = None
        self.offset_us = None

    def to_local_us(self, stamp_us: int) -> int:
        return stamp_us + self.offset_us

    def to_simulator_us(self, local_us: int) -> int:
        """The simulator time of a local time (0 before the first observation)."""
        if self.offset_us is None:
            return 0
        return max(0, local_us - self.offset_us)
