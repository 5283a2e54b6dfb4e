"""Run Debian's `cyclictest` (package rt-tests), the operating system's wake-up latency floor.

cyclictest sleeps on an absolute timer at a fixed interval in a real-time thread and records how
late each wake-up is: the best any user-space loop on this machine can do. The timing bench runs it
for the same time, priority, CPU and load as its own loop and reports it beside its own jitter.
"""
from __future__ import annotations

import shutil
import subprocess

from hil_sim.percentiles import nearest_rank

HISTOGRAM_US = 10_000  # latencies above 10 ms are counted as overflows (their max is still exact)


def parse_output(text: str) -> dict:
    """Latency figures (µs) from `cyclictest -q -h N` output: min, avg, p50, p99, max, samples."""
    counts: dict[int, int] = {}
    header: dict[str, int] = {}
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("#"):
            key, _, value = line[1:].partition(":")
            value = value.strip().split()
            if value and value[0].isdigit():
                header[key.strip()] = int(value[0])
        elif line:
            parts = line.split()
            if len(parts) >= 2 and parts[0].isdigit() and parts[1].isdigit():
                counts[int(parts[0])] = int(parts[1])
    if "Total" not in header or "Max Latencies" not in header:
        raise ValueError("cyclictest output has no '# Total' / '# Max Latencies' summary")
    total = header["Total"]
    overflows = header.get("Histogram Overflows", 0)

    def percentile(fraction: float) -> int:
        rank = nearest_rank(fraction, total)
        seen = 0
        for latency_us in sorted(counts):
            seen += counts[latency_us]
            if seen >= rank:
                return latency_us
        return header["Max Latencies"]  # the rank falls among the overflows

    return {
        "samples": total,
        "overflows": overflows,
        "latency_us": {
            "min": header.get("Min Latencies", 0),
            "avg": header.get("Avg Latencies", 0),
            "p50": percentile(0.5) if total else 0,
            "p99": percentile(0.99) if total else 0,
            "max": header["Max Latencies"],
        },
    }


def run_cyclictest(seconds: float, *, priority: int | None, cpu: int | None,
                   interval_us: int = 1_000) -> dict:
    """Run cyclictest for `seconds` (one thread); returns a JSON-ready dict.

    {"available": False, "reason": ...} when it is not installed; otherwise the command, the
    interval and the parsed figures, or an "error" if it failed.
    """
    exe = shutil.which("cyclictest")
    if exe is None:
        return {"available": False,
                "reason": "cyclictest is not installed (Debian package rt-tests)"}
    cmd = [exe, "-q", "-m", "-t", "1", "-i", str(interval_us), "-D", str(max(1, round(seconds))),
           "-h", str(HISTOGRAM_US)]
    if priority is not None:
        cmd += ["-p", str(priority)]
    if cpu is not None:
        cmd += ["-a", str(cpu)]
    result = {"available": True, "command": " ".join(cmd), "interval_us": interval_us}
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=seconds + 30,
                              stdin=subprocess.DEVNULL)
    except (OSError, subprocess.TimeoutExpired) as exc:
        result["error"] = f"cyclictest did not run: {exc}"
        return result
    if done.returncode != 0:
        result["error"] = f"cyclictest exited {done.returncode}: {done.stderr.strip()[-300:]}"
        return result
    try:
        result.update(parse_output(done.stdout))
    except ValueError as exc:
        result["error"] = str(exc)
    return result
