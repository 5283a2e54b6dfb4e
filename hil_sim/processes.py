"""Child processes for the two-process bench: start with a log file, wait for readiness, stop for sure.

`stop()` is the one way a child ends from our side: SIGTERM (the bench processes then write their files
and exit), wait up to a grace period, SIGKILL, wait. Every child is waited for, so none is left as an
orphan or a zombie; the children also carry PR_SET_PDEATHSIG (firmware_iface.platform.process_control), so even a
SIGKILL of this process does not leave them running.
"""
from __future__ import annotations

import json
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

STOP_GRACE_S = 5.0
LOG_TAIL_LINES = 15


class HilRunError(RuntimeError):
    """A two-process run that could not start or did not end well; the message quotes the logs."""


@dataclass
class Child:
    """A started child: its name (for messages), command line, process and log file."""

    name: str
    argv: list[str]
    log_path: Path
    proc: subprocess.Popen = field(repr=False)
    _log_file: object = field(repr=False, default=None)
    terminated_by_us: bool = False

    @property
    def pid(self) -> int:
        return self.proc.pid

    @property
    def returncode(self) -> int | None:
        return self.proc.poll()

    def log_tail(self, lines: int = LOG_TAIL_LINES) -> str:
        try:
            text = self.log_path.read_text(errors="replace")
        except OSError:
            return ""
        return "\n".join(text.splitlines()[-lines:])

    def stop(self, grace_s: float = STOP_GRACE_S) -> int:
        """SIGTERM, wait `grace_s`, SIGKILL, wait; returns the exit status. Idempotent."""
        if self.proc.poll() is None:
            self.terminated_by_us = True
            self.proc.terminate()
            try:
                self.proc.wait(grace_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self._log_file is not None:
            self._log_file.close()
            self._log_file = None
        return self.proc.returncode


def start_child(name: str, argv: list[str], log_path: Path) -> Child:
    """Start `argv` with stdout and stderr into `log_path`, stdin closed."""
    log_file = open(log_path, "wb")
    try:
        proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=log_file, stderr=subprocess.STDOUT)
    except OSError as exc:
        log_file.close()
        raise HilRunError(f"cannot start the {name}: {exc}") from exc
    return Child(name=name, argv=argv, log_path=log_path, proc=proc, _log_file=log_file)


def wait_ready_file(child: Child, path: Path, timeout_s: float) -> dict:
    """The JSON a child writes to `path` once its link is open; HilRunError if it exits or times out."""
    deadline = time.monotonic() + timeout_s
    while True:
        if path.exists():
            try:
                return json.loads(path.read_text())
            except (OSError, ValueError):
                pass  # written by rename, so this is a file left from elsewhere: wait for ours
        status = child.returncode
        if status is not None:
            raise HilRunError(f"the {child.name} exited with status {status} before it was ready:\n"
                              f"{child.log_tail()}")
        if time.monotonic() > deadline:
            raise HilRunError(f"the {child.name} was not ready within {timeout_s:g} s:\n{child.log_tail()}")
        time.sleep(0.01)
