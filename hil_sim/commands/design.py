"""`auv-hil design`: linearise the vehicle, place poles, write the sliding-mode gains file."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from hil_sim.cli_dispatch import CommandLineError


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--vehicle", default="nps_auv", help="vehicle name or .toml path (default nps_auv)")
    parser.add_argument("--u0", type=float, default=1.5, metavar="M_S", help="cruise speed to design at, m/s")
    parser.add_argument("--out", type=Path, help="write the gains file here")
    parser.add_argument("--json", action="store_true", help="print the design as JSON")


def _as_list(a) -> list:
    return np.asarray(a, dtype=float).round(10).tolist()


def run(args: argparse.Namespace) -> int:
    from hil_sim.design.gains_file import render_gains_toml
    from hil_sim.design.numerical import linearisation_mismatch
    from hil_sim.design.procedure import design_autopilot
    from hil_sim.vehicle import VehicleFileError, load_vehicle

    if not 0.3 <= args.u0 <= 3.0:
        raise CommandLineError(f"--u0 {args.u0}: the design speed must be between 0.3 and 3.0 m/s")
    if args.out is not None and (args.out.is_dir() or not args.out.parent.is_dir()):
        why = "is a directory" if args.out.is_dir() else f"{args.out.parent} is not an existing folder"
        raise CommandLineError(f"--out {args.out}: cannot write the gains file there ({why})")
    try:
        vehicle = load_vehicle(args.vehicle)
    except (VehicleFileError, FileNotFoundError) as exc:
        raise CommandLineError(str(exc)) from exc
    result = design_autopilot(vehicle, args.u0)
    mismatch = linearisation_mismatch(vehicle, result)
    report = {
        "vehicle": vehicle.name,
        "u0_m_s": args.u0,
        "steering": {"states": result.steering.states, "A": _as_list(result.steering.a), "b": _as_list(result.steering.b)},
        "diving": {"states": result.diving.states, "A": _as_list(result.diving.a), "b": _as_list(result.diving.b)},
        "heading": {"poles": result.heading.poles, "h": _as_list(result.heading.h), "k": _as_list(result.heading.k),
                    "hb_inv": result.heading.hb_inv, "eta": result.heading.eta,
                    "boundary_layer": result.heading.boundary_layer},
        "pitch": {"poles": result.pitch.poles, "h": _as_list(result.pitch.h), "k": _as_list(result.pitch.k),
                  "hb_inv": result.pitch.hb_inv, "eta": result.pitch.eta,
                  "boundary_layer": result.pitch.boundary_layer},
        "numerical_cross_check": mismatch,
    }
    if args.out:
        text = render_gains_toml(vehicle.name, args.u0, result.heading, result.pitch,
                                 source=f"auv-hil design --vehicle {vehicle.name} --u0 {args.u0}")
        try:
            args.out.write_text(text)
        except OSError as exc:
            raise CommandLineError(f"--out {args.out}: cannot write the gains file ({exc.strerror})") from None
        report["written"] = str(args.out)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        for name in ("heading", "pitch"):
            d = report[name]
            print(f"{name}: poles {d['poles']}  h {np.round(d['h'], 4).tolist()}  k {np.round(d['k'], 4).tolist()}  "
                  f"(h^T b)^-1 {d['hb_inv']:.4f}  eta {d['eta']}  phi {d['boundary_layer']:.3f}")
        print("numerical linearisation of the full plant vs the analytic model (max |difference|):")
        for key, value in mismatch.items():
            print(f"  {key}: {value:.3g}")
        if args.out:
            print(f"gains written to {args.out}")
    return 0
