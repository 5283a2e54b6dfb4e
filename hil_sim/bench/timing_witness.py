"""A stall witness: a second process on another CPU that notes when the whole machine stopped.

On a virtual machine the hypervisor can stop every virtual CPU at once for tens of ms; no guest
setting can prevent it, and a release that falls into such a stall is late whatever the executive
does. The witness wakes every `interval_us` on an absolute schedule at real-time priority on a CPU
other than the loop's and records each wake-up later than `threshold_us`, with its monotonic time
(CLOCK_MONOTONIC is one clock for every process). The timing bench then marks each late frame of its
own loop whose wait overlaps such a window as "coincides with a stall seen on the other CPU" — reported beside
the raw figures, never instead of them.
"""
from __future__ import annotations

import json
import subprocess
import sys

from autopilot.executive import Executive
from hil_sim.percentiles import summary

_WITNESS = r"""
import ctypes, ctypes.util, json, os, sys, time
cpu, seconds = int(sys.argv[1]), float(sys.argv[2])
interval_ns, threshold_ns = int(sys.argv[3]), int(sys.argv[4])
try:
    ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True).prctl(1, 9)  # PDEATHSIG = SIGKILL
except (OSError, AttributeError):
    pass
notes = []
try:
    os.sched_setaffinity(0, {cpu})
except OSError as exc:
    notes.append(f"affinity: {exc}")
try:
    os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(80))
except OSError as exc:
    notes.append(f"SCHED_FIFO: {exc}")
sys.stdout.write("ready\n"); sys.stdout.flush()
gaps = []
now = time.monotonic_ns
t0 = now(); end = t0 + int(seconds * 1e9); k = 0; wakes = 0
while True:
    k += 1
    target = t0 + k * interval_ns
    if target > end or len(gaps) >= 100000:
        break
    asleep = now()
    if target > asleep:
        time.sleep((target - asleep) / 1e9)
    woke = now()
    wakes += 1
    if woke - target > threshold_ns:
        gaps.append((asleep, woke))  # the witness could not run somewhere in this window
        k = (woke - t0) // interval_ns  # resume on the grid, no burst
print(json.dumps({"gaps": gaps, "wakes": wakes, "notes": notes}))
"""


class StallWitness:
    """`with StallWitness(cpu, seconds) as w: ...` then `w.result()`; see the module docstring."""

    def __init__(self, cpu: int, seconds: float, interval_us: int = 1_000, threshold_us: int = 2_000) -> None:
        self.cpu = cpu
        self.seconds = seconds
        self.interval_us = interval_us
        self.threshold_us = threshold_us
        self._proc: subprocess.Popen | None = None
        self._result: dict | None = None

    def start(self) -> None:
        """Start the witness and return once it runs."""
        self._proc = subprocess.Popen(
            [sys.executable, "-c", _WITNESS, str(self.cpu), str(self.seconds),
             str(self.interval_us * 1000), str(self.threshold_us * 1000)],
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if self._proc.stdout.readline().strip() != "ready":
            self.stop()
            raise RuntimeError("the stall witness did not start")

    def stop(self) -> None:
        """Collect the witness's report (waiting for its end), or kill it if it does not end."""
        proc, self._proc = self._proc, None
        if proc is None:
            return
        try:
            out, err = proc.communicate(timeout=self.seconds + 10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            self._result = {"error": "the stall witness did not finish"}
            return
        try:
            self._result = json.loads(out)
        except ValueError:
            self._result = {"error": f"the stall witness failed: {err.strip()[-300:]}"}

    def result(self) -> dict:
        """{"gaps": [(asleep_ns, woke_ns), ...], "wakes": n, "notes": [...]} or {"error": ...}.

        Each gap is a window (CLOCK_MONOTONIC ns) in which the witness went to sleep and woke more
        than threshold_us after its target: the machine did not run it somewhere in there.
        """
        return self._result if self._result is not None else {"error": "the witness has not run"}

    def __enter__(self) -> StallWitness:
        self.start()
        return self

    def __exit__(self, *exc_info) -> None:
        if exc_info[0] is not None and self._proc is not None:
            self._proc.kill()
        self.stop()


def overlapping_gap(gaps: list, t_from_ns: int, t_to_ns: int) -> tuple[int, int] | None:
    """The first witness gap (asleep_ns, woke_ns) that overlaps [t_from_ns, t_to_ns], or None."""
    for asleep, woke in gaps:
        if asleep <= t_to_ns and woke >= t_from_ns:
            return asleep, woke
    return None


def attribute_to_stalls(executive: Executive, witness: dict, bar_us: float) -> dict:
    """Which late frames and overruns coincide with a stall the witness saw on the other CPU.

    An overrun is explained when the witness saw the machine stop during it, or when its longest
    task was over its budget (then the software is at fault, and the task is named).

    A frame counts as "late in a machine stall" when it started more than `bar_us` after its
    release and its wait overlaps a witness gap; the jitter outside stalls leaves only those out.
    Uses the executive's frame trace, so lateness is measured exactly as its jitter is.
    """
    gaps = witness.get("gaps", [])
    bar_ns = bar_us * 1000
    kept, late_frames = [], []
    for k, release, start, _finish in executive.trace():
        late = start - release
        gap = overlapping_gap(gaps, release, start) if late > bar_ns else None
        if late > bar_ns:
            late_frames.append({"frame": k, "late_us": late / 1000,
                                "machine_stall_ms": None if gap is None else (gap[1] - gap[0]) / 1e6})
        if gap is None:
            kept.append(late)
    overruns = []
    snap = executive.stats_snapshot()
    for item in snap["recent_overruns"]:
        k = item["frame"]
        window_end = executive.release_ns(k + 1) + int(item["late_us"] * 1000)
        gap = overlapping_gap(gaps, executive.release_ns(k), window_end)
        task = snap["tasks"].get(item["longest_task"])
        overruns.append({**item, "machine_stall_ms": None if gap is None else (gap[1] - gap[0]) / 1e6,
                         "longest_task_over_budget": task is not None
                         and item["longest_us"] > task["budget_us"]})
    return {
        "witness_gaps": len(gaps),
        "witness_longest_gap_ms": max(((w - a) / 1e6 for a, w in gaps), default=0.0),
        "late_frames": late_frames,
        "late_frames_in_machine_stalls": sum(1 for f in late_frames if f["machine_stall_ms"] is not None),
        "jitter_us_outside_machine_stalls": summary(kept, per_unit=1000, empty=0.0),
        "overruns": overruns,
        # explained: the machine stopped (witness), or a task broke its budget (software, named)
        "unexplained_overruns": sum(1 for o in overruns if o["machine_stall_ms"] is None
                                    and not o["longest_task_over_budget"])
        + max(0, executive.overruns - len(overruns)),
    }
