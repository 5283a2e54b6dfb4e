"""A .tlog writer: every MAVLink frame sent and received, as MAVProxy and QGroundControl record them.

The .tlog format is a plain concatenation of records: an 8-byte big-endian timestamp (µs since the Unix
epoch, wall time) followed by the raw frame. pymavlink reads it with `mavutil.mavlink_connection(path)`
and `mavlogdump.py path`. Plug `TlogWriter.tap` into `MavEndpoint(frame_tap=...)`.

Used by both processes: the simulator's hil_sim.tlog and the
autopilot's gcs.tlog and autopilot_hil.tlog.
"""
from __future__ import annotations

import struct
import time
from collections.abc import Callable
from pathlib import Path

_STAMP = struct.Struct(">Q")


class TlogWriter:
    """Appends (timestamp, frame) records to `path`; buffered, closed by `close()` (idempotent)."""

    def __init__(self, path: Path, now_us: Callable[[], int] | None = None) -> None:
        self.path = Path(path)
        self._now_us = now_us or (lambda: time.time_ns() // 1000)
        self._fh = open(self.path, "wb")
        self.frames_in = 0
        self.frames_out = 0

    def tap(self, direction: str, frame: bytes) -> None:
        """The endpoint's frame tap: `direction` is "in" or "out"."""
        if self._fh is None:
            return
        self._fh.write(_STAMP.pack(self._now_us()) + frame)
        if direction == "in":
            self.frames_in += 1
        else:
            self.frames_out += 1

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None
