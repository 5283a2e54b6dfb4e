"""`auv-hil bench hil`: real-time factor of a lockstep two-process HIL run, and where the time goes.

Runs the scenario (default paper-current) end to end with auv-sim and auv-autopilot as two processes over
UDP on loopback (or --link pty), in lockstep, and reports:
  * realtime_factor: simulated time / the simulator's loop wall time (first sample sent -> stop), the
    lockstep speed the bar of DESIGN.md (>= 100x) is about;
  * realtime_factor_end_to_end: simulated time / the wall time of the whole run_two_process call,
    including starting two Python interpreters (~0.3-0.6 s each here) and reading the logs back;
  * where the time goes, per frame and in total, measured by the two processes themselves (see
    `breakdown`): the simulator's plant RK4 steps + truth log, encoding, and round trip; inside the round
    trip the autopilot's answer path (reading and decoding the sample, the laws, encoding + sending the
    answer) and the wire (sendto on loopback wakes the peer inside the call, the hops, the wake-ups).
With --repeat N the figures are the median run's (by realtime_factor), and every run's factor is listed.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
from pathlib import Path

BAR_REALTIME_FACTOR = 100.0


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="paper-current",
                        help="scenario name or .toml path (default paper-current)")
    parser.add_argument("--link", choices=("udp", "pty"), default="udp", help="transport (default udp)")
    parser.add_argument("--repeat", type=int, default=1, help="runs to make; the median is reported (default 1)")
    parser.add_argument("--no-hil-state", action="store_true", help="the simulator sends ODOMETRY only")
    parser.add_argument("--out", type=Path, help="keep the (last) run folder here (default: a temporary one)")


def _seconds(stats: dict, key: str) -> float:
    return float(stats["busy_s"].get(key, 0.0))


def breakdown(sim: dict, ap: dict) -> dict:
    """Where the wall time of a lockstep run went, from sim_stats.json and autopilot_stats.json (s).

    The simulator's loop is sequential: plant + truth log, encoding the sample, the round trip (its own
    sends of the sample, waiting, reading the answer), the rest. Inside each round trip lies the
    autopilot's answer path (reading the sample -> answer sent); round trip minus answer path is the
    wire: the sendto calls, the two hops and the two process wake-ups. The autopilot's other work
    (decoding what arrives after its answer, heartbeats) overlaps the simulator's plant steps.
    """
    frames = max(1, sim["counters"]["frames_exchanged"])
    loop = sim["loop_wall_s"]
    sim_parts = {
        "plant_and_truth_log_s": _seconds(sim, "plant_and_truth_log"),
        "encode_state_s": _seconds(sim, "encode"),
        "round_trip_s": _seconds(sim, "send") + _seconds(sim, "wait") + _seconds(sim, "poll_decode"),
    }
    sim_parts["other_s"] = loop - sum(sim_parts.values())
    sim_parts["of_which_send_state_s"] = _seconds(sim, "send")
    ap_frames = _seconds(ap, "frames")
    ap_parts = {
        "answer_path_s": _seconds(ap, "answer_path"),
        "laws_s": _seconds(ap, "laws"),
        "encode_send_answer_s": _seconds(ap, "encode_send"),
        "read_and_decode_stream_s": _seconds(ap, "drain") - ap_frames,
        "rest_of_frame_s": ap_frames - _seconds(ap, "laws") - _seconds(ap, "encode_send"),
    }
    wire = sim_parts["round_trip_s"] - ap_parts["answer_path_s"]
    named = {**{f"sim.{k}": v for k, v in sim_parts.items()}, **{f"autopilot.{k}": v for k, v in ap_parts.items()},
             "wire_sends_hops_wakeups_s": wire}
    return {
        "frames": frames,
        "simulator_s": {k: round(v, 4) for k, v in sim_parts.items()},
        "autopilot_s": {k: round(v, 4) for k, v in ap_parts.items()},
        "wire_sends_hops_wakeups_s": round(wire, 4),
        "share_of_loop": {
            "plant_and_truth_log": round(sim_parts["plant_and_truth_log_s"] / loop, 3),
            "round_trip": round(sim_parts["round_trip_s"] / loop, 3),
            "of_which_autopilot_answer_path": round(ap_parts["answer_path_s"] / loop, 3),
            "of_which_autopilot_laws": round(ap_parts["laws_s"] / loop, 3),
            "of_which_wire": round(wire / loop, 3),
            "encode_state": round(sim_parts["encode_state_s"] / loop, 3),
            "other": round(sim_parts["other_s"] / loop, 3),
        },
        "per_frame_us": {name: round(v / frames * 1e6, 1) for name, v in named.items()},
        "round_trip_us": sim["round_trip_us"],
    }


def measure(scenario_ref: str, link: str, repeat: int, out: Path | None, hil_state: bool) -> dict:
    """Run the scenario `repeat` times and return the figures of the median run."""
    import time

    from hil_sim.run_folder import build_metrics
    from hil_sim.run_hil import run_two_process
    from hil_sim.run_inproc import AutopilotSetup
    from hil_sim.scenario import load_scenario

    scenario = load_scenario(scenario_ref)
    runs = []
    for i in range(repeat):
        folder = out if out is not None and i == repeat - 1 else Path(tempfile.mkdtemp(prefix="auv-bench-hil-"))
        t0 = time.perf_counter()
        record = run_two_process(scenario, AutopilotSetup(), link=link, out_dir=folder, scenario_ref=scenario_ref,
                                 sim_args=() if hil_state else ("--no-hil-state",))
        end_to_end = time.perf_counter() - t0
        sim = json.loads((folder / "sim_stats.json").read_text())
        ap = json.loads((folder / "autopilot_stats.json").read_text())
        metrics = build_metrics(record)
        runs.append({"rtf": record.sim_time_s / record.wall_time_s, "end_to_end_s": end_to_end,
                     "record": record, "sim": sim, "ap": ap, "metrics": metrics, "folder": folder})
    runs.sort(key=lambda r: r["rtf"])
    median = runs[len(runs) // 2]
    record, sim, ap, metrics = median["record"], median["sim"], median["ap"], median["metrics"]
    return {
        "benchmark": "hil",
        "scenario": scenario.name,
        "link": link,
        "mode": "lockstep",
        "hil_state_quaternion": hil_state,
        "runs": repeat,
        "sim_time_s": record.sim_time_s,
        "loop_wall_s": round(record.wall_time_s, 3),
        "realtime_factor": round(median["rtf"], 1),
        "realtime_factor_runs": [round(r["rtf"], 1) for r in runs],
        "end_to_end_wall_s": round(median["end_to_end_s"], 3),
        "realtime_factor_end_to_end": round(record.sim_time_s / median["end_to_end_s"], 1),
        "bar_realtime_factor": BAR_REALTIME_FACTOR,
        "meets_bar": median["rtf"] >= BAR_REALTIME_FACTOR,
        "all_reached": metrics["all_reached"],
        "where_the_time_goes": breakdown(sim, ap),
        "link_stats": {k: v for k, v in record.link_stats.items() if not isinstance(v, dict)},
        "autopilot_frame_compute_us": metrics["frame_compute_us"],
        "run_folder": str(median["folder"]) if out is not None and median["folder"] == out else None,
        "python": platform.python_version(),
        "cpus": os.cpu_count(),
        "load_average_1min": round(os.getloadavg()[0], 2),
    }


def run(args: argparse.Namespace) -> int:
    from hil_sim.cli_dispatch import CommandLineError
    from hil_sim.processes import HilRunError
    from hil_sim.scenario import ScenarioError

    if not 1 <= args.repeat <= 50:
        raise CommandLineError(f"--repeat {args.repeat}: must be from 1 to 50")
    try:
        figures = measure(args.scenario, args.link, args.repeat, args.out, not args.no_hil_state)
    except (ScenarioError, HilRunError, ValueError) as exc:
        raise CommandLineError(str(exc)) from exc
    if args.json:
        print(json.dumps(figures))
        return 0
    t = figures["where_the_time_goes"]
    print(f"lockstep HIL, {figures['scenario']} over {figures['link']}, two processes: "
          f"{figures['sim_time_s']:.1f} s simulated in {figures['loop_wall_s']:.2f} s "
          f"= {figures['realtime_factor']:.0f}x real time (runs: {figures['realtime_factor_runs']}); "
          f"end to end incl. process start {figures['realtime_factor_end_to_end']:.0f}x")
    print(f"  {'meets' if figures['meets_bar'] else 'MISSES'} the bar of {BAR_REALTIME_FACTOR:.0f}x; "
          f"all waypoints reached: {figures['all_reached']}")
    print(f"  per frame ({t['frames']} frames), µs:")
    for name, value in t["per_frame_us"].items():
        print(f"    {name:40s} {value:8.1f}")
    print(f"  shares of the loop: {t['share_of_loop']}")
    print(f"  round trip p50/p99/max "
          f"{t['round_trip_us']['p50']}/{t['round_trip_us']['p99']}/{t['round_trip_us']['max']} µs")
    return 0
