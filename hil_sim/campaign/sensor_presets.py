"""Sensor presets by name for campaign cases: the one place a campaign's `sensors` value becomes a suite.

"ideal" is the navigation-solution path (no sensors, no filter); "survey" and "mems" are the sensor suites of
hil_sim/sensor_presets.py (docs/sensors.md), seeded per case with the case's seed.
"""
from __future__ import annotations

from hil_sim.sensor_presets import PRESET_NAMES, SensorSpec, SensorSpecError, load_sensor_spec

PRESETS = PRESET_NAMES


class UnknownSensorPreset(ValueError):
    """A sensor preset name that is not in PRESETS."""


def sensor_suite(name: str) -> SensorSpec | None:
    """The SensorSpec of preset `name` (None: `ideal`); UnknownSensorPreset for any other name."""
    if name not in PRESETS:
        raise UnknownSensorPreset(f"unknown sensor preset {name!r} (known: {', '.join(PRESETS)})")
    try:
        return load_sensor_spec(name)
    except SensorSpecError as exc:       # a preset that does not load is a bug, but say it in one line
        raise UnknownSensorPreset(str(exc)) from None
