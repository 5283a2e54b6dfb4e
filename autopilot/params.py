"""The autopilot's parameter table: every gain, limit and timeout, with unit, range, default, meaning.

Names follow MAVLink habits (<= 16 characters, upper case, unit suffix where it helps). Angles are in
degrees here because this table is an edge (a ground station shows it); they become radians once, when the
frame configuration is built. `ParamSet` is immutable: `with_value` returns a new set and refuses an
unknown name, a non-number, a non-finite or out-of-range value, or a fraction for an integer parameter,
with a ParamError naming the parameter. A new set is swapped in between frames, as a whole.

The guidance gains are starting values for closed-loop tuning. Heading Kp is 0.1 rad/m, above the
0.03-0.06 first suggested, for a structural reason: in P mode the steady state is |d| = crab / Kp, and
unless Kp * D_max exceeds the largest steady crab angle (28.9 deg = 0.504 rad on BC with the 1.5 kn
current) that equilibrium lies outside D_max, so PID mode (the integral) is never entered and the vehicle
stays about 10 m off the leg. Kp = 0.1 gives 0.5 rad at 5 m. The other defaults (Kd, the vertical gains,
the speed gains, the 30 m acceptance sphere, about the vehicle's turning radius plus the drift during a
turn) come from a coarse sweep of closed-loop runs against the plant; see docs/guidance.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

NAME_MAX_LEN = 16

SMC_FUNC_SIGN, SMC_FUNC_SAT, SMC_FUNC_TANH = 0, 1, 2
WP_CAPTURE_SPHERE, WP_CAPTURE_PLANE, WP_CAPTURE_EITHER = 0, 1, 2


class ParamError(ValueError):
    """A parameter that cannot be set; the message names it."""


@dataclass(frozen=True)
class ParamDef:
    name: str
    unit: str
    min: float
    max: float
    default: float
    description: str
    integer: bool = False


PARAM_TABLE: tuple = (
    ParamDef("FRAME_PERIOD_MS", "ms", 50, 2000, 500, "control frame period (the laws' dt)", integer=True),
    ParamDef("GUID_H_KP", "rad/m", 0.0, 1.0, 0.1, "heading guidance proportional gain on d1"),
    ParamDef("GUID_H_KI", "rad/(m*s)", 0.0, 0.1, 0.005, "heading guidance integral gain (PID mode only)"),
    ParamDef("GUID_H_KD", "rad*s/m", 0.0, 20.0, 1.0, "heading guidance derivative gain (PID mode only)"),
    ParamDef("GUID_H_DMAX_M", "m", 0.0, 100.0, 5.0, "|d1| at or below which heading guidance is PID, else P"),
    ParamDef("GUID_H_LIM_DEG", "deg", 1.0, 45.0, 45.0, "limit of the heading correction psi'"),
    ParamDef("GUID_H_IMAX_DEG", "deg", 0.0, 45.0, 40.0, "limit of the heading integral term"),
    ParamDef("GUID_V_KP", "rad/m", 0.0, 1.0, 0.06, "pitch guidance proportional gain on d2"),
    ParamDef("GUID_V_KI", "rad/(m*s)", 0.0, 0.1, 0.005, "pitch guidance integral gain (PID mode only)"),
    ParamDef("GUID_V_KD", "rad*s/m", 0.0, 20.0, 0.3, "pitch guidance derivative gain (PID mode only)"),
    ParamDef("GUID_V_DMAX_M", "m", 0.0, 100.0, 5.0, "|d2| at or below which pitch guidance is PID, else P"),
    ParamDef("GUID_V_LIM_DEG", "deg", 1.0, 30.0, 15.0, "limit of the pitch correction theta'"),
    ParamDef("GUID_V_IMAX_DEG", "deg", 0.0, 30.0, 10.0, "limit of the pitch integral term"),
    ParamDef("GUID_BUMP_TAU_S", "s", 0.5, 120.0, 5.0, "decay time of the bumpless mode-transfer term"),
    ParamDef("SMC_FUNC", "enum", 0, 2, SMC_FUNC_SAT, "switching function: 0 sign (paper), 1 sat, 2 tanh",
             integer=True),
    ParamDef("SMC_H_ETA_SCL", "-", 0.0, 10.0, 1.0, "scale on the gains file's heading eta"),
    ParamDef("SMC_H_PHI_SCL", "-", 0.01, 100.0, 1.0, "scale on the gains file's heading boundary layer"),
    ParamDef("SMC_P_ETA_SCL", "-", 0.0, 10.0, 1.0, "scale on the gains file's pitch eta"),
    ParamDef("SMC_P_PHI_SCL", "-", 0.01, 100.0, 1.0, "scale on the gains file's pitch boundary layer"),
    ParamDef("SMC_P_TI_MAX", "rad*s", 0.0, 10.0, 1.0, "clamp of the pitch law's integral state theta_I"),
    ParamDef("SMC_RUD_MAX_DEG", "deg", 1.0, 30.0, 20.0, "rudder command limit"),
    ParamDef("SMC_STN_MAX_DEG", "deg", 1.0, 30.0, 20.0, "stern-plane command limit"),
    ParamDef("SPD_CRUISE_M_S", "m/s", 0.0, 2.5, 1.5, "surge speed command through the water"),
    ParamDef("SPD_KP", "rpm/(m/s)", 0.0, 5000.0, 500.0, "speed loop proportional gain"),
    ParamDef("SPD_KI", "rpm/m", 0.0, 2000.0, 10.0, "speed loop integral gain"),
    ParamDef("SPD_IMAX_RPM", "rpm", 0.0, 1500.0, 300.0, "limit of the speed integral term"),
    ParamDef("SPD_FF_RPM_MPS", "rpm/(m/s)", 0.0, 2000.0, 795.8, "propeller feedforward, steady rpm per m/s"),
    ParamDef("SPD_RPM_MAX", "rpm", 100.0, 3000.0, 1500.0, "propeller command limit"),
    ParamDef("WP_RADIUS_M", "m", 1.0, 100.0, 30.0, "acceptance sphere radius around a waypoint"),
    ParamDef("WP_CAPTURE", "enum", 0, 2, WP_CAPTURE_EITHER, "capture by 0 sphere, 1 plane, 2 either",
             integer=True),
    ParamDef("FS_TIMEOUT_MS", "ms", 200, 60000, 1500, "nav-input silence before the executive's failsafe",
             integer=True),
)

PARAM_DEFS = {d.name: d for d in PARAM_TABLE}
_INDEX = {d.name: i for i, d in enumerate(PARAM_TABLE)}


def param_def(name: str) -> ParamDef:
    """The definition of parameter `name`; ParamError for an unknown name."""
    try:
        return PARAM_DEFS[name]
    except (KeyError, TypeError):
        raise ParamError(f"unknown parameter {name!r}") from None


def check_value(name: str, value) -> float | int:
    """`value` checked against `name`'s definition; returns it as float (or int for integer params)."""
    d = param_def(name)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParamError(f"parameter {name}: value must be a number, got {value!r}")
    try:
        value = float(value)
    except OverflowError:
        raise ParamError(f"parameter {name}: value {value!r} is too large to be a number") from None
    if not math.isfinite(value):
        raise ParamError(f"parameter {name}: value {value!r} is not finite")
    if not d.min <= value <= d.max:
        raise ParamError(f"parameter {name}: value {value!r} {d.unit} is outside [{d.min}, {d.max}]")
    if d.integer:
        if not value.is_integer():
            raise ParamError(f"parameter {name}: value {value!r} must be an integer")
        return int(value)
    return value


