"""`auv-hil bench loiter`: how well a NAV_LOITER_TIME circle is held in a current, scored from the plant's TRUE state.

The mission A (0, 0, 10) -> B (200, 0, 10) with a loiter of --loiter-s at B -> C (200, 300, 10), flown closed loop in
simulated time (hil_sim.run_inproc) from A heading north, once per current of --currents (KN@TOWARD_DEG, comma
separated). Per run: `join_s`, from the capture of B to the first time within 1 m of the circle after the entry's
outward overshoot (`entry_overshoot_m`); then, to the end of the loiter time, the radial error's max and RMS
(`held_max_m`, `held_rms_m`), and the centre and radius of a least-squares circle fitted to the track
(`centre_off_m` from B). The circle's radius is the autopilot's (autopilot/loiter.py), from the parameters.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import tempfile
from pathlib import Path

import numpy as np

B_NED = (200.0, 0.0, 10.0)
JOIN_BAND_M = 1.0
ENTRY_WINDOW_S = 200.0


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--currents", default="0@0,1.0@0,1.0@90,1.0@200,1.0@290,1.5@20,1.5@90,1.5@200,1.5@290",
                        help="KN@TOWARD_DEG list (default: 0, 1.0 and 1.5 kn from four directions)")
    parser.add_argument("--loiter-s", type=float, default=300.0, help="loiter time at B (default 300)")
    parser.add_argument("--arith", choices=("float", "fixed"), default="float")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="autopilot parameter override (repeatable), e.g. LOIT_RAD_M=60")


def circle_fit(north, east) -> tuple:
    """Least-squares circle through the points (Kasa's algebraic fit): (centre north, centre east, radius)."""
    a = np.column_stack([north, east, np.ones_like(north)])
    c = np.linalg.lstsq(a, north * north + east * east, rcond=None)[0]
    cn, ce = c[0] / 2.0, c[1] / 2.0
    return cn, ce, math.sqrt(c[2] + cn * cn + ce * ce)


def loiter_mission(folder: Path, loiter_s: float, radius_m: float = 0.0) -> Path:
    """The bench's mission as a QGC WPL file in `folder`."""
    from autopilot.geo import make_origin
    from autopilot.mission import Mission, Waypoint
    from autopilot.mission_file import format_qgc_wpl

    wps = (Waypoint(0.0, 0.0, 10.0), Waypoint(*B_NED, loiter_s=loiter_s, loiter_radius_m=radius_m),
           Waypoint(200.0, 300.0, 10.0))
    path = Path(folder) / "loiter.waypoints"
    path.write_text(format_qgc_wpl(Mission(waypoints=wps), make_origin(36.80, -121.90, 0.0)))
    return path


def fly_loiter(mission_path: Path, current_kn: float, toward_deg: float, setup):
    """The run (RunRecord) of the mission in that current, from A heading north."""
    from hil_sim.run_inproc import run_inproc
    from hil_sim.scenario import KNOT_M_S, load_scenario

    scenario = dataclasses.replace(load_scenario("paper"), mission_path=mission_path,
                                   current_speed_m_s=current_kn * KNOT_M_S, current_toward_rad=math.radians(toward_deg),
                                   time_limit_s=600.0 + 2.0 * _loiter_s(mission_path), start_north_m=0.0,
                                   start_east_m=0.0, start_depth_m=10.0)
    return run_inproc(scenario, setup)


def _loiter_s(mission_path: Path) -> float:
    from autopilot.mission_file import parse_qgc_wpl
    return parse_qgc_wpl(Path(mission_path).read_text()).mission.waypoints[1].loiter_s


def score_loiter(record, centre_ned: tuple, radius_m: float, loiter_s: float) -> dict:
    """The figures of the module docstring for the loiter at waypoint 1 of `record` (a RunRecord), from truth."""
    reached = np.asarray(record.frames.column("reached_index"))
    t_frames = np.asarray(record.frames.column("t_s"))
    captured = np.nonzero(reached == 1)[0]
    if not captured.size:
        return {"captured": False}
    t_cap = float(t_frames[captured[0]])
    left = np.nonzero(reached == 2)[0]
    truth = record.truth
    t, n, e, d = (truth.column(c) for c in ("t_s", "north_m", "east_m", "depth_m"))
    window = (t >= t_cap) & (t <= t_cap + loiter_s)
    t_w, n_w, e_w, d_w = t[window], n[window], e[window], d[window]
    err = np.hypot(n_w - centre_ned[0], e_w - centre_ned[1]) - radius_m
    peak = int(np.argmax(np.where(t_w < t_w[0] + ENTRY_WINDOW_S, err, -np.inf)))
    close = np.nonzero((np.arange(err.size) > peak) & (np.abs(err) <= JOIN_BAND_M))[0]
    out = {"captured": True, "t_capture_s": t_cap,
           "next_capture_after_s": float(t_frames[left[0]] - t_cap) if left.size else None,
           "entry_overshoot_m": float(err[peak]), "joined": bool(close.size)}
    if not close.size:
        return out
    j = int(close[0])
    held = err[j:]
    cn, ce, r = circle_fit(n_w[j:], e_w[j:]) if held.size > 10 else (math.nan, math.nan, math.nan)
    out.update(join_s=float(t_w[j] - t_cap), held_s=float(t_w[-1] - t_w[j]), held_max_m=float(np.abs(held).max()),
               held_rms_m=float(np.sqrt((held ** 2).mean())), centre_off_m=math.hypot(cn - centre_ned[0],
                                                                                     ce - centre_ned[1]),
               fitted_radius_m=r, held_depth_err_max_m=float(np.abs(d_w[j:] - centre_ned[2]).max()))
    return out


def _currents(text: str) -> list:
    out = []
    for item in text.split(","):
        kn, _, toward = item.partition("@")
        try:
            out.append((float(kn), float(toward or 0.0)))
        except ValueError:
            raise SystemExit(f"auv-hil bench loiter: --currents item {item!r} is not KN@TOWARD_DEG") from None
    return out


def run(args: argparse.Namespace) -> int:
    from autopilot.loiter import loiter_radius_m
    from hil_sim.run_inproc import AutopilotSetup
    from hil_sim.scenario import load_scenario

    overrides = []
    for item in args.param:
        name, _, value = item.partition("=")
        try:
            overrides.append((name, float(value)))
        except ValueError:
            raise SystemExit(f"auv-hil bench loiter: --param {item!r} is not NAME=VALUE") from None
    setup = AutopilotSetup(arith=args.arith, param_overrides=tuple(overrides))
    params = setup.params(load_scenario("paper"))
    radius = loiter_radius_m(params["LOIT_RAD_M"], params["WP_TURN_R_M"])
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        path = loiter_mission(Path(folder), args.loiter_s)
        for kn, toward in _currents(args.currents):
            record = fly_loiter(path, kn, toward, setup)
            rows.append({"current_kn": kn, "toward_deg": toward,
                         **score_loiter(record, B_NED, radius, args.loiter_s)})
    result = {"radius_m": radius, "loiter_s": args.loiter_s, "arith": args.arith, "runs": rows}
    if args.json:
        print(json.dumps(result, indent=1))
        return 0
    print(f"loiter radius {radius:.1f} m, {args.loiter_s:.0f} s at B, {args.arith}")
    for r in rows:
        if not r.get("joined"):
            print(f"{r['current_kn']:.1f} kn toward {r['toward_deg']:.0f}: did not join the circle")
            continue
        print(f"{r['current_kn']:.1f} kn toward {r['toward_deg']:3.0f}: join {r['join_s']:.0f} s (overshoot "
              f"{r['entry_overshoot_m']:.1f} m), held {r['held_s']:.0f} s: radial max {r['held_max_m']:.2f} m, "
              f"rms {r['held_rms_m']:.2f} m, centre {r['centre_off_m']:.2f} m from B")
    return 0
