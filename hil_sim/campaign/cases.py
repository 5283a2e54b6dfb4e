"""Cases of a campaign: the Cartesian product of the spec's factors, each with a stable id and seed.

A case's id and seed are hashes of what defines it (scenario, mission, vehicle, gains, link, time limit
override, the factor values, the draw index and the spec's seed), not of its position in the product, so
adding a factor value adds cases and leaves the others (and their results) as they were.
With no current (current_kn = 0) the direction means nothing: those combinations are flown once, with the
first direction listed.

Start state:
- the scenario's own mission, with no `start_offset_m` factor: the scenario's start;
- otherwise: at the first waypoint's north/east, offset to the right of the first leg by start_offset_m
  (default 30 m, the paper's), at the scenario's start depth, heading along the first leg, at the case's
  cruise speed through the water. For the paper mission this is the paper scenario's start.
Time limit (unless the spec sets time_limit_s): 1.5 x (start-to-first-waypoint + mission length) divided by
the worst speed over ground, max(cruise - current, cruise / 2) (current straight against), at least 120 s,
rounded up to whole seconds: 932 s for the paper mission at 1.5 m/s without current, 2250 s for 1.5 km
at 1 m/s.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path

from hil_sim.campaign.spec import CampaignSpec, SpecError
from hil_sim.scenario import KNOT_M_S, SCENARIO_DIR, Scenario

DEFAULT_START_OFFSET_M = 30.0
TIME_MARGIN = 1.5
MIN_TIME_LIMIT_S = 120.0
MISSION_DIRS = (Path(__file__).resolve().parent.parent / "missions", SCENARIO_DIR)


@dataclass(frozen=True)
class Case:
    """One run of a campaign, fully resolved (SI inside except the factor columns, in the spec's units)."""

    case: str
    index: int
    scenario_ref: str
    mission: str
    mission_path: str
    vehicle: str
    gains: str
    link: str
    current_kn: float
    current_toward_deg: float
    cruise_m_s: float
    model_error_pct: float
    start_offset_m: float | None
    params: tuple[tuple[str, float], ...]
    arith: str
    sensors: str
    draw: int
    seed: int
    time_limit_s: float
    start_north_m: float
    start_east_m: float
    start_depth_m: float
    start_heading_deg: float
    start_u_m_s: float

    def scenario(self, base: Scenario) -> Scenario:
        """The scenario this case flies, from the base scenario it names."""
        name = base.name if self.mission == "scenario" else f"{base.name}:{Path(self.mission).stem}"
        return dataclasses.replace(
            base, name=name, vehicle=self.vehicle, mission_path=Path(self.mission_path),
            speed_command_m_s=self.cruise_m_s,
            time_limit_s=self.time_limit_s, start_north_m=self.start_north_m, start_east_m=self.start_east_m,
            start_depth_m=self.start_depth_m, start_heading_rad=math.radians(self.start_heading_deg),
            start_u_m_s=self.start_u_m_s, current_speed_m_s=self.current_kn * KNOT_M_S,
            current_toward_rad=math.radians(self.current_toward_deg))

    def params_text(self) -> str:
        return ";".join(f"{name}={value!r}" for name, value in self.params)


def _digest(data: dict, purpose: str) -> bytes:
    text = purpose + ":" + json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).digest()


def case_identity(definition: dict) -> tuple[str, int]:
    """(case id, case seed) from a case's defining values. The link is part of the id but not of the seed,
    so a case flown over UDP draws the same model error and noise as the same case in process."""
    seed_part = {k: v for k, v in definition.items() if k != "link"}
    return _digest(definition, "case").hex()[:10], int.from_bytes(_digest(seed_part, "seed")[:7], "big")


def resolve_scenario_ref(spec: CampaignSpec) -> str:
    ref = spec.scenario
    if ref.endswith(".toml") or "/" in ref:
        return str(spec.resolve(ref))
    return ref


def resolve_mission(spec: CampaignSpec, entry: str) -> Path:
    """A `missions` entry: relative to the spec file, else a shipped mission (hil_sim/missions, scenarios)."""
    candidates = [spec.resolve(entry)] + [d / entry for d in MISSION_DIRS]
    for path in candidates:
        if path.is_file():
            return path.resolve()
    raise SpecError(f"{spec.path}: 'missions': no mission file {entry!r} (looked beside the spec and in "
                    f"{', '.join(str(d) for d in MISSION_DIRS)})")


def _mission_waypoints(spec: CampaignSpec, path: Path, key: str):
    from autopilot.mission import MissionError
    from autopilot.mission_file import parse_qgc_wpl

    try:
        return [wp.as_tuple() for wp in parse_qgc_wpl(path.read_bytes().decode("utf-8")).mission.waypoints]
    except (OSError, UnicodeDecodeError, MissionError) as exc:
        raise SpecError(f"{spec.path}: '{key}': mission {path}: {exc}") from None


