"""Progress of a campaign: a one-line bar with ETA on a terminal, a plain line per case otherwise."""
from __future__ import annotations

import sys
import time


def _duration(seconds: float) -> str:
    seconds = round(seconds)
    return f"{seconds // 60}m{seconds % 60:02d}s" if seconds >= 60 else f"{seconds}s"


class Progress:
    def __init__(self, total: int, stream=None, tty: bool | None = None, quiet: bool = False):
        self.total = total
        self.done = 0
        self.failed = 0
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty() if tty is None else tty
        self.quiet = quiet
        self.start = time.perf_counter()

    def rate_per_min(self) -> float:
        elapsed = time.perf_counter() - self.start
        return 60.0 * self.done / elapsed if elapsed > 0 else 0.0

    def update(self, case_id: str, status: str, passed: bool) -> None:
        self.done += 1
        self.failed += 0 if passed else 1
        if self.quiet:
            return
        elapsed = time.perf_counter() - self.start
        eta = elapsed / self.done * (self.total - self.done)
        if self.tty:
            width = 30
            filled = int(width * self.done / self.total) if self.total else width
            self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} "
                              f"{self.rate_per_min():.1f} cases/min  ETA {_duration(eta)}  failed {self.failed} ")
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(f"case {self.done}/{self.total} {case_id} {status}{'' if passed else ' FAIL'} "
                              f"(elapsed {_duration(elapsed)}, ETA {_duration(eta)})\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty and not self.quiet and self.done != self.total:
            self.stream.write("\n")
            self.stream.flush()
