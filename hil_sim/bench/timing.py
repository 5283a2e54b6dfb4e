"""`auv-hil bench timing`: the executive on the wall clock, with the real control frame in it.

Runs the autopilot's task table (latch, frame = guidance + control, write, telemetry and
housekeeping in the slack) for --seconds at --rate-hz with the real-time settings applied, then
times the control frame alone in float and in fixed-point arithmetic, then the navigation task with the
frame over a recorded mems flight (hil_sim/bench/timing_nav.py; --nav-frames), then (if installed) runs
cyclictest for the same time as the operating system's floor. A stall witness on the other CPU
tells which late frames fell into a machine-wide stop (reported beside the raw figures). --load
keeps every core busy with one spinning process for all of it. Prints the figures, or one JSON
object with --json. docs/executive.md explains how to read them.
"""
from __future__ import annotations

import argparse
import json
import os
from fractions import Fraction

from firmware_iface.platform.clocks import DEFAULT_SPIN_NS, WallClock
from firmware_iface.platform.realtime import GcGuard, apply_realtime
from autopilot.executive import Executive, Task, period_for_rate_hz
from hil_sim.bench.timing_cyclictest import run_cyclictest
from hil_sim.bench.timing_load import CpuLoad
from hil_sim.bench.timing_witness import StallWitness, attribute_to_stalls
from hil_sim.cli_dispatch import CommandLineError

JITTER_P99_BAR_US = {False: 200.0, True: 1000.0}  # unloaded, loaded (DESIGN.md quality bars)
FRAME_COMPUTE_BAR_US = 1000.0  # float arithmetic
RT_PRIORITY = 80


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--seconds must be a number, got {text!r}") from None
    if not 0.5 <= value <= 3600:
        raise argparse.ArgumentTypeError(f"--seconds must be in 0.5..3600, got {text!r}")
    return value


def _rate(text: str) -> Fraction:
    try:
        value = Fraction(text)
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"--rate-hz must be a number, got {text!r}") from None
    if not 0 < value <= 1000:
        raise argparse.ArgumentTypeError(f"--rate-hz must be in (0, 1000], got {text!r}")
    return value


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seconds", type=_positive_seconds, default=10.0,
                        help="how long to run the loop (and cyclictest), s (default 10)")
    parser.add_argument("--rate-hz", type=_rate, default=Fraction(2),
                        help="base frame rate, Hz (default 2, the autopilot's)")
    parser.add_argument("--load", action="store_true",
                        help="keep every core busy with one spinning process for the whole run")
    parser.add_argument("--no-realtime", action="store_true",
                        help="do not apply SCHED_FIFO, affinity, mlockall, timer slack, CPU latency")
    parser.add_argument("--cpu", type=int, default=None,
                        help="CPU the loop is pinned to (default: the last one)")
    parser.add_argument("--spin-us", type=int, default=DEFAULT_SPIN_NS // 1000,
                        help="spin the last N µs before a release instead of sleeping (default %(default)s)")
    parser.add_argument("--compute-calls", type=int, default=2000,
                        help="calls of the control frame timed per arithmetic (default %(default)s)")
    parser.add_argument("--nav-frames", type=int, default=600,
                        help="frames of the recorded mems flight timed with the navigation task, per "
                             "arithmetic (default %(default)s = 5 min; 0 skips it)")
    parser.add_argument("--no-cyclictest", action="store_true", help="skip the cyclictest floor")
    parser.add_argument("--no-witness", action="store_true",
                        help="do not run the stall witness on another CPU")
    parser.add_argument("--cyclictest-interval-us", type=int, default=1000,
                        help="cyclictest's timer interval, µs (default %(default)s)")


def _load_frame(arith: str):
    """(frame_step, cfg, state, nav) for one arithmetic, or a string saying why it is unavailable."""
    try:
        from autopilot.frame import frame_step
        from autopilot.reference import reference_frame_setup
    except ImportError as exc:
        return f"autopilot.frame / autopilot.reference not importable ({exc})"
    try:
        cfg, state, nav = reference_frame_setup(arith)
        frame_step(cfg, state, nav)  # first call outside the measurement: imports, caches
    except Exception as exc:  # report any failure of the other module as a reason, never a number
        return f"reference_frame_setup({arith!r}) / frame_step failed: {type(exc).__name__}: {exc}"
    return frame_step, cfg, state, nav


