"""CPU load for timing measurements: one busy process per core, always stopped.

Each worker pins itself to its own CPU and spins. Three things make sure none is left behind: the
context manager stops them (terminate, then kill), each asks the kernel to kill it when its parent
dies (PR_SET_PDEATHSIG), and each exits by itself after `max_seconds`.
"""
from __future__ import annotations

import os
import subprocess
import sys

_WORKER = r"""
import ctypes, ctypes.util, os, sys, time
cpu, deadline = int(sys.argv[1]), time.monotonic() + float(sys.argv[2])
try:
    ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True).prctl(1, 9)  # PDEATHSIG = SIGKILL
except (OSError, AttributeError):
    pass
try:
    os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))  # load is never real-time
    os.sched_setaffinity(0, {cpu})
except OSError:
    pass
sys.stdout.write("busy\n")
sys.stdout.flush()
n = 0
while True:
    n += 1
    if n % 200_000 == 0 and time.monotonic() > deadline:
        break
"""


class CpuLoad:
    """`with CpuLoad():` keeps every CPU (or `cpus`) busy with one spinning process each.

    cpus: the CPUs to load (default: every CPU this process may use).
    max_seconds: a worker exits by itself after this long, even if never stopped.
    """

    def __init__(self, cpus: list[int] | None = None, max_seconds: float = 900.0) -> None:
        self.cpus = sorted(os.sched_getaffinity(0)) if cpus is None else list(cpus)
        if not self.cpus:
            raise ValueError("CpuLoad needs at least one CPU")
        if not 0 < max_seconds <= 3600:
            raise ValueError(f"CpuLoad max_seconds must be in (0, 3600], got {max_seconds!r}")
        self.max_seconds = max_seconds
        self._procs: list[subprocess.Popen] = []

    @property
    def pids(self) -> list[int]:
        """Process ids of the running workers."""
        return [p.pid for p in self._procs if p.poll() is None]

    def start(self) -> None:
        """Start the workers and return once each one is spinning."""
        try:
            for cpu in self.cpus:
                proc = subprocess.Popen(
                    [sys.executable, "-c", _WORKER, str(cpu), str(self.max_seconds)],
                    stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                    text=True)
                self._procs.append(proc)
            for proc in self._procs:
                if proc.stdout.readline().strip() != "busy":
                    raise RuntimeError(f"load worker {proc.pid} did not start")
        except BaseException:
            self.stop()
            raise

    def stop(self) -> None:
        """Stop every worker: terminate, wait up to 2 s, then kill. Safe to call twice."""
        for proc in self._procs:
            if proc.poll() is None:
                proc.terminate()
        for proc in self._procs:
            try:
                proc.wait(timeout=2.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=2.0)
            if proc.stdout is not None:
                proc.stdout.close()
        self._procs.clear()

    def __enter__(self) -> CpuLoad:
        self.start()
        return self

    def __exit__(self, *exc_info) -> None:
        self.stop()
