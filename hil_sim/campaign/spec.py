"""Campaign spec files (TOML): what to fly, the factors whose product makes the cases, the bars.

Every key is checked; an unknown key, a wrong type or a bad value raises SpecError naming the file and
the key, so the command line prints one line and exits 2. docs/campaigns.md lists every key.
Paths (scenario files, missions, vehicle and gains files) are relative to the spec file.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from hil_sim.campaign.sensor_presets import UnknownSensorPreset, sensor_suite
from hil_sim.toml_file import read_toml

LINKS = ("inproc", "udp")
ARITHS = ("float", "fixed")
BAR_KEYS = {
    # bar name: (results column it limits, "max" = the value must not exceed the bar, "min" = reach it)
    "settled_xtrack_rms_m": ("worst_settled_xtrack_rms_m", "max"),
    "settled_vtrack_rms_m": ("worst_settled_vtrack_rms_m", "max"),
    "xtrack_max_abs_m": ("worst_xtrack_max_abs_m", "max"),
    "vtrack_max_abs_m": ("worst_vtrack_max_abs_m", "max"),
    "captured": ("captured", "min"),
    "rudder_reversals_per_min": ("rudder_reversals_per_min", "max"),
    "stern_reversals_per_min": ("stern_reversals_per_min", "max"),
    "saturation_fraction": ("saturation_fraction", "max"),
    "mission_time_s": ("mission_time_s", "max"),
    # from metrics.json's mission_scores (hil_sim/mission_scores.py, docs/guidance.md)
    "all_waypoints_passed": ("all_waypoints_passed", "min"),      # 1: every waypoint within its radius
    "overshoot_after_turn_m": ("worst_overshoot_m", "max"),
    "survey_lane_coverage": ("min_lane_coverage", "min"),          # legs of 200 m or more within 1 m
    "mission_time_ratio": ("mission_time_ratio", "max"),           # against the ideal vehicle
}
_TOP_KEYS = ("name", "description", "scenario", "missions", "link", "gains", "time_limit_s", "factors", "bars")
_FACTOR_KEYS = ("current_kn", "current_toward_deg", "cruise_m_s", "model_error_pct", "start_offset_m", "params",
                "arith", "vehicle", "sensors", "draws", "seed")


class SpecError(ValueError):
    """A campaign spec that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class CampaignSpec:
    """A parsed spec. Factor lists are None where the spec leaves the scenario's value."""

    path: Path
    name: str
    description: str
    scenario: str
    missions: tuple[str, ...] | None
    link: str
    gains: str
    time_limit_s: float | None
    current_kn: tuple[float, ...] | None
    current_toward_deg: tuple[float, ...] | None
    cruise_m_s: tuple[float, ...] | None
    model_error_pct: tuple[float, ...]
    start_offset_m: tuple[float, ...] | None
    params: tuple[tuple[tuple[str, float], ...], ...]
    arith: tuple[str, ...]
    vehicle: tuple[str, ...] | None
    sensors: tuple[str, ...]
    draws: int
    seed: int
    bars: dict = field(default_factory=dict)

    @property
    def base_dir(self) -> Path:
        return self.path.parent

    def resolve(self, relative: str) -> Path:
        """A path named in the spec, relative to the spec file."""
        return (self.base_dir / relative).resolve()


def _is_number(value) -> bool:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


class _Checker:
    def __init__(self, path: Path):
        self.path = path

    def fail(self, key: str, problem: str) -> SpecError:
        return SpecError(f"{self.path}: '{key}': {problem}")

    def string(self, table: dict, key: str, where: str, default=None, required=False) -> str | None:
        if key not in table:
            if required:
                raise self.fail(where + key, "missing")
            return default
        value = table[key]
        if not isinstance(value, str) or not value.strip():
            raise self.fail(where + key, f"must be a non-empty string, got {value!r}")
        return value

    def numbers(self, table: dict, key: str, where: str, check=None, what="") -> tuple[float, ...] | None:
        """A list of finite numbers (a single number is a list of one); `check(x)` refuses a value."""
        if key not in table:
            return None
        raw = table[key]
        items = raw if isinstance(raw, list) else [raw]
        if not items:
            raise self.fail(where + key, "must list at least one value")
        out = []
        for item in items:
            if not _is_number(item):
                raise self.fail(where + key, f"must be a finite number or a list of them, got {item!r}")
            if check is not None and not check(item):
                raise self.fail(where + key, f"{item!r} is out of range: {what}")
            out.append(float(item))
        if len(set(out)) != len(out):
            raise self.fail(where + key, f"lists a value twice: {items!r}")
        return tuple(out)

    def strings(self, table: dict, key: str, where: str, allowed=None) -> tuple[str, ...] | None:
        if key not in table:
            return None
        raw = table[key]
        items = raw if isinstance(raw, list) else [raw]
        if not items:
            raise self.fail(where + key, "must list at least one value")
        for item in items:
            if not isinstance(item, str) or not item.strip():
                raise self.fail(where + key, f"must be a non-empty string or a list of them, got {item!r}")
            if allowed is not None and item not in allowed:
                raise self.fail(where + key, f"{item!r} is not one of {', '.join(allowed)}")
        if len(set(items)) != len(items):
            raise self.fail(where + key, f"lists a value twice: {items!r}")
        return tuple(items)

    def integer(self, table: dict, key: str, where: str, default: int, minimum: int) -> int:
        if key not in table:
            return default
        value = table[key]
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            raise self.fail(where + key, f"must be an integer >= {minimum}, got {value!r}")
        return value

    def unknown(self, table: dict, known: tuple, where: str) -> None:
        for key in table:
            if key not in known:
                raise self.fail(where + key, f"unknown key (known: {', '.join(known)})")