@dataclass(frozen=True)
class ParamSet:
    """All parameter values, in PARAM_TABLE order. Immutable; build new sets with `with_value`."""

    values: tuple

    def __post_init__(self) -> None:
        if len(self.values) != len(PARAM_TABLE):
            raise ParamError(f"ParamSet needs {len(PARAM_TABLE)} values, got {len(self.values)}")
        for d, v in zip(PARAM_TABLE, self.values):
            check_value(d.name, v)

    @classmethod
    def default(cls) -> "ParamSet":
        return cls(values=tuple(check_value(d.name, d.default) for d in PARAM_TABLE))

    def __getitem__(self, name: str):
        param_def(name)
        return self.values[_INDEX[name]]

    def get(self, name: str):
        """The value of `name` (ParamError if unknown; there is no default to hide a typo)."""
        return self[name]

    def with_value(self, name: str, value) -> "ParamSet":
        """A new set with `name` = `value`, validated (ParamError naming it)."""
        checked = check_value(name, value)
        values = list(self.values)
        values[_INDEX[name]] = checked
        return ParamSet(values=tuple(values))

    def with_values(self, changes: dict) -> "ParamSet":
        """A new set with several values changed; all validated before any is applied."""
        result = self
        for name, value in changes.items():
            result = result.with_value(name, value)
        return result

    def as_dict(self) -> dict:
        return {d.name: v for d, v in zip(PARAM_TABLE, self.values)}
