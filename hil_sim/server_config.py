"""The simulator's configuration, counters, errors and time constants (used by hil_sim.server*)."""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

from firmware_iface.hil_contract import (
    CONTROL_PERIOD_US,
    DEFAULT_COMMAND_HOLD_US,
    DEFAULT_LOCKSTEP_RESEND_US,
    DEFAULT_LOCKSTEP_TIMEOUT_US,
    DEFAULT_SCALING,
    DEFAULT_STATE_RATE_HZ,
    HEARTBEAT_PERIOD_US,
    SIM_STEP_US,
    ActuatorScaling,
)
from hil_sim.scenario import Scenario
from hil_sim.sensor_presets import SensorSpec
from hil_sim.sensors import SensorNoise

SIM_DT_NS = SIM_STEP_US * 1000
STEPS_PER_FRAME = CONTROL_PERIOD_US // SIM_STEP_US
PLANT_RATE_HZ = 1_000_000 // SIM_STEP_US
HEARTBEAT_PERIOD_NS = HEARTBEAT_PERIOD_US * 1000
# An autopilot HEARTBEAT after this much silence is counted as the autopilot (re)appearing (§9).
AUTOPILOT_SILENCE_NS = 3_000_000_000


class SimServerError(RuntimeError):
    """The simulator cannot go on; the message says why."""


class LockstepTimeout(SimServerError):
    """No matching answer within LOCKSTEP_TIMEOUT (contract §10.2, step 5)."""


@dataclass(frozen=True)
class ServerConfig:
    """How the simulator runs. Times in µs (integers) except the scenario-level seconds."""

    scenario: Scenario
    lockstep: bool = True
    duration_s: float | None = None          # simulated seconds; None = the scenario's time limit
    state_rate_hz: float = DEFAULT_STATE_RATE_HZ
    send_hil_state: bool = True
    noise: SensorNoise | None = None
    resend_us: int = DEFAULT_LOCKSTEP_RESEND_US
    lockstep_timeout_us: int = DEFAULT_LOCKSTEP_TIMEOUT_US
    command_hold_us: int = DEFAULT_COMMAND_HOLD_US
    stop_on_complete: bool = False
    mute_at_s: float | None = None           # simulated time at which the simulator falls silent
    mute_for_s: float = 0.0                  # for this long: simulated s in real time, wall s in lockstep
    session: int | None = None               # None = a random session number (contract §9)
    scaling: ActuatorScaling = DEFAULT_SCALING
    sensors: SensorSpec | None = None        # sensor mode: samples instead of the navigation solution
    sensor_seed: int = 1
    withhold_fixes_s: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        duration = self.scenario.time_limit_s if self.duration_s is None else self.duration_s
        if not (isinstance(duration, (int, float)) and math.isfinite(duration) and 0 < duration <= 1e6):
            raise ValueError(f"duration_s must be in (0, 1e6] s, got {self.duration_s!r}")
        rate = self.state_rate_hz
        if not (isinstance(rate, (int, float)) and rate > 0 and math.isfinite(rate)) \
                or abs(PLANT_RATE_HZ / rate - round(PLANT_RATE_HZ / rate)) > 1e-9 or rate > PLANT_RATE_HZ:
            raise ValueError(f"state_rate_hz must divide the {PLANT_RATE_HZ} Hz plant rate "
                             f"(1, 2, 4, 5, 10, 20, 25, 50, 100), got {rate!r}")
        for name in ("resend_us", "lockstep_timeout_us", "command_hold_us"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
                raise ValueError(f"{name} must be a positive integer of µs, got {value!r}")
        if self.mute_at_s is not None and not (math.isfinite(self.mute_at_s) and self.mute_at_s >= 0):
            raise ValueError(f"mute_at_s must be a finite time >= 0 s, got {self.mute_at_s!r}")
        if not (math.isfinite(self.mute_for_s) and self.mute_for_s >= 0):
            raise ValueError(f"mute_for_s must be a finite duration >= 0 s, got {self.mute_for_s!r}")
        if self.session is not None and (isinstance(self.session, bool) or not isinstance(self.session, int)
                                         or not 0 <= self.session <= 255):
            raise ValueError(f"session must be an integer 0..255, got {self.session!r}")

    @property
    def max_steps(self) -> int:
        duration = self.scenario.time_limit_s if self.duration_s is None else self.duration_s
        return int(round(duration * 1e6 / SIM_STEP_US))


@dataclass
class ServerCounters:
    """Counts kept by the server (the endpoint keeps the message and byte counts)."""

    frames_exchanged: int = 0
    resends: int = 0
    stale_answers: int = 0
    answers_applied: int = 0
    hold_expiries: int = 0
    hold_recoveries: int = 0
    safe_steps: int = 0
    late_steps: int = 0
    slipped_steps: int = 0
    mode_mismatch_answers: int = 0
    autopilot_heartbeats: int = 0
    autopilot_appearances: int = 0
    heartbeats_sent: int = 0
    states_sent: int = 0
    sample_sends: int = 0        # real-time sensor mode: steps at which sensor messages went out
    samples_muted: int = 0       # real-time sensor mode: sensor messages lost while muted
    other_messages: Counter = field(default_factory=Counter)