def _param_sets(ck: _Checker, factors: dict) -> tuple[tuple[tuple[str, float], ...], ...]:
    from autopilot.params import ParamError, ParamSet

    if "params" not in factors:
        return ((),)
    raw = factors["params"]
    if not isinstance(raw, list) or not raw:
        raise ck.fail("factors.params", "must be a list of tables of parameter overrides, e.g. [{}, {GUID_H_KP = 0.1}]")
    out = []
    for i, table in enumerate(raw):
        if not isinstance(table, dict):
            raise ck.fail(f"factors.params[{i}]", f"must be a table NAME = VALUE, got {table!r}")
        base = ParamSet.default()
        for name, value in table.items():
            try:
                base = base.with_value(name, value)
            except ParamError as exc:
                raise ck.fail(f"factors.params[{i}].{name}", str(exc)) from None
        out.append(tuple(sorted((name, float(value)) for name, value in table.items())))
    if len(set(out)) != len(out):
        raise ck.fail("factors.params", "lists the same set of overrides twice")
    return tuple(out)


def _bars(ck: _Checker, data: dict) -> dict:
    if "bars" not in data:
        return {}
    bars = data["bars"]
    if not isinstance(bars, dict):
        raise ck.fail("bars", "must be a table, e.g. [bars] settled_xtrack_rms_m = 1.0")
    ck.unknown(bars, tuple(BAR_KEYS), "bars.")
    for key, value in bars.items():
        if not _is_number(value) or value < 0:
            raise ck.fail(f"bars.{key}", f"must be a finite number >= 0, got {value!r}")
    if "captured" in bars and bars["captured"] > 1:
        raise ck.fail("bars.captured", f"is the fraction of waypoints captured (0..1), got {bars['captured']!r}")
    return {key: float(value) for key, value in bars.items()}


def load_spec(path: str | Path) -> CampaignSpec:
    """Read and check a campaign spec (SpecError naming the file and key on any defect)."""
    path = Path(path)
    data = read_toml(path, SpecError, label=str(path), what="the campaign spec")
    ck = _Checker(path)
    ck.unknown(data, _TOP_KEYS, "")
    name = ck.string(data, "name", "", required=True)
    description = ck.string(data, "description", "", default="")
    scenario = ck.string(data, "scenario", "", required=True)
    missions = ck.strings(data, "missions", "")
    link = ck.string(data, "link", "", default="inproc")
    if link not in LINKS:
        raise ck.fail("link", f"{link!r} is not one of {', '.join(LINKS)}")
    gains = ck.string(data, "gains", "", default="nps_auv_u1p5")
    time_limit = ck.numbers(data, "time_limit_s", "", check=lambda x: x > 0, what="must be > 0")
    if time_limit is not None and isinstance(data["time_limit_s"], list):
        raise ck.fail("time_limit_s", "must be one number of seconds (it applies to every case)")
    factors = data.get("factors", {})
    if not isinstance(factors, dict):
        raise ck.fail("factors", "must be a table")
    ck.unknown(factors, _FACTOR_KEYS, "factors.")
    w = "factors."
    sensors = ck.strings(factors, "sensors", w) or ("ideal",)
    for preset in sensors:
        try:
            sensor_suite(preset)
        except UnknownSensorPreset as exc:
            raise ck.fail("factors.sensors", str(exc)) from None
    return CampaignSpec(
        path=path, name=name, description=description, scenario=scenario, missions=missions, link=link,
        gains=gains, time_limit_s=None if time_limit is None else time_limit[0],
        current_kn=ck.numbers(factors, "current_kn", w, check=lambda x: 0 <= x <= 10, what="0 to 10 kn"),
        current_toward_deg=ck.numbers(factors, "current_toward_deg", w, check=lambda x: -360 <= x <= 360,
                                      what="-360 to 360 deg"),
        cruise_m_s=ck.numbers(factors, "cruise_m_s", w, check=lambda x: 0 < x <= 5, what="above 0, at most 5 m/s"),
        model_error_pct=ck.numbers(factors, "model_error_pct", w, check=lambda x: 0 <= x < 100,
                                   what="0 to below 100 %") or (0.0,),
        start_offset_m=ck.numbers(factors, "start_offset_m", w, check=lambda x: abs(x) <= 1000,
                                  what="within +-1000 m"),
        params=_param_sets(ck, factors),
        arith=ck.strings(factors, "arith", w, allowed=ARITHS) or ("float",),
        vehicle=ck.strings(factors, "vehicle", w),
        sensors=sensors,
        draws=ck.integer(factors, "draws", w, default=1, minimum=1),
        seed=ck.integer(factors, "seed", w, default=0, minimum=0),
        bars=_bars(ck, data),
    )
