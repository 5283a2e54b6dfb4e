"""The bench's per-frame record of what the autopilot commanded and reported (for plots and chattering).

The class is defined on the autopilot's side (autopilot.app.frame_log), because the autopilot process
writes frames.csv in a two-process run and may not import hil_sim; this name stays for the bench.
"""
from autopilot.app.frame_log import FRAME_COLUMNS, FrameLog, FrameLogFileError

__all__ = ["FRAME_COLUMNS", "FrameLog", "FrameLogFileError"]
