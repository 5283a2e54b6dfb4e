"""What a bench child process needs from the OS: stop cleanly on a signal, and never outlive its parent.

Both HIL processes (auv-autopilot, auv-sim) use these in their composition roots:
- `StopFlag.install()`: SIGTERM and SIGINT set a flag that the process's loop checks (at least every
  200 ms), so a stop request still writes the run folder's files and closes the link; a second Ctrl-C
  raises KeyboardInterrupt, so a stuck process can still be interrupted by hand (a parent that stops
  its children sends SIGTERM, then SIGKILL after a grace period).
- `die_with_parent(pid)`: Linux PR_SET_PDEATHSIG, so that a child started by `auv-hil run` receives
  SIGTERM when that parent dies, even by SIGKILL: no orphan keeps a port or a pty open.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import logging
import os
import signal

log = logging.getLogger(__name__)
_PR_SET_PDEATHSIG = 1


class StopFlag:
    """Set by SIGTERM / SIGINT (after `install`), or by `request`; read by the loops via `is_set()`."""

    def __init__(self) -> None:
        self.signal_number: int | None = None
        self._set = False

    def is_set(self) -> bool:
        return self._set

    def __call__(self) -> bool:
        return self._set

    def request(self, signal_number: int | None = None) -> None:
        """Ask the loop to stop (as a signal would)."""
        self.signal_number = signal_number
        self._set = True

    def _handler(self, signum, _frame) -> None:
        if self._set and signum == signal.SIGINT and self.signal_number == signal.SIGINT:
            raise KeyboardInterrupt("Ctrl-C twice")
        if not self._set:
            self.request(signum)

    def install(self) -> StopFlag:
        """Route SIGTERM and SIGINT to this flag; returns self. Call from the main thread."""
        signal.signal(signal.SIGTERM, self._handler)
        signal.signal(signal.SIGINT, self._handler)
        return self

    @property
    def exit_status(self) -> int:
        """The conventional status of a process stopped by this flag's signal (128 + n), 0 if none."""
        return 128 + self.signal_number if self.signal_number else 0


def die_with_parent(parent_pid: int, sig: int = signal.SIGTERM) -> bool:
    """Have the kernel send `sig` to this process when its parent dies; True if it is armed.

    `parent_pid` is the pid the parent gave us: if our parent is already another process (the real
    parent died before we got here), the signal is sent to ourselves at once. Where prctl is not
    available (not Linux) it logs one line and returns False.
    """
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name, use_errno=True) if name else None
    except OSError:
        libc = None
    if libc is None or not hasattr(libc, "prctl") or libc.prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0) != 0:
        log.warning("parent-death signal not available; this process will not stop by itself if its parent dies")
        return False
    if os.getppid() != parent_pid:
        os.kill(os.getpid(), sig)
    return True
