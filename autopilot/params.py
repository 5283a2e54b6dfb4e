"""The autopilot's parameter table: every gain, limit and timeout, with unit, range, default, meaning.

Names follow MAVLink habits (<= 16 characters, upper case, unit suffix where it helps). Angles are in
degrees here because this table is an edge (a ground station shows it); they become radians once, when the
frame configuration is built. `ParamSet` is immutable: `with_value` returns a new set and refuses an
unknown name, a non-number, a non-finite or out-of-range value, or a fraction for an integer parameter,
with a ParamError naming the parameter. A new set is swapped in between frames, as a whole.

Defaults fly the closing-rate law about the observed crab (GUID_LAW 3) with pass-by turns (WP_TURN_MODE 1); how
each default was chosen and what it gives is in docs/guidance.md ("Defaults", "Guidance for any mission").
PAPER_LAW_PARAMS selects the paper's law alone, whose integral must hold the whole crab.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

NAME_MAX_LEN = 16

SMC_FUNC_SIGN, SMC_FUNC_SAT, SMC_FUNC_TANH = 0, 1, 2
WP_CAPTURE_SPHERE, WP_CAPTURE_PLANE, WP_CAPTURE_EITHER = 0, 1, 2
GUID_LAW_PAPER, GUID_LAW_ILOS, GUID_LAW_ALOS, GUID_LAW_RATE = 0, 1, 2, 3
WP_TURN_PASS_THROUGH, WP_TURN_PASS_BY = 0, 1
MIS_END_HOLD, MIS_END_SURFACE, MIS_END_LOITER = 0, 1, 2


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
    ParamDef("GUID_H_KP", "rad/m", 0.0, 1.0, 0.12, "heading guidance proportional gain on d1"),
    ParamDef("GUID_H_KI", "rad/(m*s)", 0.0, 0.1, 0.002, "heading guidance integral gain (PID mode only)"),
    ParamDef("GUID_H_KD", "rad*s/m", 0.0, 20.0, 0.75, "heading guidance derivative gain (PID mode only)"),
    ParamDef("GUID_H_DMAX_M", "m", 0.0, 100.0, 5.0, "|d1| at or below which heading guidance is PID, else P"),
    ParamDef("GUID_H_LIM_DEG", "deg", 1.0, 45.0, 45.0, "limit of the heading correction psi'"),
    ParamDef("GUID_H_IMAX_DEG", "deg", 0.0, 45.0, 2.0, "limit of the heading integral term"),
    ParamDef("GUID_V_KP", "rad/m", 0.0, 1.0, 0.06, "pitch guidance proportional gain on d2"),
    ParamDef("GUID_V_KI", "rad/(m*s)", 0.0, 0.1, 0.005, "pitch guidance integral gain (PID mode only)"),
    ParamDef("GUID_V_KD", "rad*s/m", 0.0, 20.0, 0.3, "pitch guidance derivative gain (PID mode only)"),
    ParamDef("GUID_V_DMAX_M", "m", 0.0, 100.0, 5.0, "|d2| at or below which pitch guidance is PID, else P"),
    ParamDef("GUID_V_LIM_DEG", "deg", 1.0, 30.0, 15.0, "limit of the pitch correction theta'"),
    ParamDef("GUID_V_IMAX_DEG", "deg", 0.0, 30.0, 10.0, "limit of the pitch integral term"),
    ParamDef("GUID_BUMP_TAU_S", "s", 0.5, 120.0, 5.0, "decay time of the bumpless mode-transfer term"),
    ParamDef("GUID_CUR_FF", "enum", 0, 1, 1, "heading about the estimated crab angle: 0 off (paper), 1 on",
             integer=True),
    ParamDef("GUID_CUR_TAU_S", "s", 2.0, 600.0, 10.0, "time constant of the ocean-current observer"),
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
    ParamDef("WP_RADIUS_M", "m", 1.0, 100.0, 50.0, "acceptance sphere radius around a waypoint"),
    ParamDef("WP_CAPTURE", "enum", 0, 2, WP_CAPTURE_EITHER, "capture by 0 sphere, 1 plane, 2 either",
             integer=True),
    ParamDef("FS_TIMEOUT_MS", "ms", 200, 60000, 1500, "nav-input silence before the executive's failsafe",
             integer=True),
    # guidance for any mission (docs/guidance.md, "Line of sight" and "Turns"); appended, table order is the index
    ParamDef("GUID_LAW", "enum", 0, 3, GUID_LAW_RATE,
             "heading law: 0 paper multi-mode, 1 ILOS, 2 ALOS, 3 closing rate",
             integer=True),
    ParamDef("GUID_LOS_LA_M", "m", 2.0, 200.0, 20.0, "LOS look-ahead distance Delta"),
    ParamDef("GUID_LOS_CHI_DEG", "deg", 5.0, 45.0, 45.0, "LOS bound on the closing course angle"),
    ParamDef("GUID_LOS_KI", "-", 0.0, 2.0, 0.0, "ILOS integral weight sigma (-) / ALOS gain gamma (rad/(m*s))"),
    ParamDef("GUID_LOS_IMAX", "m|deg", 0.0, 200.0, 20.0, "ILOS |y_int| bound (m) / ALOS |beta_hat| bound (deg)"),
    ParamDef("WP_TURN_MODE", "enum", 0, 1, WP_TURN_PASS_BY,
             "0 pass-through (sphere WP_RADIUS_M / plane), 1 pass-by (wheel-over)", integer=True),
    ParamDef("WP_TURN_R_M", "m", 1.0, 500.0, 16.8, "turning radius at full rudder (steady turn diameter / 2)"),
    ParamDef("WP_TURN_LAG_M", "m", 0.0, 200.0, 6.5, "advance at 90 deg minus the turning radius (rudder lag)"),
    ParamDef("WP_TURN_SPD_RAT", "-", 0.1, 1.0, 0.70, "speed in a full-rudder turn / approach speed"),
    ParamDef("WP_ACC_MARGIN_M", "m", 1.0, 100.0, 10.0, "automatic acceptance radius: closest approach + this"),
    ParamDef("MIS_END_ACT", "enum", 0, 2, MIS_END_HOLD,
             "after the last waypoint: 0 hold the last leg, 1 surface, 2 loiter", integer=True),
    ParamDef("MAX_DEPTH", "m", 1.0, 6000.0, 100.0, "deepest waypoint accepted (feasibility check)"),
    ParamDef("SPD_MAX_M_S", "m/s", 0.1, 5.0, 1.8, "highest speed command the vehicle can hold (clamp)"),
    # navigation filter (autopilot/nav, docs/navigation.md); sensor sigmas default to the `mems` class
    ParamDef("NAV_HDG_SIG_DEG", "deg", 0.001, 20.0, 0.3, "AHRS heading white noise, 1 sigma"),
    ParamDef("NAV_ATT_SIG_DEG", "deg", 0.001, 20.0, 0.2, "AHRS roll and pitch white noise, 1 sigma"),
    ParamDef("NAV_GYR_SIG_DPS", "deg/s", 0.001, 10.0, 0.1, "gyro white noise per sample, 1 sigma"),
    ParamDef("NAV_ANG_ACC_DPS2", "deg/s^2", 0.001, 100.0, 0.005, "rate filter: model error, per sqrt(Hz)"),
    ParamDef("NAV_DVL_SIG_MPS", "m/s", 0.0005, 1.0, 0.01, "DVL bottom-track noise, 1 sigma"),
    ParamDef("NAV_DVW_SIG_MPS", "m/s", 0.0005, 1.0, 0.02, "DVL water-track noise, 1 sigma"),
    ParamDef("NAV_VEL_ACC_MPS2", "m/s^2", 0.0001, 10.0, 0.0005, "velocity filter: model error, per sqrt(Hz)"),
    ParamDef("NAV_DEP_SIG_M", "m", 0.001, 5.0, 0.02, "pressure depth noise, 1 sigma"),
    ParamDef("NAV_CUR_RW_CMS", "cm/s/sqrt(s)", 0.0, 10.0, 0.05, "random walk of the current state"),
    ParamDef("NAV_GATE_FIX", "-", 1.0, 1000.0, 13.8, "chi-square gate, 2 dof (fixes, bottom track)"),
    ParamDef("NAV_GATE_1D", "-", 1.0, 1000.0, 10.8, "chi-square gate, 1 dof (depth)"),
    ParamDef("NAV_RING_LEN", "-", 2, 64, 16, "past states kept for late fixes (DVL samples)", integer=True),
    ParamDef("NAV_SENS_TOUT_S", "s", 0.1, 60.0, 1.5, "AHRS or depth silence before its health flag"),
    ParamDef("NAV_DVL_TOUT_S", "s", 0.2, 600.0, 5.0, "DVL silence before the dvl_lost flag"),
    ParamDef("NAV_FIX_TOUT_S", "s", 0.0, 7200.0, 60.0, "no accepted fix before fix_lost (0 = off)"),
    ParamDef("NAV_POS_SIG_MAX", "m", 0.1, 100.0, 20.0, "position 1 sigma beyond which diverged"),
    ParamDef("NAV_OUT_TAU_S", "s", 0.1, 60.0, 5.0, "time over which a position correction reaches guidance"),
    ParamDef("NAV_REJ_RESET", "-", 1, 1000, 5, "gate rejections in a row that restart depth or position",
             integer=True),
    # linear steering / diving models at 1.5 m/s (auv-hil design --vehicle nps_auv --u0 1.5 --json, rows of
    # A and b); 0 everywhere makes the rate and velocity filters random walks
    ParamDef("NAV_M_VV", "1/s", -10.0, 10.0, -0.2263157825, "sway model: dv/dt per v"),
    ParamDef("NAV_M_VR", "m/s/rad", -10.0, 10.0, -0.5148490733, "sway model: dv/dt per r"),
    ParamDef("NAV_M_VD", "m/s^2/rad", -10.0, 10.0, 0.0854414012, "sway model: dv/dt per rudder"),
    ParamDef("NAV_M_RV", "rad/m/s", -10.0, 10.0, -0.0458342665, "yaw model: dr/dt per v"),
    ParamDef("NAV_M_RR", "1/s", -10.0, 10.0, -0.4769139945, "yaw model: dr/dt per r"),
    ParamDef("NAV_M_RD", "1/s^2", -10.0, 10.0, -0.1049291783, "yaw model: dr/dt per rudder"),
    ParamDef("NAV_M_WT", "m/s^2/rad", -10.0, 10.0, 0.0075862267, "heave model: dw/dt per theta"),
    ParamDef("NAV_M_WW", "1/s", -10.0, 10.0, -0.3011086436, "heave model: dw/dt per w"),
    ParamDef("NAV_M_WQ", "m/s/rad", -10.0, 10.0, -0.2368350671, "heave model: dw/dt per q"),
    ParamDef("NAV_M_WD", "m/s^2/rad", -10.0, 10.0, -0.08378343, "heave model: dw/dt per stern plane"),
    ParamDef("NAV_M_QT", "1/s^2", -10.0, 10.0, -0.0655360112, "pitch model: dq/dt per theta"),
    ParamDef("NAV_M_QW", "rad/m/s", -10.0, 10.0, 0.245349016, "pitch model: dq/dt per w"),
    ParamDef("NAV_M_QQ", "1/s", -10.0, 10.0, -0.8115629824, "pitch model: dq/dt per q"),
    ParamDef("NAV_M_QD", "1/s^2", -10.0, 10.0, -0.1361040458, "pitch model: dq/dt per stern plane"),
    ParamDef("NAV_FS_MASK", "bits", 0, 31, 27, "health flags that take the failsafe (docs/navigation.md)",
             integer=True),
    ParamDef("NAV_ATT_RW_FR", "-", 0.01, 1.0, 0.6,
             "attitude filters: angle walk on the filtered rate, fraction of one gyro sample's"),
    ParamDef("NAV_DR_ERR_CMS", "cm/s", 0.0, 100.0, 0.0,
             "dead-reckoning velocity error (heading bias, DVL scale) that turns with the vehicle"),
    ParamDef("NAV_ATT_TURN_FR", "-", 0.0, 1.0, 0.01,
             "attitude filters: fraction of a manoeuvre's rate the filtered rate may miss"),
    # loiter (autopilot/loiter.py, docs/guidance.md "Loiter"): NAV_LOITER_TIME param3 overrides the radius
    ParamDef("LOIT_RAD_M", "m", -500.0, 500.0, 0.0,
             "loiter radius, + clockwise, - counter (0: 2.5 x WP_TURN_R_M, cw)"),
    ParamDef("LOIT_LA_M", "m", 1.0, 200.0, 10.0, "loiter look-ahead on the radial error"),
    # heading in strong currents (docs/guidance.md, "Line of sight"): observer fast start, closing-rate law
    ParamDef("GUID_CUR_TAU0_S", "s", 0.5, 600.0, 1.0, "current observer's first time constant (fast start)"),
    ParamDef("GUID_CR_T_S", "s", 2.0, 120.0, 9.0, "closing-rate law: time constant of the track closing"),
    ParamDef("GUID_CR_LIM_DEG", "deg", 5.0, 90.0, 45.0, "closing-rate law: closing angle beyond the crab"),
    ParamDef("GUID_CR_VMIN", "m/s", -2.0, 2.0, 0.0, "closing-rate law: least progress along the track"),
    # keyhole turns (autopilot/keyhole.py, docs/guidance.md "Turns from the vehicle's ability")
    ParamDef("WP_KH_OS_M", "m", 0.0, 1000.0, 5.0, "pass-by overshoot predicted beyond which a turn is a keyhole"),
    ParamDef("WP_KH_OUT_DEG", "deg", 0.0, 90.0, 20.0, "keyhole: heading short of the next course at hand-over"),
    ParamDef("WP_KH_LEAD_M", "m", 0.0, 100.0, 15.0, "keyhole: turn-away begins this far before the waypoint"),
    ParamDef("WP_WO_SHIFT_R", "-", 0.0, 100.0, 1.0, "largest current shift of a wheel-over point, in WP_TURN_R_M"),
    # navigation filter: DVL scale and heading bias states (docs/navigation.md), priors of the `mems` class
    ParamDef("NAV_SCL_SIG_PCT", "%", 0.01, 20.0, 1.0, "DVL scale error prior, 1 sigma"),
    ParamDef("NAV_HB_SIG_DEG", "deg", 0.01, 20.0, 1.0, "AHRS heading bias prior, 1 sigma"),
    ParamDef("NAV_SCL_RW_PCT", "%/sqrt(s)", 0.0, 1.0, 0.0, "random walk of the DVL scale state"),
    ParamDef("NAV_HB_RW_DEG", "deg/sqrt(s)", 0.0, 1.0, 0.0, "random walk of the heading bias state"),
    ParamDef("NAV_DR_TAU_S", "s", 0.2, 600.0, 5.0,
             "dead reckoning: low-pass of the measured minus the filtered water velocity"),
    # approach speed with the closing-rate law (docs/guidance.md, "Approach speed")
    ParamDef("GUID_APP_SPD", "m/s", 0.0, 5.0, 1.8, "speed far off the track (<= SPD_MAX_M_S; 0 off)"),
    ParamDef("GUID_APP_D_M", "m", 1.0, 500.0, 10.0, "approach speed from this cross-track error (half: none)"),
    # speed scheduling of the sliding-mode laws (autopilot/gain_schedule.py, docs/guidance.md "Sliding-mode laws")
    ParamDef("SMC_SCHED", "enum", 0, 2, 1, "fin commands x (u0/u)^2: 0 off, 1 commanded u, 2 measured u",
             integer=True),
    ParamDef("SMC_SCH_UMIN", "m/s", 0.1, 5.0, 0.8, "speed schedule: lowest speed it scales for"),
    ParamDef("SMC_SCH_UMAX", "m/s", 0.1, 5.0, 2.2, "speed schedule: highest speed it scales for"),
    ParamDef("SMC_SCH_LAWS", "bits", 1, 3, 2, "laws the speed schedule scales: 1 heading, 2 pitch, 3 both",
             integer=True),
    ParamDef("SPD_FF_STN2", "1/rad^2", 0.0, 10.0, 0.0, "propeller feedforward x (1 + this x stern^2): plane drag"),
    ParamDef("GUID_V_CUR_FF", "bool", 0, 1, 1, "pitch reference: path angle through the water for the current",
             integer=True),
    ParamDef("SMC_P_AUTH", "1/(m/s)^2", 0.0, 10.0, 0.0, "stern-plane authority: sin(steady pitch at full plane) / u^2"),
    ParamDef("SPD_PITCH_USE", "-", 0.0, 1.0, 0.8, "steep legs: share of SMC_P_AUTH a path may need (0 = no floor)"),
    ParamDef("DEP_PRF_T_S", "s", 0.0, 120.0, 10.0, "depth-change profile: final time constant (0 = off)"),
    # pass-by turn phase (autopilot/turn_pass_by.py, docs/guidance.md "Survey lanes")
    ParamDef("WP_PB_HOLD", "enum", 0, 1, 0, "pass-by turn: 1 full rudder onto the next crab heading, 0 the law",
             integer=True),
    ParamDef("WP_PB_OUT_DEG", "deg", 0.0, 45.0, 5.0, "pass-by turn: heading short of the crab heading at hand-over"),
    ParamDef("WP_PB_PREDICT", "enum", 0, 1, 0, "pass-by turn: 1 switch where the predicted turn ends on the line",
             integer=True),
    ParamDef("WP_PB_SPD_RAT", "-", 0.1, 1.0, 0.8, "pass-by predictor: mean speed in a turn / approach speed"),
    ParamDef("WP_PB_HOLD_M", "m", 0.0, 10000.0, 100.0, "pass-by turn: predicted, held from or onto legs this long"),
)

# The paper's law without the current observer: the PID integral must hold the whole crab angle, so it needs
# the larger gain and limit. `auv-hil run --param GUID_CUR_FF=0 --param GUID_H_KI=0.005 --param
# GUID_H_IMAX_DEG=40` flies it; docs/guidance.md compares the two.
PAPER_LAW_PARAMS = {"GUID_LAW": GUID_LAW_PAPER, "GUID_CUR_FF": 0, "GUID_H_KI": 0.005, "GUID_H_IMAX_DEG": 40.0}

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
    def default(cls) -> ParamSet:
        return cls(values=tuple(check_value(d.name, d.default) for d in PARAM_TABLE))

    def __getitem__(self, name: str):
        param_def(name)
        return self.values[_INDEX[name]]

    def get(self, name: str):
        """The value of `name` (ParamError if unknown; there is no default to hide a typo)."""
        return self[name]

    def with_value(self, name: str, value) -> ParamSet:
        """A new set with `name` = `value`, validated (ParamError naming it)."""
        checked = check_value(name, value)
        values = list(self.values)
        values[_INDEX[name]] = checked
        return ParamSet(values=tuple(values))

    def with_values(self, changes: dict) -> ParamSet:
        """A new set with several values changed; all validated before any is applied."""
        result = self
        for name, value in changes.items():
            result = result.with_value(name, value)
        return result

    def as_dict(self) -> dict:
        return {d.name: v for d, v in zip(PARAM_TABLE, self.values)}
