"""`auv-hil design`: linearise the vehicle, place poles, write the sliding-mode gains file, report robustness."""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from hil_sim.cli_dispatch import CommandLineError


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--vehicle", default="nps_auv", help="vehicle name or .toml path (default nps_auv)")
    parser.add_argument("--u0", type=float, default=1.5, metavar="M_S", help="cruise speed to design at, m/s")
    parser.add_argument("--heading-poles", metavar="P,P,P",
                        help="heading poles 1/s, one 0; 'open' keeps the model's fastest open-loop pole "
                             "(default 0,-0.45,-0.5)")
    parser.add_argument("--pitch-poles", metavar="P,P,P,P", help="pitch poles 1/s, one 0 (default 0,-0.25,-0.35,-0.45)")
    parser.add_argument("--amplitudes", metavar="V_M_S,R_RAD_S",
                        help="linearise the quadratic |.| terms at these sway/heave and yaw/pitch-rate amplitudes "
                             "(describing function; default: not at all)")
    parser.add_argument("--discrete-pole", type=float, default=0.5, metavar="Z",
                        help="sampled pole of sigma inside the boundary layer, 0 <= Z < 1 (default 0.5)")
    parser.add_argument("--out", type=Path, help="write the gains file here")
    parser.add_argument("--json", action="store_true", help="print the design as JSON")


def _as_list(a) -> list:
    return np.asarray(a, dtype=float).round(10).tolist()


def _poles(option: str, text: str | None, default):
    if text is None:
        return default
    out = []
    for item in text.split(","):
        item = item.strip()
        if item == "open":
            out.append(item)
            continue
        try:
            value = float(item)
        except ValueError:
            raise CommandLineError(f"{option} {text!r}: {item!r} is neither a number nor 'open'") from None
        if not math.isfinite(value) or value > 0.0:
            raise CommandLineError(f"{option} {text!r}: poles must be finite and <= 0, got {item}")
        out.append(value)
    return tuple(out)


def _amplitudes(text: str | None):
    from hil_sim.design.linear_models import QuadAmplitudes

    if text is None:
        return None
    parts = text.split(",")
    try:
        v, r = (float(x) for x in parts)
    except ValueError:
        raise CommandLineError(f"--amplitudes {text!r}: expected two numbers V_M_S,R_RAD_S") from None
    if not (math.isfinite(v) and math.isfinite(r) and v >= 0 and r >= 0):
        raise CommandLineError(f"--amplitudes {text!r}: amplitudes must be finite and >= 0")
    return QuadAmplitudes(v_m_s=v, r_rad_s=r, w_m_s=v, q_rad_s=r)


def source_command(args) -> str:
    """The command line that reproduces this design (recorded in the gains file's meta.source)."""
    parts = [f"auv-hil design --vehicle {args.vehicle} --u0 {args.u0}"]
    for option, value in (("--heading-poles", args.heading_poles), ("--pitch-poles", args.pitch_poles),
                          ("--amplitudes", args.amplitudes)):
        if value is not None:
            parts.append(f"{option} {value}")
    if args.discrete_pole != 0.5:
        parts.append(f"--discrete-pole {args.discrete_pole}")
    return " ".join(parts)


