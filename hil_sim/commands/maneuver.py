"""`auv-sim maneuver steady|turn|zigzag`: standard manoeuvres of the plant alone.

    auv-sim maneuver steady --rpm 1500 --json
    auv-sim maneuver turn --rudder-deg 20 --speed 1.5 --json
    auv-sim maneuver zigzag --rudder-deg 10 --switch-deg 10 --speed 1.5 --json

Degrees and knots exist only here, at the edge; the manoeuvres themselves work in SI.
"""
from __future__ import annotations

import argparse
import json
import math

from hil_sim.cli_dispatch import CommandLineError


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--vehicle", default="nps_auv", help="vehicle name in hil_sim/vehicles or a .toml path")
    p.add_argument("--current-kn", type=float, default=0.0, metavar="KN", help="current speed, knots (default 0)")
    p.add_argument("--current-toward-deg", type=float, default=0.0, metavar="DEG",
                   help="direction the current flows toward, degrees from north (default 0)")
    p.add_argument("--current-vertical", type=float, default=0.0, metavar="M_S",
                   help="vertical current, m/s positive down (default 0)")
    p.add_argument("--duration-s", type=float, default=600.0, metavar="S", help="longest simulated time (default 600)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")


def configure(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="maneuver", metavar="MANEUVER")
    sub.required = True
    p = sub.add_parser("steady", help="final surge speed for a given rpm, from a start speed")
    p.add_argument("--rpm", type=float, required=True, help="propeller rpm held from t = 0")
    p.add_argument("--start-speed", type=float, default=0.0, metavar="M_S",
                   help="surge speed through the water at t = 0 (default 0: from rest)")
    _common(p)
    p = sub.add_parser("turn", help="turning circle: turn rate, tactical diameter, advance, transfer")
    p.add_argument("--rudder-deg", type=float, required=True, help="rudder step (positive turns to port)")
    p.add_argument("--speed", type=float, default=1.5, metavar="M_S", help="approach speed through the water")
    p.add_argument("--turns", type=float, default=2.0, help="full turns to run (default 2)")
    _common(p)
    p = sub.add_parser("zigzag", help="zigzag: first and second overshoot angles and period")
    p.add_argument("--rudder-deg", type=float, default=10.0, help="rudder angle (default 10)")
    p.add_argument("--switch-deg", type=float, default=10.0,
                   help="heading change that reverses the rudder (default 10)")
    p.add_argument("--speed", type=float, default=1.5, metavar="M_S", help="approach speed through the water")
    p.add_argument("--reversals", type=int, default=4, help="rudder reversals to run (default 4, at least 3)")
    _common(p)


def _finite(name: str, value: float) -> float:
    if not math.isfinite(value):
        raise CommandLineError(f"{name} {value}: must be a finite number")
    return value


def run(args: argparse.Namespace) -> int:
    from hil_sim.current import OceanCurrent
    from hil_sim.maneuvers import ManeuverError, steady_speed, turning_circle, zigzag
    from hil_sim.vehicle import VehicleFileError, load_vehicle

    try:
        vehicle = load_vehicle(args.vehicle)
    except VehicleFileError as exc:
        raise CommandLineError(str(exc)) from exc
    if _finite("--current-kn", args.current_kn) < 0.0:
        raise CommandLineError(f"--current-kn {args.current_kn}: must not be negative (use --current-toward-deg)")
    current = OceanCurrent.from_knots_degrees(args.current_kn, _finite("--current-toward-deg", args.current_toward_deg),
                                              vertical_m_s=_finite("--current-vertical", args.current_vertical))
    duration = _finite("--duration-s", args.duration_s)
    try:
        if args.maneuver == "steady":
            result = steady_speed(vehicle, _finite("--rpm", args.rpm), duration_s=duration,
                                  start_u_m_s=_finite("--start-speed", args.start_speed), current=current)
        elif args.maneuver == "turn":
            result = turning_circle(vehicle, _finite("--rudder-deg", args.rudder_deg), _finite("--speed", args.speed),
                                    duration_s=duration, turns=_finite("--turns", args.turns), current=current)
        else:
            result = zigzag(vehicle, _finite("--rudder-deg", args.rudder_deg), _finite("--switch-deg", args.switch_deg),
                            _finite("--speed", args.speed), reversals=args.reversals, duration_s=duration,
                            current=current)
    except ManeuverError as exc:
        raise CommandLineError(str(exc)) from exc
    report = {"maneuver": args.maneuver, "vehicle": vehicle.name,
              "current": {"speed_kn": args.current_kn, "toward_deg": args.current_toward_deg,
                          "vertical_m_s": args.current_vertical},
              **result.as_dict()}
    if args.json:
        print(json.dumps(report, allow_nan=False, default=_json_default))
    else:
        for key, value in report.items():
            print(f"{key:28s} {_text(value)}")
    return 0


def _json_default(value):
    raise TypeError(f"not JSON serialisable: {value!r}")


def _text(value) -> str:
    if isinstance(value, float):
        return f"{value:.4f}"
    if isinstance(value, (list, tuple)):
        return ", ".join(_text(v) for v in value)
    return str(value)
