"""Sensor presets by name for campaign cases: the one place a preset name becomes a SensorNoise.

Today only "ideal" (the plant's truth, no noise) exists; the presets of the sensor models (survey, mems)
plug in here when they land.
"""
from __future__ import annotations

from hil_sim.sensors import SensorNoise

PRESETS = ("ideal",)


class UnknownSensorPreset(ValueError):
    """A sensor preset name that is not in PRESETS."""


def sensor_noise(name: str, seed: int) -> SensorNoise | None:
    """The SensorNoise of preset `name` seeded with `seed` (None: truth)."""
    if name == "ideal":
        return None
    raise UnknownSensorPreset(f"unknown sensor preset {name!r} (known: {', '.join(PRESETS)})")
