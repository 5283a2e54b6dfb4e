"""`auv-hil bench all [--markdown docs/benchmarks.md]`: every benchmark, run as the command a reader would
type, and its figures written down with the date, the machine and that command.

Each row of BENCH_RUNS is one `auv-hil bench NAME --json ...` process; its JSON is reduced to the figures
the quality bars of the design are about. A benchmark that fails is written down as failed, with its exit
status; the others still run. Figures are measured, never edited: re-run the command to refresh the page.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class BenchRun:
    name: str
    argv: tuple[str, ...]            # after `auv-hil bench NAME`
    figures: Callable[[dict], list[tuple[str, str, str]]]   # JSON -> [(figure, value, bar)]


def _bar(ok) -> str:
    return "n/a" if ok is None else ("met" if ok else "NOT met")


def _plant_figures(r: dict) -> list[tuple[str, str, str]]:
    return [
        ("RK4 steps per second (batch)", f"{r['steps_per_s']:,.0f}",
         f"≥ {r['bar_steps_per_s']:,}: {_bar(r['meets_bar'])}"),
        ("µs per step: median / p99 / max", f"{r['median_us_per_step']:.1f} / {r['p99_us_per_step']:.1f} / "
                                            f"{r['max_us_per_step']:.1f}", ""),
        ("real-time factor of the plant alone", f"{r['realtime_factor']:,.0f}×", ""),
    ]


def _timing_figures(r: dict) -> list[tuple[str, str, str]]:
    jitter, bars = r["jitter_us"], r["bars"]
    rows = [
        ("frames / overruns / skips", f"{r['frames']} / {r['overruns']} / {r['skips']}",
         f"zero overruns: {_bar(bars['zero_overruns'])}"),
        ("release jitter p50 / p99 / max (µs)", f"{jitter['p50']:.1f} / {jitter['p99']:.1f} / {jitter['max']:.1f}",
         f"p99 ≤ {bars['jitter_p99_us_limit']:.0f} µs: {_bar(bars['jitter_p99_ok'])}"),
    ]
    for arith in ("float", "fixed"):
        c = r["frame_compute_us"].get(arith)
        if c is not None:
            bar = (f"max ≤ {bars['frame_compute_float_max_us_limit']:.0f} µs: {_bar(bars['frame_compute_float_ok'])}"
                   if arith == "float" else "")
            in_loop = c.get("in_loop") or {}
            label = f"frame compute, {arith} (µs): p50 / p99 / max back to back"
            value = f"{c['p50']:.1f} / {c['p99']:.1f} / {c['max']:.1f}"
            if "max" in in_loop:
                label += " / max in the 2 Hz loop"
                value += f" / {in_loop['max']:.1f}"
            rows.append((label, value, bar))
    for arith, c in (r.get("frame_compute_with_nav_us") or {}).items():
        if isinstance(c, dict) and "p99" in c:
            bar = (f"p99 ≤ {bars['frame_compute_nav_float_p99_us_limit']:.0f} µs: "
                   f"{_bar(bars['frame_compute_nav_float_p99_ok'])}" if arith == "float" else "")
            rows.append((f"frame + navigation, {arith} (µs): p50 / p99 / max over {c['frames']} frames of a "
                         f"mems flight ({c['samples_per_frame']:.1f} samples each)",
                         f"{c['p50']:.1f} / {c['p99']:.1f} / {c['max']:.1f}", bar))
    cyclic = r.get("cyclictest") or {}
    if isinstance(cyclic.get("latency_us"), dict):
        lat = cyclic["latency_us"]
        rows.append(("cyclictest latency p50 / p99 / max (µs), same run", f"{lat['p50']} / {lat['p99']} / "
                                                                           f"{lat['max']}", ""))
    return rows


def _hil_figures(r: dict) -> list[tuple[str, str, str]]:
    return [
        ("lockstep real-time factor (loop)", f"{r['realtime_factor']:.1f}×",
         f"≥ {r['bar_realtime_factor']}×: {_bar(r['meets_bar'])}"),
        ("real-time factor end to end (process start to exit)", f"{r['realtime_factor_end_to_end']:.1f}×", ""),
        ("simulated / wall time (s)", f"{r['sim_time_s']:.1f} / {r['loop_wall_s']:.2f}", ""),
        ("every waypoint captured", str(r["all_reached"]), ""),
    ]


def _campaign_figures(r: dict) -> list[tuple[str, str, str]]:
    rows = []
    for run in r["runs"]:
        rows.append((f"{r['cases']} cases of robustness.toml, {run['workers']} worker(s): wall s, cases/min, speed-up",
                     f"{run['wall_s']:.1f} / {run['cases_per_min']:.1f} / {run['speedup']:.2f}×",
                     "results identical" if run["same_results"] else "RESULTS DIFFER"))
    best = max(run["cases_per_min"] for run in r["runs"])
    rows.append(("CPU s per case (serial)", f"{r['runs'][0]['cpu_s_per_case']:.2f}",
                 f"goal {r['goal_cases_per_min']:.0f} cases/min: {_bar(best >= r['goal_cases_per_min'])}"))
    return rows


BENCH_RUNS = (
    BenchRun("plant", ("--steps", "20000"), _plant_figures),
    BenchRun("timing", ("--seconds", "10"), _timing_figures),
    BenchRun("hil", ("--scenario", "paper-current", "--link", "udp", "--repeat", "3"), _hil_figures),
    BenchRun("campaign", ("--cases", "8", "--workers", "1,2"), _campaign_figures),
)


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--markdown", type=Path, metavar="FILE", help="write the page here (e.g. docs/benchmarks.md)")
    parser.add_argument("--only", action="append", choices=[b.name for b in BENCH_RUNS], default=None,
                        help="run only this benchmark (repeatable)")


def machine() -> dict:
    """What the figures were measured on."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": model, "cpus": os.cpu_count(), "os": f"{platform.system()} {platform.release()}",
            "python": platform.python_version(), "load_average_1min": round(os.getloadavg()[0], 2)}


