"""Scenario files: the mission, the start state, the current and the limits of one reference run.

TOML read with tomllib; every key is required and checked, unknown keys are refused (a typo must not fall
back to a default). Optional keys, with their defaults: `seabed_depth_m` (100 m: the seabed the DVL's bottom
track needs within its range) and a `[sensors]` table (`preset = "survey"` or `file = "PATH.toml"`, one of
them, and `seed`, default 1; without the table the run is `ideal`, the navigation solution of today).
Degrees and knots are converted to SI here, at the edge.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from hil_sim.toml_file import read_toml

SCENARIO_DIR = Path(__file__).parent / "scenarios"
KNOT_M_S = 1852.0 / 3600.0

_SCHEMA = {
    "": {"name": str, "description": str, "vehicle": str, "mission": str, "speed_command_m_s": float,
         "time_limit_s": float, "home": dict, "start": dict, "current": dict},
    "home": {"lat_deg": float, "lon_deg": float},
    "start": {"north_m": float, "east_m": float, "depth_m": float, "heading_deg": float, "u_m_s": float},
    "current": {"speed_kn": float, "toward_deg": float, "vertical_m_s": float},
    "sensors": {},
}
_OPTIONAL = {"": {"seabed_depth_m": float, "sensors": dict}, "sensors": {"preset": str, "file": str, "seed": int}}


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    vehicle: str
    mission_path: Path
    speed_command_m_s: float
    time_limit_s: float
    home_lat_deg: float
    home_lon_deg: float
    start_north_m: float
    start_east_m: float
    start_depth_m: float
    start_heading_rad: float
    start_u_m_s: float
    current_speed_m_s: float
    current_toward_rad: float
    current_vertical_m_s: float
    seabed_depth_m: float = 100.0        # optional key `seabed_depth_m` (default 100 m): the DVL's bottom
    sensors: str | None = None           # optional [sensors] preset = NAME or file = PATH (default: ideal)
    sensor_seed: int = 1                 # [sensors] seed (default 1)


def _finite(value) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:   # a TOML integer beyond any float
        return False


def _check_table(table: dict, section: str, path: Path) -> None:
    schema = _SCHEMA[section]
    optional = _OPTIONAL.get(section, {})
    where = f"{path}: " + (f"[{section}] " if section else "")
    for key in table:
        if key not in schema and key not in optional:
            raise ScenarioError(f"{where}unknown key '{key}'")
    for key, kind in {**schema, **optional}.items():
        if key not in table:
            if key in optional:
                continue
            raise ScenarioError(f"{where}missing key '{key}'")
        value = table[key]
        if kind is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value):
                shown = "an integer too large for a float" if isinstance(value, int) else repr(value)
                raise ScenarioError(f"{where}'{key}' must be a finite number, got {shown}")
        elif kind is int and (isinstance(value, bool) or not isinstance(value, int)):
            raise ScenarioError(f"{where}'{key}' must be an integer, got {value!r}")
        elif not isinstance(value, kind):
            raise ScenarioError(f"{where}'{key}' must be a {kind.__name__}, got {value!r}")


def scenario_path(name_or_path: str) -> Path:
    candidate = Path(name_or_path)
    if candidate.suffix == ".toml" or candidate.exists():
        return candidate
    return SCENARIO_DIR / f"{name_or_path}.toml"


def available_scenarios() -> list[str]:
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))


def load_scenario(name_or_path: str) -> Scenario:
    """Load a scenario by name (hil_sim/scenarios/NAME.toml) or path."""
    path = scenario_path(name_or_path)
    if not path.exists():
        raise ScenarioError(f"no scenario '{name_or_path}' (known: {', '.join(available_scenarios())})")
    data = read_toml(path, ScenarioError, label=str(path), what="the scenario file")
    _check_table(data, "", path)
    for section in ("home", "start", "current"):
        _check_table(data[section], section, path)
    for key in ("speed_command_m_s", "time_limit_s"):
        if data[key] <= 0:
            raise ScenarioError(f"{path}: '{key}' must be positive, got {data[key]!r}")
    if data["current"]["speed_kn"] < 0:
        raise ScenarioError(f"{path}: [current] 'speed_kn' must not be negative")
    seabed = data.get("seabed_depth_m", 100.0)
    if seabed <= 0:
        raise ScenarioError(f"{path}: 'seabed_depth_m' must be positive, got {seabed!r}")
    sensors, sensor_seed = None, 1
    if "sensors" in data:
        table = data["sensors"]
        _check_table(table, "sensors", path)
        if ("preset" in table) == ("file" in table):
            raise ScenarioError(f"{path}: [sensors] needs one of 'preset' or 'file'")
        sensors = table["preset"] if "preset" in table else str((path.parent / table["file"]).resolve())
        sensor_seed = table.get("seed", 1)
    mission = (path.parent / data["mission"]).resolve()
    start, current, home = data["start"], data["current"], data["home"]
    return Scenario(
        name=data["name"], description=data["description"], vehicle=data["vehicle"], mission_path=mission,
        speed_command_m_s=float(data["speed_command_m_s"]), time_limit_s=float(data["time_limit_s"]),
        home_lat_deg=float(home["lat_deg"]), home_lon_deg=float(home["lon_deg"]),
        start_north_m=float(start["north_m"]), start_east_m=float(start["east_m"]),
        start_depth_m=float(start["depth_m"]), start_heading_rad=math.radians(start["heading_deg"]),
        start_u_m_s=float(start["u_m_s"]),
        current_speed_m_s=float(current["speed_kn"]) * KNOT_M_S,
        current_toward_rad=math.radians(current["toward_deg"]),
        current_vertical_m_s=float(current["vertical_m_s"]),
        seabed_depth_m=float(seabed), sensors=sensors, sensor_seed=int(sensor_seed),
    )
