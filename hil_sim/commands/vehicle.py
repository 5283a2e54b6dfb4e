"""`auv-hil vehicle check FILE`: validate a vehicle file and print what the plant does with it.

    auv-hil vehicle check remus100 [--speed 1.5] [--json]
    auv-hil vehicle sweep remus100 --fraction 0.2 [--scenario paper-current] [--gains NAME] [--out DIR] [--json]

Checks, in order: the file loads (every key, type and range; the mass matrix is positive definite); the steady
speed the propeller model gives at the rpm for --speed, and what the plant reaches open loop in 120 s; turning
circles at half and full rudder (vertical plane open loop, as `auv-sim maneuver turn`); the pitch response to a
stern-plane step of half its limit (the first 10 s); and the open-loop eigenvalues of the design's linear
steering and diving models at --speed. Exit 0 when the file is valid, 2 with the one-line error otherwise.
`sweep` flies the model-error cases of hil_sim.design.model_error in process and prints one row per case.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from hil_sim.cli_dispatch import CommandLineError


def configure(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True
    p = sub.add_parser("check", help="validate a vehicle file and print its steady speed, turns and pitch response")
    p.add_argument("vehicle", help="vehicle name in hil_sim/vehicles or a .toml path")
    p.add_argument("--speed", type=float, default=1.5, metavar="M_S", help="speed to check at (default 1.5)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p = sub.add_parser("sweep", help="fly the +-fraction model-error cases of the vehicle with its gains")
    p.add_argument("vehicle", help="vehicle name in hil_sim/vehicles or a .toml path")
    p.add_argument("--fraction", type=float, default=0.2, help="scale error, 0 < f < 1 (default 0.2)")
    p.add_argument("--scenario", default="paper-current", help="scenario (default paper-current)")
    p.add_argument("--gains", help="gains file (default: the shipped design for the vehicle)")
    p.add_argument("--out", type=Path, default=Path("runs/model-error"), help="run folders (default runs/model-error)")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")


def sweep(args) -> int:
    from hil_sim.commands.run import default_gains_for
    from hil_sim.design.model_error import model_error_sweep
    from hil_sim.scenario import ScenarioError, load_scenario

    if not (math.isfinite(args.fraction) and 0.0 < args.fraction < 1.0):
        raise CommandLineError(f"--fraction {args.fraction}: must be in (0, 1)")
    try:
        load_scenario(args.scenario)
    except ScenarioError as exc:
        raise CommandLineError(str(exc)) from None
    gains = args.gains or default_gains_for(args.vehicle)
    rows = model_error_sweep(args.vehicle, gains, args.scenario, args.fraction, args.out)
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        for r in rows:
            print(f"{r['case']:45s} all reached {r['all_reached']!s:5s}  "
                  f"worst settled RMS {r['worst_settled_rms_m']:.3f} m  "
                  f"reversals/min rudder {r['rudder_reversals_per_min']:.1f} stern {r['stern_reversals_per_min']:.1f}")
        print(f"{sum(r['all_reached'] for r in rows)}/{len(rows)} captured every waypoint; worst settled RMS "
              f"{max(r['worst_settled_rms_m'] for r in rows):.3f} m")
    return 0 if all(r["all_reached"] for r in rows) else 1


def pitch_step(vehicle, speed_m_s: float, stern_rad: float, duration_s: float = 10.0) -> dict:
    """Open-loop response to a stern-plane step at t = 0 from straight, level flight at speed_m_s."""
    from hil_sim.plant import Plant

    plant = Plant(vehicle)
    rpm = vehicle.rpm_for_speed(speed_m_s)
    plant.reset(u_m_s=speed_m_s, rpm=rpm)
    plant.command(0.0, stern_rad, rpm)
    peak_q = 0.0
    for _ in range(round(duration_s / plant.dt_s)):
        plant.step()
        q = plant.snapshot().q_rad_s
        if abs(q) > abs(peak_q):
            peak_q = q
    s = plant.snapshot()
    return {"stern_deg": math.degrees(stern_rad), "duration_s": duration_s,
            "peak_pitch_rate_deg_s": math.degrees(peak_q),
            "pitch_deg": math.degrees(s.pitch_rad), "depth_change_m": s.depth_m, "roll_deg": math.degrees(s.roll_rad)}


def check(vehicle, speed_m_s: float) -> dict:
    from hil_sim.design.linear_models import diving_model, steering_model
    from hil_sim.maneuvers import steady_speed, turning_circle

    rud = math.degrees(vehicle.rudder_max_rad)
    rpm = vehicle.rpm_for_speed(speed_m_s)
    steady = steady_speed(vehicle, rpm, duration_s=120.0, start_u_m_s=speed_m_s)
    turns = []
    for deg in (0.5 * rud, rud):
        t = turning_circle(vehicle, deg, speed_m_s, duration_s=240.0)
        turns.append({"rudder_deg": deg, "tactical_diameter_m": t.tactical_diameter_m,
                      "steady_turn_diameter_m": t.steady_turn_diameter_m,
                      "steady_turn_rate_deg_s": t.steady_turn_rate_deg_s, "steady_speed_m_s": t.steady_speed_m_s,
                      "steady_roll_deg": t.steady_roll_deg, "depth_change_m": t.depth_change_m})

    def eig(model):
        return [[round(float(e.real), 4), round(float(e.imag), 4)] for e in np.linalg.eigvals(model.a)]

    return {
        "vehicle": vehicle.name, "file": vehicle.source_path, "length_m": vehicle.length_m, "mass_kg": vehicle.mass_kg,
        "net_buoyancy_n": vehicle.buoyancy_n - vehicle.weight_n,
        "limits": {"rudder_deg": rud, "stern_deg": math.degrees(vehicle.stern_max_rad), "rpm": vehicle.rpm_max,
                   "actuator_tau_s": vehicle.actuator_tau_s},
        "top_speed_m_s": vehicle.steady_speed_m_s(vehicle.rpm_max),
        "steady": {"speed_m_s": speed_m_s, "rpm": rpm, "after_120_s_m_s": steady.final_u_water_m_s},
        "turns": turns,
        "pitch_step": pitch_step(vehicle, speed_m_s, 0.5 * vehicle.stern_max_rad),
        "linear_open_loop_eigenvalues": {"steering": eig(steering_model(vehicle, speed_m_s)),
                                         "diving": eig(diving_model(vehicle, speed_m_s))},
    }


def run(args: argparse.Namespace) -> int:
    from hil_sim.maneuvers import ManeuverError
    from hil_sim.vehicle import VehicleFileError, load_vehicle

    try:
        vehicle = load_vehicle(args.vehicle)
    except VehicleFileError as exc:
        raise CommandLineError(str(exc)) from None
    if args.action == "sweep":
        return sweep(args)
    if not (math.isfinite(args.speed) and args.speed > 0):
        raise CommandLineError(f"--speed {args.speed}: must be a positive number of m/s")
    try:
        result = check(vehicle, args.speed)
    except ManeuverError as exc:
        raise CommandLineError(f"--speed {args.speed}: {exc}") from None
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    lim = result["limits"]
    print(f"{result['vehicle']} ({result['file']}): valid. {result['length_m']:g} m, {result['mass_kg']:.2f} kg, "
          f"net buoyancy {result['net_buoyancy_n']:+.1f} N; rudder +-{lim['rudder_deg']:g} deg, stern +-"
          f"{lim['stern_deg']:g} deg, {lim['rpm']:g} rpm (top speed {result['top_speed_m_s']:.2f} m/s), "
          f"lag {lim['actuator_tau_s']:g} s")
    st = result["steady"]
    print(f"steady speed: {st['rpm']:.0f} rpm for {st['speed_m_s']:g} m/s; open loop after 120 s "
          f"{st['after_120_s_m_s']:.3f} m/s")
    for t in result["turns"]:
        td = t["tactical_diameter_m"]
        print(f"turn, rudder {t['rudder_deg']:g} deg: tactical diameter {'-' if td is None else f'{td:.1f}'} m, steady "
              f"{t['steady_turn_rate_deg_s']:.2f} deg/s at {t['steady_speed_m_s']:.2f} m/s, "
              f"roll {t['steady_roll_deg']:.1f} deg, "
              f"depth change {t['depth_change_m']:.1f} m (vertical plane open loop)")
    ps = result["pitch_step"]
    print(f"pitch response, stern {ps['stern_deg']:g} deg step: peak rate {ps['peak_pitch_rate_deg_s']:.2f} deg/s, "
          f"pitch {ps['pitch_deg']:.1f} deg after {ps['duration_s']:g} s")
    for name, values in result["linear_open_loop_eigenvalues"].items():
        unstable = [v for v in values if v[0] > 1e-9]
        print(f"linear {name} model at {args.speed:g} m/s: eigenvalues {values}"
              f"{'  (open-loop unstable)' if unstable else ''}")
    return 0
