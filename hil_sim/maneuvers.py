"""Standard manoeuvres of the plant alone: steady speed, turning circle, zigzag.

Each function builds its own Plant, runs it open loop with a fixed rule for the actuators, and returns a
frozen result record (SI inside; the records carry degrees where the manoeuvre is defined in degrees).
Sign convention of the plant: positive rudder turns the vehicle to port (heading decreases).
The vertical plane is left open loop (stern planes at 0), so depth and pitch drift during turns; the
results report how much.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from hil_sim.current import OceanCurrent
from hil_sim.plant import Plant
from hil_sim.vehicle import Vehicle


class ManeuverError(ValueError):
    """A manoeuvre asked for something the vehicle cannot do (the message says what)."""


@dataclass(frozen=True)
class SteadyResult:
    """Surge speed reached with a fixed rpm from a start speed (through the water)."""

    rpm: float
    start_u_m_s: float
    duration_s: float
    predicted_u_m_s: float          # prop_speed_per_rad_s * n: where thrust equals drag
    final_u_water_m_s: float
    final_u_m_s: float              # absolute (over ground) surge speed
    error_pct: float | None         # (final_u_water - predicted) / predicted * 100 (None at 0 rpm)
    t90_s: float | None             # time to cover 90 % of the change from start to predicted
    t99_s: float | None
    monotone: bool                  # surge speed through the water never reversed direction of change

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class TurnResult:
    """Turning circle after a rudder step at t = 0 from steady straight motion (heading 000)."""

    rudder_deg: float
    approach_speed_m_s: float
    rpm: float
    direction: str                  # "port" or "starboard"
    advance_m: float | None         # distance along the approach course when the heading changed 90 deg
    transfer_m: float | None        # distance across it at 90 deg
    tactical_diameter_m: float | None  # distance across it at 180 deg
    time_to_90_s: float | None
    time_to_180_s: float | None
    steady_turn_rate_deg_s: float   # at the end of the run, signed (negative = to port)
    steady_turn_diameter_m: float | None  # 2 V / |r| at the end of the run (None if r = 0)
    steady_speed_m_s: float         # water-relative speed at the end of the run
    steady_drift_angle_deg: float   # atan2(v_r, u_r) at the end of the run
    steady_roll_deg: float
    depth_change_m: float           # open-loop vertical drift over the run
    heading_change_deg: float       # total at the end of the run
    duration_s: float

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class ZigzagResult:
    """Zigzag rudder_deg / switch_deg, first rudder to +rudder_deg (a turn to port)."""

    rudder_deg: float
    switch_deg: float
    approach_speed_m_s: float
    rpm: float
    first_overshoot_deg: float | None
    second_overshoot_deg: float | None
    period_s: float | None          # first to third rudder reversal: one full heading oscillation
    time_to_first_reversal_s: float | None
    reversal_times_s: tuple[float, ...]
    completed: bool
    duration_s: float

    def as_dict(self) -> dict:
        d = asdict(self)
        d["reversal_times_s"] = list(self.reversal_times_s)
        return d


def _check_rpm(vehicle: Vehicle, rpm: float) -> float:
    rpm = float(rpm)
    if not math.isfinite(rpm) or abs(rpm) > vehicle.rpm_max:
        raise ManeuverError(f"rpm {rpm} is outside +-{vehicle.rpm_max:g}")
    return rpm


def _check_speed(vehicle: Vehicle, speed_m_s: float) -> tuple[float, float]:
    speed = float(speed_m_s)
    top = vehicle.steady_speed_m_s(vehicle.rpm_max)
    if not math.isfinite(speed) or not 0.0 < speed <= top:
        raise ManeuverError(f"speed {speed} m/s is outside (0, {top:.3f}] (the steady speed at full rpm)")
    return speed, vehicle.rpm_for_speed(speed)


def _check_rudder(vehicle: Vehicle, rudder_deg: float) -> float:
    rudder = float(rudder_deg)
    lim = math.degrees(vehicle.rudder_max_rad)
    if not math.isfinite(rudder) or abs(rudder) > lim + 1e-9 or rudder == 0.0:
        raise ManeuverError(f"rudder {rudder} deg must be non-zero and within +-{lim:g} deg")
    return rudder


def _check_duration(duration_s: float) -> float:
    d = float(duration_s)
    if not math.isfinite(d) or not 0.0 < d <= 7200.0:
        raise ManeuverError(f"duration {d} s must be in (0, 7200]")
    return d


def steady_speed(vehicle: Vehicle, rpm: float, duration_s: float = 600.0, start_u_m_s: float = 0.0,
                 current: OceanCurrent | None = None) -> SteadyResult:
    """Hold rpm from start_u_m_s (through the water) for duration_s; report the speed reached."""
    rpm = _check_rpm(vehicle, rpm)
    duration_s = _check_duration(duration_s)
    plant = Plant(vehicle, current=current)
    plant.reset(u_m_s=float(start_u_m_s), rpm=vehicle.rpm_for_speed(float(start_u_m_s)))
    plant.command(0.0, 0.0, rpm)
    predicted = vehicle.steady_speed_m_s(rpm)
    start = plant.snapshot().u_water_m_s
    change = predicted - start
    steps = round(duration_s / plant.dt_s)
    t90 = t99 = None
    prev = start
    direction = 0.0
    monotone = True
    for _ in range(steps):
        plant.step()
        s = plant.snapshot()
        uw = s.u_water_m_s
        d = uw - prev
        # 1e-12 m/s: below it the integrator only shows rounding
        if abs(d) > 1e-12:
            if direction == 0.0:
                direction = math.copysign(1.0, d)
            elif d * direction < 0.0:
                monotone = False
        prev = uw
        if change != 0.0:
            frac = (uw - start) / change
            if t90 is None and frac >= 0.9:
                t90 = s.t_us * 1e-6
            if t99 is None and frac >= 0.99:
                t99 = s.t_us * 1e-6
    s = plant.snapshot()
    err = (s.u_water_m_s - predicted) / predicted * 100.0 if predicted != 0.0 else None
    return SteadyResult(rpm=rpm, start_u_m_s=float(start_u_m_s), duration_s=duration_s, predicted_u_m_s=predicted,
                        final_u_water_m_s=s.u_water_m_s, final_u_m_s=s.u_m_s, error_pct=err, t90_s=t90, t99_s=t99,
                        monotone=monotone)


def _crossing(prev, cur, target):
    """Linear interpolation factor where |heading change| reaches target between two samples."""
    a, b = abs(prev[0]), abs(cur[0])
    f = (target - a) / (b - a) if b != a else 1.0
    return tuple(p + (c - p) * f for p, c in zip(prev, cur))


def turning_circle(vehicle: Vehicle, rudder_deg: float, speed_m_s: float, duration_s: float = 600.0,
                   turns: float = 2.0, current: OceanCurrent | None = None) -> TurnResult:
    """Rudder step at t = 0 from steady straight motion at speed_m_s; run `turns` full turns or duration_s."""
    rudder = _check_rudder(vehicle, rudder_deg)
    speed, rpm = _check_speed(vehicle, speed_m_s)
    duration_s = _check_duration(duration_s)
    if not (math.isfinite(turns) and turns > 0.0):
        raise ManeuverError(f"turns {turns} must be a positive number of full turns")
    plant = Plant(vehicle, current=current)
    plant.reset(u_m_s=speed)
    plant.command(math.radians(rudder), 0.0, rpm)
    s0 = plant.snapshot()
    steps = round(duration_s / plant.dt_s)
    change = 0.0
    last_heading = s0.heading_rad
    prev = (0.0, 0.0, 0.0, 0.0)   # (heading change, along, across, t)
    at90 = at180 = None
    target_total = math.radians(360.0 * turns)
    for _ in range(steps):
        plant.step()
        s = plant.snapshot()
        change += math.remainder(s.heading_rad - last_heading, 2.0 * math.pi)
        last_heading = s.heading_rad
        cur = (change, s.north_m - s0.north_m, s.east_m - s0.east_m, s.t_us * 1e-6)
        if at90 is None and abs(change) >= math.pi / 2:
            at90 = _crossing(prev, cur, math.pi / 2)
        if at180 is None and abs(change) >= math.pi:
            at180 = _crossing(prev, cur, math.pi)
        prev = cur
        if abs(change) >= target_total:
            break
    s = plant.snapshot()
    v_h = math.hypot(s.vn_m_s, s.ve_m_s)
    r = s.r_rad_s
    return TurnResult(
        rudder_deg=rudder, approach_speed_m_s=speed, rpm=rpm,
        direction="port" if change < 0.0 else "starboard",
        advance_m=None if at90 is None else at90[1],
        transfer_m=None if at90 is None else abs(at90[2]),
        tactical_diameter_m=None if at180 is None else abs(at180[2]),
        time_to_90_s=None if at90 is None else at90[3],
        time_to_180_s=None if at180 is None else at180[3],
        steady_turn_rate_deg_s=math.degrees(r),
        steady_turn_diameter_m=2.0 * v_h / abs(r) if r != 0.0 else None,
        steady_speed_m_s=math.hypot(s.u_water_m_s, s.v_water_m_s),
        steady_drift_angle_deg=math.degrees(math.atan2(s.v_water_m_s, s.u_water_m_s)),
        steady_roll_deg=math.degrees(s.roll_rad), depth_change_m=s.depth_m - s0.depth_m,
        heading_change_deg=math.degrees(change), duration_s=s.t_us * 1e-6)


def zigzag(vehicle: Vehicle, rudder_deg: float = 10.0, switch_deg: float = 10.0, speed_m_s: float = 1.5,
           reversals: int = 4, duration_s: float = 600.0, current: OceanCurrent | None = None) -> ZigzagResult:
    """Zigzag test: rudder +rudder_deg at t = 0, reversed each time the heading change passes +-switch_deg."""
    rudder = _check_rudder(vehicle, rudder_deg)
    switch = float(switch_deg)
    if not math.isfinite(switch) or not 0.0 < switch <= 90.0:
        raise ManeuverError(f"switch angle {switch} deg must be in (0, 90]")
    if not 3 <= int(reversals) <= 20:
        raise ManeuverError(f"reversals {reversals} must be from 3 to 20 (3 are needed for the period)")
    speed, rpm = _check_speed(vehicle, speed_m_s)
    duration_s = _check_duration(duration_s)
    plant = Plant(vehicle, current=current)
    plant.reset(u_m_s=speed)
    rudder_rad = math.radians(rudder)
    switch_rad = math.radians(switch)
    # positive rudder turns to port: the heading change first heads for -switch
    turn_sign = -1.0 if rudder > 0.0 else 1.0
    side = 1.0
    plant.command(side * rudder_rad, 0.0, rpm)
    steps = round(duration_s / plant.dt_s)
    change = 0.0
    last = plant.snapshot().heading_rad
    times: list[float] = []
    extremes: list[float] = []     # largest |heading change| beyond the switch angle after each reversal
    peak = 0.0
    for _ in range(steps):
        plant.step()
        s = plant.snapshot()
        change += math.remainder(s.heading_rad - last, 2.0 * math.pi)
        last = s.heading_rad
        heading_dir = turn_sign * side      # the way the heading is being driven now
        if times:
            peak = max(peak, -heading_dir * change)   # excursion beyond zero on the side we left
        if heading_dir * change >= switch_rad:
            if times:
                extremes.append(peak - switch_rad)
            times.append(s.t_us * 1e-6)
            side = -side
            peak = heading_dir * change
            plant.command(side * rudder_rad, 0.0, rpm)
            if len(times) >= int(reversals):
                break
    overs = [math.degrees(e) for e in extremes]
    return ZigzagResult(
        rudder_deg=rudder, switch_deg=switch, approach_speed_m_s=speed, rpm=rpm,
        first_overshoot_deg=overs[0] if overs else None,
        second_overshoot_deg=overs[1] if len(overs) > 1 else None,
        period_s=times[2] - times[0] if len(times) >= 3 else None,
        time_to_first_reversal_s=times[0] if times else None,
        reversal_times_s=tuple(times), completed=len(times) >= int(reversals),
        duration_s=plant.t_us * 1e-6)
