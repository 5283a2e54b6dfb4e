"""`auv-hil demo` (what `make demo` runs): both reference scenarios through the two-process UDP bench.

Shows the children's progress as they fly, prints a side-by-side summary, writes the report, says where it is.
"""
from __future__ import annotations

import argparse
import math
import threading
import time
from pathlib import Path

from hil_sim.cli_dispatch import CommandLineError

SCENARIOS = ("paper", "paper-current")
LOGS = ("sim.log", "autopilot.log")


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("runs/demo"), help="where the run folders go (runs/demo)")
    parser.add_argument("--link", choices=("udp", "pty"), default="udp", help="HIL link (default udp)")
    parser.add_argument("--arith", choices=("float", "fixed"), default="float", help="autopilot arithmetic")


class LogTail:
    """Prints the lines the two children write to their logs while they run (a background thread)."""

    def __init__(self, folder: Path, poll_s: float = 0.1):
        self._folder = folder
        self._poll_s = poll_s
        self._stop = threading.Event()
        self._offsets = {name: 0 for name in LOGS}
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(timeout=2.0)
        self._drain()

    def _loop(self):
        while not self._stop.wait(self._poll_s):
            self._drain()

    def _drain(self):
        for name in LOGS:
            path = self._folder / name
            try:
                with open(path, "rb") as fh:
                    fh.seek(self._offsets[name])
                    chunk = fh.read()
            except FileNotFoundError:
                continue
            complete = chunk[: chunk.rfind(b"\n") + 1]
            self._offsets[name] += len(complete)
            for line in complete.decode(errors="replace").splitlines():
                print(f"    {line}", flush=True)


def _cell(x, fmt="{:.2f}") -> str:
    return "-" if x is None else fmt.format(x)


def side_by_side(metrics: dict[str, dict]) -> str:
    names = list(metrics)
    width = 22
    rows = [("", [n for n in names])]

    def add(label, fn):
        rows.append((label, [fn(metrics[n]) for n in names]))

    add("link / arith", lambda m: f"{m['link']} / {m['arith']}")
    add("all waypoints reached", lambda m: str(m["all_reached"]))
    for i, wp in enumerate(metrics[names[0]]["waypoints"]):
        if wp.get("role") == "start":
            continue
        add(f"  {wp['name']} reached at", lambda m, i=i: _cell(m["waypoints"][i]["t_s"], "{:.1f} s"))
    for j, leg in enumerate(metrics[names[0]]["legs"]):
        name = leg["name"]
        add(f"{name} settled x-track RMS", lambda m, j=j: _cell(m["legs"][j]["settled_xtrack_rms_m"], "{:.2f} m"))
        add(f"{name} settled vertical RMS", lambda m, j=j: _cell(m["legs"][j]["settled_vtrack_rms_m"], "{:.2f} m"))
        add(f"{name} crab (mean)", lambda m, j=j: _cell(m["legs"][j]["mean_heading_correction_deg"], "{:+.1f} deg"))
    add("rudder / stern reversals",
        lambda m: f"{m['rudder_reversals_per_min']:.1f} / {m['stern_reversals_per_min']:.1f} /min")
    add("frames / overruns", lambda m: f"{m['frames']} / {m['overruns']}")
    add("frame compute p50/max", lambda m: f"{_cell(m['frame_compute_us']['p50'], '{:.0f}')}/"
                                           f"{_cell(m['frame_compute_us']['max'], '{:.0f}')} us")
    add("messages to ap / to sim", lambda m: f"{m['link_stats'].get('messages_to_autopilot', 0)} / "
                                             f"{m['link_stats'].get('messages_to_sim', 0)}")
    add("simulated / wall", lambda m: f"{m['sim_time_s']:.0f} s / {m['wall_time_s']:.1f} s")
    add("real-time factor", lambda m: f"{m['realtime_factor']}x")
    label_w = max(len(label) for label, _ in rows) + 2
    lines = [f"{label:<{label_w}}" + "".join(f"{c:<{width}}" for c in cells) for label, cells in rows]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from hil_sim.processes import HilRunError
    from hil_sim.run_folder import write_run_folder
    from hil_sim.run_hil import run_two_process
    from hil_sim.run_inproc import AutopilotSetup
    from hil_sim.scenario import load_scenario

    crab = math.degrees(math.asin(0.7717 * math.sin(math.radians(70.0)) / 1.5))
    print("AUV 3D track-keeping demo: the firmware (auv-autopilot) flies the simulated NPS AUV (auv-sim)")
    print(f"over MAVLink 2 on {args.link.upper()}, two processes, lockstep at 2 Hz control / 100 Hz plant.")
    print("Mission A(0,0,5) B(300,0,30) C(300,300,40) D(600,300,40) m NED; start 30 m right of AB.\n")
    results = {}
    folders = []
    for name in SCENARIOS:
        folder = args.out / name
        folder.mkdir(parents=True, exist_ok=True)
        print(f"== {name}: flying ... (logs in {folder})", flush=True)
        t0 = time.perf_counter()
        try:
            with LogTail(folder):
                record = run_two_process(load_scenario(name), AutopilotSetup(arith=args.arith), link=args.link,
                                         out_dir=folder)
        except HilRunError as exc:
            raise CommandLineError(f"{name}: the HIL run failed: {exc}") from exc
        results[name] = write_run_folder(record, folder)
        folders.append(folder)
        print(f"   done in {time.perf_counter() - t0:.1f} s wall\n", flush=True)
    print(side_by_side(results))
    print(f"\ncrab = leg course - true heading, mean over the settled window; the current physics needs "
          f"{crab:.1f} deg on BC, 10.1 deg on AB and CD\n(sign: the current pushes the vehicle left of BC, so the "
          "crab is < 0 there); the autopilot's crab comes from its current observer (GUID_CUR_FF)")
    try:
        from hil_sim.report import ReportError, write_report
        report = write_report(folders, out_dir=args.out / "plots")
        print(f"\nplots: {report.out_dir}  (index: {report.index_path})")
    except ImportError as exc:
        print(f"\nno plots: {exc}")
    except ReportError as exc:
        raise CommandLineError(str(exc)) from exc
    print(f"run folders: {', '.join(str(f) for f in folders)} (metrics.json, truth.csv, frames.csv, .tlog)")
    return 0 if all(m["all_reached"] for m in results.values()) else 1
