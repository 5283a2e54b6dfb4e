"""Shared helpers for the plant tests (the name is unique across tests/ because of pytest's rootdir imports)."""
from __future__ import annotations

import functools
import math

from hil_sim.plant import Plant
from hil_sim.vehicle import load_vehicle


@functools.lru_cache(maxsize=1)
def nps():
    return load_vehicle("nps_auv")


def run(plant: Plant, seconds: float, every_s: float | None = None):
    """Step the plant for `seconds`; return snapshots taken every `every_s` (and at the end)."""
    steps = round(seconds / plant.dt_s)
    every = None if every_s is None else max(1, round(every_s / plant.dt_s))
    out = []
    for i in range(1, steps + 1):
        plant.step()
        if every is not None and i % every == 0:
            out.append(plant.snapshot())
    if not out or out[-1].t_us != plant.t_us:
        out.append(plant.snapshot())
    return out


def peak_abs_after(values, start_index: int) -> float:
    return max(abs(v) for v in values[start_index:])


def deg(x: float) -> float:
    return math.degrees(x)
