"""The closed loop in one process, in simulated time: plant at 100 Hz, autopilot frames at 2 Hz (zero-order hold).

The autopilot side is the same Firmware and Executive the autopilot process runs, driven in lockstep by the
plant's time stamps; it sees the vehicle only through NavSensors (a NavInput per frame) and acts on it only
through the ActuatorCommand it writes. Runs as fast as it computes.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

from firmware_iface.platform.clocks import PerfCounter, SimClock
from autopilot.executive import Executive
from autopilot.firmware import Firmware
from autopilot.frame import build_frame_config, mission_turn_plans
from autopilot.mission_file import parse_qgc_wpl
from autopilot.params import ParamSet
from hil_sim.current import OceanCurrent
from firmware_iface.platform.frame_log import FrameLog
from hil_sim.plant import Plant
from hil_sim.scenario import Scenario
from hil_sim.sensors import NavSensors, SensorNoise
from hil_sim.truth_log import TruthLog
from hil_sim.vehicle import load_vehicle

PLANT_DT_S = 0.01
PLANT_DT_US = 10_000


@dataclass(frozen=True)
class AutopilotSetup:
    """What the autopilot is flown with: gains file name or path, arithmetic, parameter overrides."""

    gains: str = "nps_auv_u1p5"
    arith: str = "float"
    param_overrides: tuple[tuple[str, float], ...] = ()
    noise: SensorNoise | None = None

    def params(self, scenario: Scenario) -> ParamSet:
        """Defaults, then the gains file's [params], the scenario's speed, the overrides; GainsError (a
        ValueError) for a command limit above the gains file's [limits]."""
        from autopilot.gains import check_command_limits, load_gains

        gains = load_gains(self.gains)
        params = ParamSet.default().with_values(dict(gains.params))
        params = params.with_value("SPD_CRUISE_M_S", scenario.speed_command_m_s)
        for name, value in self.param_overrides:
            params = params.with_value(name, value)
        check_command_limits(params, gains)
        return params


@dataclass
class RunRecord:
    """Everything a run produced, for the run folder and the metrics."""

    scenario: Scenario
    setup: AutopilotSetup
    link: str
    waypoints_ned: list
    truth: TruthLog
    frames: FrameLog
    executive_stats: dict
    firmware_counts: dict
    plant_clamps: dict
    sim_time_s: float
    wall_time_s: float
    mission_complete: bool
    params: ParamSet
    vehicle: object
    link_stats: dict
    turn_plans: tuple = ()   # the autopilot's TurnPlan per leg (wheel-over, acceptance radius), for scoring


def build_plant(scenario: Scenario, vehicle=None):
    """(vehicle, plant at the scenario's start); `vehicle` (a Vehicle) replaces the scenario's file when given."""
    vehicle = load_vehicle(scenario.vehicle) if vehicle is None else vehicle
    current = OceanCurrent(speed_m_s=scenario.current_speed_m_s, toward_rad=scenario.current_toward_rad,
                           vertical_m_s=scenario.current_vertical_m_s)
    plant = Plant(vehicle, current=current, dt_s=PLANT_DT_S)
    plant.reset(north_m=scenario.start_north_m, east_m=scenario.start_east_m, depth_m=scenario.start_depth_m,
                heading_rad=scenario.start_heading_rad, u_m_s=scenario.start_u_m_s)
    return vehicle, plant


def load_mission(scenario: Scenario):
    return parse_qgc_wpl(scenario.mission_path.read_text())


def run_inproc(scenario: Scenario, setup: AutopilotSetup = AutopilotSetup(), *, vehicle=None) -> RunRecord:
    """Fly the scenario closed-loop in this process; stops when the mission completes or at the time limit.
    `vehicle`: a Vehicle to fly instead of the scenario's file (a model-error case: scaled coefficients)."""
    wall_start = time.perf_counter()
    vehicle, plant = build_plant(scenario, vehicle)
    mission_file = load_mission(scenario)
    params = setup.params(scenario)
    cfg = build_frame_config(mission_file.mission, params, setup.gains, arith=setup.arith)
    sensors = NavSensors(setup.noise)
    frames = FrameLog()
    perf = PerfCounter()

    def on_output(cmd, _t_us):
        plant.command(cmd.rudder_rad, cmd.stern_plane_rad, cmd.propeller_rpm)

    firmware = Firmware(cfg, on_output=on_output)
    clock = SimClock()
    executive = Executive(firmware.task_table(), clock, perf, period_ns=cfg.frame_period_us * 1000, t0_ns=0)
    steps_per_frame = cfg.frame_period_us // PLANT_DT_US
    max_steps = int(round(scenario.time_limit_s / PLANT_DT_S))
    truth = TruthLog(max_steps + 1)
    truth.append(plant.snapshot())
    complete = False
    for step in range(max_steps):
        if step % steps_per_frame == 0:
            snap = plant.snapshot()
            firmware.offer_input(sensors.measure(snap))
            clock.set_time_ns(snap.t_us * 1000)
            t_a = perf.perf_ns()
            ran = executive.tick(snap.t_us * 1000)
            compute_us = (perf.perf_ns() - t_a) / 1000.0
            info = firmware.last_info
            if ran is not None and info is not None:
                frames.append(info, firmware.output, compute_us)
                if info.mission_complete:
                    complete = True
                    break
        plant.step()
        truth.append(plant.snapshot())
    sim_time_s = plant.step_index * PLANT_DT_S
    return RunRecord(
        scenario=scenario, setup=setup, link="inproc",
        waypoints_ned=[wp.as_tuple() for wp in mission_file.mission.waypoints],
        truth=truth, frames=frames, executive_stats=executive.stats_snapshot(),
        firmware_counts={"failsafe_entries": firmware.failsafe_entries, "frames_run": firmware.frames_run},
        plant_clamps=dict(plant.clamp_counts), sim_time_s=sim_time_s,
        wall_time_s=time.perf_counter() - wall_start, mission_complete=complete, params=params,
        turn_plans=mission_turn_plans(mission_file.mission, params),
        vehicle=vehicle, link_stats={"messages_to_autopilot": 0, "messages_to_sim": 0, "bad_crc": 0, "dropped": 0},
    )
