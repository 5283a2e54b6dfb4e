"""Model error for a campaign case: every hydrodynamic and control derivative scaled by its own factor.

Each coefficient of the vehicle file's [coefficients] tables except the added-mass 'dot' terms (Xudot,
Yvdot, Yrdot, Ypdot, Zwdot, Zqdot, Kpdot, Kvdot, Krdot, Mqdot, Mwdot, Npdot, Nrdot, Nvdot) is multiplied by
an independent factor drawn uniformly from [1 - p, 1 + p], p = model_error_pct / 100, from a random.Random
seeded with the case seed, in the vehicle file's coefficient order. The mass matrix (rigid body + added
mass) is therefore unchanged; cross-flow drag, the propeller constants and the actuator limits are not
perturbed. p = 0 gives factors of exactly 1.0.
"""
from __future__ import annotations

import dataclasses
import random
import re
from pathlib import Path
from types import MappingProxyType

from hil_sim.vehicle import COEFFICIENT_GROUPS, Vehicle


def perturbed_names() -> tuple[str, ...]:
    """The coefficient names that model error scales, in the order the factors are drawn."""
    return tuple(n for names in COEFFICIENT_GROUPS.values() for n in names if not n.endswith("dot"))


def error_factors(model_error_pct: float, seed: int) -> dict[str, float]:
    """{coefficient: factor}, each factor uniform in [1 - p, 1 + p] (p = model_error_pct / 100)."""
    p = model_error_pct / 100.0
    rng = random.Random(seed)
    return {name: 1.0 + p * (2.0 * rng.random() - 1.0) for name in perturbed_names()}


def perturb_vehicle(vehicle: Vehicle, model_error_pct: float, seed: int) -> Vehicle:
    """A copy of `vehicle` with its derivatives scaled by error_factors(model_error_pct, seed)."""
    if model_error_pct == 0:
        return vehicle
    factors = error_factors(model_error_pct, seed)
    coeff = {name: value * factors.get(name, 1.0) for name, value in vehicle.coeff.items()}
    return dataclasses.replace(vehicle, coeff=MappingProxyType(coeff),
                               description=f"{vehicle.description} (model error {model_error_pct:g} %, "
                                           f"seed {seed})")


_COEFF_LINE = re.compile(r'^(\s*"?)([^"\s=]+)("?\s*=\s*\{\s*value\s*=\s*)([^,}]+)(.*)$')


def write_vehicle_file(vehicle: Vehicle, out_path: Path) -> Path:
    """Write `vehicle`'s coefficients into a copy of its source file (for the simulator process of a
    `link = "udp"` case); the copy loads back to the same coefficients. ValueError if it does not."""
    from hil_sim.vehicle import load_vehicle

    lines = Path(vehicle.source_path).read_text().splitlines()
    in_coefficients = False
    for i, line in enumerate(lines):
        stripped = line.strip()
        if stripped.startswith("["):
            in_coefficients = stripped.startswith("[coefficients")
            continue
        match = _COEFF_LINE.match(line) if in_coefficients else None
        if match and match.group(2) in vehicle.coeff:
            lines[i] = (f"{match.group(1)}{match.group(2)}{match.group(3)}"
                        f"{vehicle.coeff[match.group(2)]!r}{match.group(5)}")
    out_path.write_text("\n".join(lines) + "\n")
    loaded = load_vehicle(out_path)
    if dict(loaded.coeff) != dict(vehicle.coeff):
        raise ValueError(f"{out_path}: the rewritten vehicle file does not load back to the perturbed coefficients")
    return out_path
