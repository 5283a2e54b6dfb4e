"""`auv-hil bench plant`: microseconds per RK4 step of the full 6-DOF model, and steps per second.

Two measurements of the same stepping, with the garbage collector left as in a real run:
  * per step: every plant.step() timed alone with perf_counter_ns -> median, p99, max (these include the
    timer's own cost, reported as timer_overhead_us);
  * batch: N steps timed as one block -> mean us/step and steps/s (the throughput figure for the bar).
The default workload is the full model in use: 1.5 kn current toward 020, rudder 10 deg, stern plane 5 deg,
1200 rpm, so the vehicle turns, dives, rolls and drifts (every force term and the cross-flow strips active).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import time

from hil_sim.percentiles import percentile

BAR_STEPS_PER_S = 25_000
BAR_US_PER_STEP = 40.0


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--steps", type=int, default=20_000, help="steps per measurement (default 20000)")
    parser.add_argument("--vehicle", default="nps_auv", help="vehicle name or .toml path")
    parser.add_argument("--still", action="store_true", help="no current and straight running (lightest case)")


def _fresh_plant(vehicle, still: bool):
    from hil_sim.current import OceanCurrent
    from hil_sim.plant import Plant

    current = OceanCurrent.none() if still else OceanCurrent.from_knots_degrees(1.5, 20.0)
    plant = Plant(vehicle, current=current, dt_s=0.01)
    plant.reset(north_m=0.0, east_m=30.0, depth_m=1.0, heading_rad=0.0, u_m_s=1.5)
    if still:
        plant.command(0.0, 0.0, vehicle.rpm_for_speed(1.5))
    else:
        plant.command(math.radians(10.0), math.radians(5.0), 1200.0)
    return plant


def measure(vehicle, steps: int, still: bool = False) -> dict:
    """Run both measurements and return the figures (µs, steps/s) as a dict."""
    perf = time.perf_counter_ns
    plant = _fresh_plant(vehicle, still)
    for _ in range(min(1000, steps)):
        plant.step()
    samples = [0] * steps
    step = plant.step
    for i in range(steps):
        t0 = perf()
        step()
        samples[i] = perf() - t0
    samples.sort()
    overhead = [0] * 1000
    for i in range(1000):
        t0 = perf()
        overhead[i] = perf() - t0
    plant = _fresh_plant(vehicle, still)
    step = plant.step
    t0 = perf()
    for _ in range(steps):
        step()
    batch_ns = perf() - t0
    mean_us = batch_ns / steps / 1000.0
    steps_per_s = steps / (batch_ns * 1e-9)
    return {
        "benchmark": "plant",
        "vehicle": vehicle.name,
        "workload": "still water, straight" if still else "1.5 kn current, rudder 10 deg, stern 5 deg, 1200 rpm",
        "dt_s": plant.dt_s,
        "steps": steps,
        "median_us_per_step": percentile(samples, 0.5) / 1000.0,
        "p99_us_per_step": percentile(samples, 0.99) / 1000.0,
        "max_us_per_step": samples[-1] / 1000.0,
        "timer_overhead_us": statistics.median(overhead) / 1000.0,
        "mean_us_per_step": mean_us,
        "steps_per_s": steps_per_s,
        "realtime_factor": steps_per_s * plant.dt_s,
        "bar_steps_per_s": BAR_STEPS_PER_S,
        "meets_bar": steps_per_s >= BAR_STEPS_PER_S,
        "python": platform.python_version(),
        "cpus": os.cpu_count(),
    }


def run(args: argparse.Namespace) -> int:
    from hil_sim.cli_dispatch import CommandLineError
    from hil_sim.vehicle import VehicleFileError, load_vehicle

    if not 100 <= args.steps <= 10_000_000:
        raise CommandLineError(f"--steps {args.steps}: must be from 100 to 10000000")
    try:
        vehicle = load_vehicle(args.vehicle)
    except VehicleFileError as exc:
        raise CommandLineError(str(exc)) from exc
    figures = measure(vehicle, args.steps, still=args.still)
    if args.json:
        print(json.dumps(figures))
    else:
        print(f"plant RK4 step ({figures['workload']}), {figures['steps']} steps of {figures['dt_s']} s")
        print(f"  per step: median {figures['median_us_per_step']:.1f} us, p99 {figures['p99_us_per_step']:.1f} us, "
              f"max {figures['max_us_per_step']:.1f} us (timer {figures['timer_overhead_us']:.2f} us)")
        print(f"  batch:    {figures['mean_us_per_step']:.1f} us/step, {figures['steps_per_s']:,.0f} steps/s "
              f"({figures['realtime_factor']:.0f}x real time)")
        verdict = "meets" if figures["meets_bar"] else "MISSES"
        print(f"  {verdict} the bar of {BAR_STEPS_PER_S:,} steps/s ({BAR_US_PER_STEP:.0f} us/step)")
    return 0