def run_one(bench: BenchRun) -> dict:
    """Runs `auv-hil bench NAME --json ARGS` as a process; {command, status, result | error, wall_s}."""
    command = ("auv-hil", "bench", bench.name, *bench.argv, "--json")
    argv = [sys.executable, "-m", "hil_sim.cli_hil", *command[1:]]
    t0 = time.monotonic()
    done = subprocess.run(argv, capture_output=True, text=True)
    out = {"name": bench.name, "command": " ".join(command), "status": done.returncode,
           "wall_s": round(time.monotonic() - t0, 1)}
    try:
        out["result"] = json.loads(done.stdout)
    except json.JSONDecodeError:
        tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
        out["error"] = f"exit status {done.returncode}: {tail}"
    return out


def markdown(runs: list[dict], host: dict, started_utc: str, command: str) -> str:
    lines = [
        "# Benchmarks",
        "",
        f"Generated on {started_utc} by `{command}` (hil_sim/bench/all.py).",
        "Every figure below is what that run measured; re-run the command to refresh the page. Timing figures",
        "depend on the machine and on what else ran on it (load average below): compare runs on one machine only.",
        "",
        "| machine | |",
        "|---|---|",
        f"| CPU | {host['cpu']} ({host['cpus']} logical CPUs) |",
        f"| OS | {host['os']} |",
        f"| Python | {host['python']} |",
        f"| load average (1 min) at start | {host['load_average_1min']} |",
        "",
    ]
    for r in runs:
        lines += [f"## {r['name']}", "", f"`{r['command']}` ({r['wall_s']} s)", ""]
        if "result" not in r:
            lines += [f"FAILED: {r['error']}", ""]
            continue
        bench = next(b for b in BENCH_RUNS if b.name == r["name"])
        lines += ["| figure | measured | bar |", "|---|---|---|"]
        lines += [f"| {figure} | {value} | {bar} |" for figure, value, bar in bench.figures(r["result"])]
        lines.append("")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    started = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    host = machine()
    chosen = [b for b in BENCH_RUNS if args.only is None or b.name in args.only]
    runs = []
    for bench in chosen:
        print(f"auv-hil bench all: {bench.name} ...", file=sys.stderr, flush=True)
        runs.append(run_one(bench))
    command = "auv-hil bench all" + "".join(f" --only {b.name}" for b in chosen if args.only) + \
              (f" --markdown {args.markdown}" if args.markdown else "")
    text = markdown(runs, host, started, command)
    if args.json:
        print(json.dumps({"machine": host, "started_utc": started, "runs": runs}, indent=2))
    else:
        print(text)
    if args.markdown is not None:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        args.markdown.write_text(text)
    return 0 if all("result" in r for r in runs) else 1