def _time_frame(frame, calls: int, perf_ns) -> dict:
    """p50/p99/max (µs) of `calls` consecutive control frames."""
    frame_step, cfg, state, nav = frame
    samples = []
    for _ in range(calls):
        t0 = perf_ns()
        _cmd, state, _info = frame_step(cfg, state, nav)
        samples.append(perf_ns() - t0)
    samples.sort()
    rank = lambda f: samples[max(0, -(-(round(f * 1_000_000) * calls) // 1_000_000) - 1)]  # noqa: E731
    return {"p50": rank(0.5) / 1000, "p99": rank(0.99) / 1000, "max": samples[-1] / 1000, "calls": calls}


def _record_nav(frames: int):
    """The recorded mems flight's sample batches (timing_nav.record_batches), a reason string, or None (0)."""
    if frames == 0:
        return None
    try:
        from hil_sim.bench.timing_nav import record_batches
        return record_batches(frames)
    except Exception as exc:  # report any failure of the other modules as a reason, never a number
        return f"recording the mems flight failed: {type(exc).__name__}: {exc}"


def _time_nav(recorded, perf_ns) -> dict:
    """Per arithmetic: navigation + frame per frame (timing_nav.time_with_navigation), or why not."""
    if recorded is None:
        return {"skipped": "--nav-frames 0"}
    if isinstance(recorded, str):
        return {"unavailable": recorded}
    from hil_sim.bench.timing_nav import time_with_navigation
    batches, build = recorded
    return {arith: time_with_navigation(batches, build, arith, perf_ns) for arith in ("float", "fixed")}


def _build_table(executive_ref: list, frame, gc_guard: GcGuard) -> list[Task]:
    """The autopilot's table shape. The latched input and written output live in slots."""
    latched = [None]
    written = [None]
    outputs = [None]
    if isinstance(frame, tuple):
        frame_step, cfg, state0, nav = frame
        state = [state0]

        def control(k: int, release_ns: int) -> None:
            cmd, state[0], _info = frame_step(cfg, state[0], latched[0])
            written[0] = cmd
    else:
        nav = None

        def control(k: int, release_ns: int) -> None:  # frame unavailable: the slot stays empty
            written[0] = None

    def latch(k: int, release_ns: int) -> None:
        latched[0] = nav  # one consistent snapshot; the bench has no link, the sample is fixed

    def write(k: int, release_ns: int) -> None:
        outputs[0] = written[0]  # the actuator write; a skipped frame leaves it as it was

    def telemetry(k: int, release_ns: int) -> None:
        executive_ref[0].stats_snapshot()

    return [
        Task("latch", 1, 200, latch),
        Task("frame", 1, 2000, control),
        Task("write", 1, 200, write),
        Task("telemetry", 1, 5000, telemetry, slack=True),
        Task("housekeeping", 1, 10000, gc_guard.collect, slack=True),
    ]


def measure(args: argparse.Namespace) -> dict:
    """Run the whole benchmark; returns the figures as a JSON-ready dict."""
    cpus = sorted(os.sched_getaffinity(0))
    cpu = cpus[-1] if args.cpu is None else args.cpu
    if cpu not in cpus:
        raise CommandLineError(f"--cpu {cpu} is not one this process may use {cpus}")
    if not 0 <= args.spin_us <= 50_000:
        raise CommandLineError(f"--spin-us must be in 0..50000, got {args.spin_us}")
    if not 1 <= args.compute_calls <= 1_000_000:
        raise CommandLineError(f"--compute-calls must be in 1..1000000, got {args.compute_calls}")
    if not 0 <= args.nav_frames <= 100_000:
        raise CommandLineError(f"--nav-frames must be in 0..100000, got {args.nav_frames}")
    if not 100 <= args.cyclictest_interval_us <= 1_000_000:
        raise CommandLineError("--cyclictest-interval-us must be in 100..1000000")
    witness_cpus = [c for c in cpus if c != cpu]
    loaded = bool(args.load)
    bar_us = JITTER_P99_BAR_US[loaded]

    frames = {arith: _load_frame(arith) for arith in ("float", "fixed")}
    nav_batches = _record_nav(args.nav_frames)
    clock = WallClock(spin_ns=args.spin_us * 1000)
    gc_guard = GcGuard(perf_ns=clock.perf_ns)
    executive_ref: list = [None]
    executive = Executive(_build_table(executive_ref, frames["float"], gc_guard), clock, clock,
                          period_for_rate_hz(args.rate_hz), overrun_log_size=64,
                          trace_size=int(args.seconds * args.rate_hz) + 4)
    executive_ref[0] = executive
    witness = StallWitness(witness_cpus[0], args.seconds + 0.5) \
        if witness_cpus and not args.no_witness else None

    realtime = None
    load = CpuLoad() if loaded else None
    try:
        if not args.no_realtime:
            realtime = apply_realtime(priority=RT_PRIORITY, cpus=[cpu], lock_memory=True,
                                      timer_slack_ns=1, cpu_latency_us=0)
        gc_guard.freeze()
        if load is not None:
            load.start()
        if witness is not None:
            witness.start()
        with gc_guard:
            t0_ns = clock.now_ns() + 20_000_000  # frame 0 is a real sleep-and-release too
            executive.start(t0_ns)
            executive.run(until_ns=t0_ns + round(args.seconds * 1e9))
            if witness is not None:
                witness.stop()
            compute = {}
            for arith, frame in frames.items():
                compute[arith] = _time_frame(frame, args.compute_calls, clock.perf_ns) \
                    if isinstance(frame, tuple) else None
            with_nav = _time_nav(nav_batches, clock.perf_ns)
        floor = {"available": False, "reason": "skipped (--no-cyclictest)"} if args.no_cyclictest \
            else run_cyclictest(args.seconds, priority=None if args.no_realtime else RT_PRIORITY,
                                cpu=cpu, interval_us=args.cyclictest_interval_us)
    finally:
        if witness is not None:
            witness.stop()
        if load is not None:
            load.stop()
        if realtime is not None:
            realtime.close()

    snap = executive.stats_snapshot()
    if witness is None:
        stalls = {"witness": "none (--no-witness)" if args.no_witness else "none (one CPU only)"}
    elif "error" in witness.result():
        stalls = {"witness": witness.result()["error"]}
    else:
        stalls = {"witness": f"cpu {witness.cpu}, wake-up every {witness.interval_us} µs, "
                             f"gap > {witness.threshold_us} µs noted",
                  **attribute_to_stalls(executive, witness.result(), bar_us)}
    float_compute = compute["float"]
    if float_compute is not None:
        # the loop's own frame task: once per period, with caches gone cold in between
        in_loop = snap["tasks"]["frame"]
        float_compute["in_loop"] = {"p50": in_loop["p50_us"], "max": in_loop["max_us"],
                                    "runs": in_loop["runs"]}
    return {
        "bench": "timing",
        "seconds": args.seconds,
        "rate_hz": float(args.rate_hz),
        "load_processes": len(cpus) if loaded else 0,
        "cpus": len(cpus),
        "loop_cpu": cpu,
        "realtime": realtime.as_dict() if realtime is not None else None,
        "gc": gc_guard.stats(),
        "frames": snap["frames"],
        "overruns": snap["overruns"],
        "skips": snap["skips"],
        "jitter_us": snap["jitter_us"],
        "frame_compute_us": {
            arith: compute[arith] if compute[arith] is not None else {"unavailable": frames[arith]}
            for arith in ("float", "fixed")
        },
        "frame_compute_with_nav_us": with_nav,
        "executive": snap,
        "stalls": stalls,
        "cyclictest": floor,
        "bars": {
            "jitter_p99_us_limit": bar_us,
            "jitter_p99_ok": snap["jitter_us"]["p99"] <= bar_us,
            "zero_overruns": snap["overruns"] == 0,
            "frame_compute_float_max_us_limit": FRAME_COMPUTE_BAR_US,
            "frame_compute_float_ok": None if float_compute is None
            else max(float_compute["max"], float_compute["in_loop"]["max"]) <= FRAME_COMPUTE_BAR_US,
            "frame_compute_nav_float_p99_us_limit": FRAME_COMPUTE_BAR_US,
            "frame_compute_nav_float_p99_ok": None if "p99" not in with_nav.get("float", {})
            else with_nav["float"]["p99"] <= FRAME_COMPUTE_BAR_US,
            # issue 11: the filter in Q16.16 too (the emulation's speed, docs/fixed-point.md)
            "frame_compute_nav_fixed_p99_us_limit": FRAME_COMPUTE_BAR_US,
            "frame_compute_nav_fixed_p99_ok": None if "p99" not in with_nav.get("fixed", {})
            else with_nav["fixed"]["p99"] <= FRAME_COMPUTE_BAR_US,
        },
    }


def _print_text(r: dict) -> None:
    rt = r["realtime"]
    if rt is None:
        rt_text = "none (--no-realtime)"
    else:
        parts = [f"SCHED_FIFO {rt['sched_fifo_priority']}" if rt["sched_fifo_priority"] else "SCHED_OTHER",
                 f"cpu {rt['cpu_affinity']}" if rt["cpu_affinity"] else "any cpu",
                 "mlockall" if rt["memory_locked"] else "no mlockall",
                 f"cpu latency {rt['cpu_latency_us']} µs" if rt["cpu_latency_us"] is not None else ""]
        rt_text = ", ".join(p for p in parts if p)
    load = f"{r['load_processes']} busy processes" if r["load_processes"] else "none"
    j = r["jitter_us"]
    print(f"timing bench: {r['seconds']:g} s at {r['rate_hz']:g} Hz on {r['cpus']} cores, load: {load}")
    print(f"  real-time settings: {rt_text}; gc frozen ({r['gc']['frozen_objects']} objects), "
          f"collected in the slack, max pause {r['gc']['max_pause_us']:.1f} µs")
    print(f"  release jitter    p50 {j['p50']:9.1f} µs   p99 {j['p99']:9.1f} µs   max {j['max']:9.1f} µs"
          f"   ({r['frames']} frames)")
    print(f"  overruns {r['overruns']}   skips {r['skips']}")
    for item in r["executive"]["recent_overruns"]:
        print(f"    overrun: frame {item['frame']} finished {item['late_us']:.1f} µs after the next "
              f"release; longest task {item['longest_task']} {item['longest_us']:.1f} µs")
    st = r["stalls"]
    if "late_frames" not in st:
        print(f"  stall witness: {st['witness']}")
    else:
        js = st["jitter_us_outside_machine_stalls"]
        print(f"  stall witness ({st['witness']}): {st['witness_gaps']} gaps, longest "
              f"{st['witness_longest_gap_ms']:.1f} ms; {len(st['late_frames'])} frames late beyond the bar, "
              f"{st['late_frames_in_machine_stalls']} of them inside a machine-wide stall")
        print(f"  jitter outside machine stalls  p50 {js['p50']:9.1f} µs   p99 {js['p99']:9.1f} µs   "
              f"max {js['max']:9.1f} µs   (beside, not instead of, the raw figures above)")
        print(f"  unexplained overruns {st['unexplained_overruns']}")
    for arith in ("float", "fixed"):
        c = r["frame_compute_us"][arith]
        if "unavailable" in c:
            print(f"  frame compute ({arith:5s}) unavailable: {c['unavailable']}")
        else:
            print(f"  frame compute ({arith:5s}) p50 {c['p50']:9.1f} µs   p99 {c['p99']:9.1f} µs   "
                  f"max {c['max']:9.1f} µs   ({c['calls']} calls back to back)")
            if "in_loop" in c:
                print(f"  frame compute ({arith:5s}) p50 {c['in_loop']['p50']:9.1f} µs   "
                      f"{'':16s}max {c['in_loop']['max']:9.1f} µs   ({c['in_loop']['runs']} frames "
                      "in the loop, cold caches)")
    nav = r["frame_compute_with_nav_us"]
    if "float" not in nav:
        print(f"  frame compute with navigation: {nav.get('skipped') or nav.get('unavailable')}")
    for arith in ("float", "fixed") if "float" in nav else ():
        c = nav[arith]
        n = c["navigation_only"]
        print(f"  frame + navigation ({arith:5s}) p50 {c['p50']:9.1f} µs   p99 {c['p99']:9.1f} µs   "
              f"max {c['max']:9.1f} µs   ({c['frames']} frames of a mems flight, {c['samples_per_frame']:.1f} "
              f"samples each; the filter alone p50 {n['p50']:.1f} / p99 {n['p99']:.1f} µs)")
    ct = r["cyclictest"]
    if not ct["available"]:
        print(f"  cyclictest (OS floor): {ct['reason']}")
    elif "error" in ct:
        print(f"  cyclictest (OS floor): {ct['error']}")
    else:
        lat = ct["latency_us"]
        print(f"  cyclictest (OS floor) p50 {lat['p50']:9d} µs   p99 {lat['p99']:9d} µs   "
              f"max {lat['max']:9d} µs   ({ct['samples']} wake-ups every {ct['interval_us']} µs)")
    b = r["bars"]
    compute_ok = b["frame_compute_float_ok"]
    print(f"  bars: jitter p99 <= {b['jitter_p99_us_limit']:g} µs: "
          f"{'met' if b['jitter_p99_ok'] else 'NOT met'};"
          f" zero overruns: {'met' if b['zero_overruns'] else 'NOT met'};"
          f" frame compute (float) max <= {b['frame_compute_float_max_us_limit']:g} µs (both ways): "
          f"{'unavailable' if compute_ok is None else 'met' if compute_ok else 'NOT met'}")
    for arith in ("float", "fixed"):
        nav_ok = b[f"frame_compute_nav_{arith}_p99_ok"]
        print(f"        frame + navigation ({arith}) p99 <= {b[f'frame_compute_nav_{arith}_p99_us_limit']:g} µs: "
              f"{'unavailable' if nav_ok is None else 'met' if nav_ok else 'NOT met'}")


def run(args: argparse.Namespace) -> int:
    result = measure(args)
    if args.json:
        print(json.dumps(result))
    else:
        _print_text(result)
    return 0
