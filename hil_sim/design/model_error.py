"""A model-error sweep of one vehicle and its designed gains, in process: the plant flies scaled derivatives.

    rows = model_error_sweep("remus100", "remus100_u1p5", "paper-current", fraction=0.2)

Each case scales the hydrodynamic and control derivatives the robustness report scales (robustness.py:
STEERING_DERIVATIVES, DIVING_DERIVATIVES) by 1 + s * fraction, s in {-1, +1} per group of the same sign
pattern: all up, all down, damping up with control down, damping down with control up, for each plane and for
both at once; the added-mass ('dot') terms are untouched. Scored from the plant's truth (hil_sim.metrics).
"""
from __future__ import annotations

import dataclasses
from pathlib import Path
from types import MappingProxyType

from hil_sim.design.robustness import DIVING_DERIVATIVES, STEERING_DERIVATIVES
from hil_sim.run_folder import write_run_folder
from hil_sim.run_inproc import AutopilotSetup, run_inproc
from hil_sim.scenario import load_scenario
from hil_sim.vehicle import load_vehicle

_CONTROL = ("Ydr", "Ndr", "Zds", "Mds")


def scaled_vehicle(vehicle, damping_scale: float, control_scale: float, names):
    """The vehicle with `names` scaled: control derivatives by control_scale, the others by damping_scale."""
    coeff = dict(vehicle.coeff)
    for name in names:
        coeff[name] *= control_scale if name in _CONTROL else damping_scale
    return dataclasses.replace(vehicle, coeff=MappingProxyType(coeff))


def cases(fraction: float):
    """(label, damping scale, control scale, derivative names) of the sweep."""
    out = []
    planes = (("heading", STEERING_DERIVATIVES), ("pitch", DIVING_DERIVATIVES),
              ("both", STEERING_DERIVATIVES + DIVING_DERIVATIVES))
    for plane, names in planes:
        for d, c in ((1, 1), (-1, -1), (1, -1), (-1, 1)):
            out.append((f"{plane} damping {d * fraction:+.0%} control {c * fraction:+.0%}",
                        1.0 + d * fraction, 1.0 + c * fraction, names))
    return out


def fly(vehicle_name: str, gains: str, scenario_name: str, vehicle, out_dir) -> dict:
    """One in-process run of the scenario with `vehicle` as the plant (the autopilot keeps its gains)."""
    scenario = dataclasses.replace(load_scenario(scenario_name), vehicle=vehicle_name)
    return write_run_folder(run_inproc(scenario, AutopilotSetup(gains=gains), vehicle=vehicle), out_dir)


def model_error_sweep(vehicle_name: str, gains: str, scenario_name: str, fraction: float, out_root) -> list[dict]:
    """One row per case of `cases(fraction)`: captured, worst settled RMS (m), reversals per minute."""
    out_root = Path(out_root)
    base = load_vehicle(vehicle_name)
    rows = []
    for i, (label, d, c, names) in enumerate(cases(fraction)):
        m = fly(vehicle_name, gains, scenario_name, scaled_vehicle(base, d, c, names), out_root / f"case{i:02d}")
        settled = [max(leg["settled_xtrack_rms_m"] or 0.0, leg["settled_vtrack_rms_m"] or 0.0) for leg in m["legs"]]
        rows.append({"case": label, "all_reached": m["all_reached"], "worst_settled_rms_m": max(settled),
                     "rudder_reversals_per_min": m["rudder_reversals_per_min"],
                     "stern_reversals_per_min": m["stern_reversals_per_min"]})
    return rows