def run(args: argparse.Namespace) -> int:
    from hil_sim.design.gains_file import render_gains_toml
    from hil_sim.design.numerical import linearisation_mismatch
    from hil_sim.design.procedure import (DEFAULT_FRAME_PERIOD_S, DEFAULT_HEADING_POLES, DEFAULT_NOISE,
                                          DEFAULT_PITCH_POLES, NOISE_MULTIPLE, design_autopilot)
    from hil_sim.design.robustness import robustness_report
    from hil_sim.vehicle import VehicleFileError, load_vehicle

    if not 0.3 <= args.u0 <= 3.0:
        raise CommandLineError(f"--u0 {args.u0}: the design speed must be between 0.3 and 3.0 m/s")
    if not (math.isfinite(args.discrete_pole) and 0.0 <= args.discrete_pole < 1.0):
        raise CommandLineError(f"--discrete-pole {args.discrete_pole}: must be in [0, 1)")
    if args.out is not None and (args.out.is_dir() or not args.out.parent.is_dir()):
        why = "is a directory" if args.out.is_dir() else f"{args.out.parent} is not an existing folder"
        raise CommandLineError(f"--out {args.out}: cannot write the gains file there ({why})")
    try:
        vehicle = load_vehicle(args.vehicle)
    except (VehicleFileError, FileNotFoundError) as exc:
        raise CommandLineError(str(exc)) from exc
    heading_poles = _poles("--heading-poles", args.heading_poles, DEFAULT_HEADING_POLES)
    pitch_poles = _poles("--pitch-poles", args.pitch_poles, DEFAULT_PITCH_POLES)
    try:
        result = design_autopilot(vehicle, args.u0, heading_poles=heading_poles, pitch_poles=pitch_poles,
                                  amplitudes=_amplitudes(args.amplitudes), heading_discrete_pole=args.discrete_pole,
                                  pitch_discrete_pole=args.discrete_pole)
    except ValueError as exc:
        raise CommandLineError(f"design: {exc}") from None
    mismatch = linearisation_mismatch(vehicle, result)
    robust = robustness_report(vehicle, result, DEFAULT_FRAME_PERIOD_S)
    report = {
        "vehicle": vehicle.name,
        "u0_m_s": args.u0,
        "amplitudes": None if result.amplitudes is None else vars(result.amplitudes),
        "sensor_noise_1sigma": DEFAULT_NOISE, "boundary_layer_noise_multiple": NOISE_MULTIPLE,
        "steering": {"states": result.steering.states, "A": _as_list(result.steering.a),
                     "b": _as_list(result.steering.b)},
        "diving": {"states": result.diving.states, "A": _as_list(result.diving.a), "b": _as_list(result.diving.b)},
        "heading": {"poles": result.heading.poles, "h": _as_list(result.heading.h), "k": _as_list(result.heading.k),
                    "hb_inv": result.heading.hb_inv, "eta": result.heading.eta,
                    "boundary_layer": result.heading.boundary_layer},
        "pitch": {"poles": result.pitch.poles, "h": _as_list(result.pitch.h), "k": _as_list(result.pitch.k),
                  "hb_inv": result.pitch.hb_inv, "eta": result.pitch.eta,
                  "boundary_layer": result.pitch.boundary_layer},
        "numerical_cross_check": mismatch,
        "robustness": robust,
    }
    if args.out:
        text = render_gains_toml(vehicle.name, args.u0, result.heading, result.pitch, source=source_command(args),
                                 vehicle=vehicle)
        try:
            args.out.write_text(text)
        except OSError as exc:
            raise CommandLineError(f"--out {args.out}: cannot write the gains file ({exc.strerror})") from None
        report["written"] = str(args.out)
    if args.json:
        print(json.dumps(report, indent=2, default=str))
        return 0
    for name in ("heading", "pitch"):
        d = report[name]
        print(f"{name}: poles {np.round(d['poles'], 4).tolist()}  h {np.round(d['h'], 4).tolist()}  "
              f"k {np.round(d['k'], 4).tolist()}  (h^T b)^-1 {d['hb_inv']:.4f}  eta {d['eta']}  "
              f"phi {d['boundary_layer']:.3f}")
    print("robustness of the sampled loops (2 Hz zero-order hold, actuator lag; margins at the fin command):")
    for name in ("heading", "pitch"):
        r = robust[name]
        for delay in (0, 1):
            m = r[f"margins_delay{delay}"]
            label = "no delay      " if delay == 0 else "+1 frame delay"
            if not m["stable"]:
                print(f"  {name:7s} {label}: UNSTABLE (spectral radius {m['spectral_radius']})")
                continue
            print(f"  {name:7s} {label}: gain margin x{m['gain_margin_low']} .. x{m['gain_margin_high']}  "
                  f"phase margin {m['phase_margin_deg']} deg  "
                  f"tolerates +-{100 * r[f'model_error_tolerance_delay{delay}']:.0f} % "
                  f"on {', '.join(_derivatives(name))}")
    print("numerical linearisation of the full plant vs the analytic model (max |difference|):")
    for key, value in mismatch.items():
        print(f"  {key}: {value:.3g}")
    if args.out:
        print(f"gains written to {args.out}")
    return 0


def _derivatives(plane: str):
    from hil_sim.design.robustness import DIVING_DERIVATIVES, STEERING_DERIVATIVES

    return STEERING_DERIVATIVES if plane == "heading" else DIVING_DERIVATIVES