@functools.lru_cache(maxsize=64)
def mission_leg_count(mission_path: str) -> int:
    """Legs of a mission file (0 if it cannot be read: its case will record the error when it flies)."""
    from autopilot.mission import MissionError
    from autopilot.mission_file import parse_qgc_wpl

    try:
        return len(parse_qgc_wpl(Path(mission_path).read_text()).mission.waypoints) - 1
    except (OSError, UnicodeDecodeError, MissionError):
        return 0


def derived_start(waypoints, offset_m: float, depth_m: float) -> tuple[float, float, float, float]:
    """(north, east, depth, heading_deg): at the first waypoint, offset_m right of the first leg."""
    (n0, e0, _), (n1, e1, _) = waypoints[0], waypoints[1]
    course = math.atan2(e1 - e0, n1 - n0)
    return (n0 - offset_m * math.sin(course), e0 + offset_m * math.cos(course), depth_m, math.degrees(course))


def time_limit_s(waypoints, start_ned, cruise_m_s: float, current_m_s: float) -> float:
    """The rule of the module docstring."""
    length = math.dist(start_ned, waypoints[0]) + sum(math.dist(a, b) for a, b in itertools.pairwise(waypoints))
    worst_ground_speed = max(cruise_m_s - current_m_s, 0.5 * cruise_m_s)
    return float(max(MIN_TIME_LIMIT_S, math.ceil(TIME_MARGIN * length / worst_ground_speed)))


def expand(spec: CampaignSpec) -> list[Case]:
    """Every case of the spec, in a stable order (SpecError naming the key for a file that cannot be used)."""
    from autopilot.gains import GainsError, load_gains
    from hil_sim.scenario import ScenarioError, load_scenario
    from hil_sim.vehicle import VehicleFileError, load_vehicle

    scenario_ref = resolve_scenario_ref(spec)
    try:
        base = load_scenario(scenario_ref)
    except ScenarioError as exc:
        raise SpecError(f"{spec.path}: 'scenario': {exc}") from None
    gains = str(spec.resolve(spec.gains)) if spec.gains.endswith(".toml") or "/" in spec.gains else spec.gains
    try:
        load_gains(gains)
    except GainsError as exc:
        raise SpecError(f"{spec.path}: 'gains': {exc}") from None
    vehicles = []
    for entry in spec.vehicle or (base.vehicle,):
        ref = str(spec.resolve(entry)) if entry.endswith(".toml") or "/" in entry else entry
        try:
            load_vehicle(ref)
        except VehicleFileError as exc:
            raise SpecError(f"{spec.path}: 'factors.vehicle': {exc}") from None
        vehicles.append((entry, ref))
    if spec.missions is None:
        missions = [("scenario", base.mission_path, True)]
    else:
        missions = [(entry, resolve_mission(spec, entry), False) for entry in spec.missions]
    mission_points = {label: _mission_waypoints(spec, path, "missions") for label, path, _own in missions}
    currents = spec.current_kn or (base.current_speed_m_s / KNOT_M_S,)
    directions = spec.current_toward_deg or (math.degrees(base.current_toward_rad),)
    speeds = spec.cruise_m_s or (base.speed_command_m_s,)
    offsets = spec.start_offset_m or (None,)
    cases: list[Case] = []
    seen = set()
    for (label, path, own), (vehicle_entry, vehicle_ref), sensors, arith, params, cruise, kn, toward, error, \
            offset, draw in itertools.product(missions, vehicles, spec.sensors, spec.arith, spec.params, speeds,
                                              currents, directions, spec.model_error_pct, offsets,
                                              range(spec.draws)):
        if kn == 0.0:
            toward = directions[0]
        definition = {
            "scenario": spec.scenario, "mission": label, "vehicle": vehicle_entry, "gains": spec.gains,
            "link": spec.link, "time_limit_s": spec.time_limit_s, "current_kn": kn, "current_toward_deg": toward,
            "cruise_m_s": cruise, "model_error_pct": error, "start_offset_m": offset,
            "params": [list(p) for p in params], "arith": arith, "sensors": sensors, "draw": draw,
            "spec_seed": spec.seed,
        }
        case_id, seed = case_identity(definition)
        if case_id in seen:
            continue
        seen.add(case_id)
        points = mission_points[label]
        if own and offset is None:
            start = (base.start_north_m, base.start_east_m, base.start_depth_m, math.degrees(base.start_heading_rad))
            start_u = base.start_u_m_s
        else:
            start = derived_start(points, DEFAULT_START_OFFSET_M if offset is None else offset, base.start_depth_m)
            start_u = cruise
        limit = spec.time_limit_s or time_limit_s(points, start[:3], cruise, kn * KNOT_M_S)
        cases.append(Case(
            case=case_id, index=len(cases), scenario_ref=scenario_ref, mission=label, mission_path=str(path),
            vehicle=vehicle_ref, gains=gains, link=spec.link, current_kn=kn, current_toward_deg=toward,
            cruise_m_s=cruise, model_error_pct=error, start_offset_m=offset, params=params, arith=arith,
            sensors=sensors, draw=draw, seed=seed, time_limit_s=limit, start_north_m=start[0],
            start_east_m=start[1], start_depth_m=start[2], start_heading_deg=start[3], start_u_m_s=start_u))
    return cases
