"""Navigation health: flags from the filter's state at a frame's time, and whether they stop the mission.

    AHRS_LOST    no attitude sample for NAV_SENS_TOUT_S
    DEPTH_LOST   no depth sample for NAV_SENS_TOUT_S
    DVL_LOST     no valid DVL velocity for NAV_DVL_TOUT_S
    FIX_LOST     no accepted position fix for NAV_FIX_TOUT_S (0 = never raised)
    DIVERGED     the position's one-sigma beyond NAV_POS_SIG_MAX_M
    NOT_READY    the filter has not initialised attitude, velocity, depth and position yet

The failsafe takes the frame when `flags & NAV_FS_MASK` is not zero (NOT_READY always does): the same
neutral / stopped output as for a silent link (autopilot/firmware.py). Integer time stamps and compares only.
"""
from __future__ import annotations

from dataclasses import dataclass

from autopilot.nav.filter import NavParams, NavState
from autopilot.params import ParamSet

AHRS_LOST = 1
DVL_LOST = 2
FIX_LOST = 4
DIVERGED = 8
DEPTH_LOST = 16
NOT_READY = 32
FLAG_NAMES = {AHRS_LOST: "ahrs_lost", DVL_LOST: "dvl_lost", FIX_LOST: "fix_lost", DIVERGED: "diverged",
              DEPTH_LOST: "depth_lost", NOT_READY: "not_ready"}


@dataclass(frozen=True)
class HealthParams:
    sens_timeout_us: int
    dvl_timeout_us: int
    fix_timeout_us: int      # 0: off
    pos_var_max: object      # NAV_POS_SIG_MAX_M squared, in the filter's numbers
    fs_mask: int


def make_health_params(p: NavParams, params: ParamSet) -> HealthParams:
    return HealthParams(sens_timeout_us=round(params["NAV_SENS_TOUT_S"] * 1e6),
                        dvl_timeout_us=round(params["NAV_DVL_TOUT_S"] * 1e6),
                        fix_timeout_us=round(params["NAV_FIX_TOUT_S"] * 1e6),
                        pos_var_max=p.ar.num(params["NAV_POS_SIG_MAX"] ** 2), fs_mask=int(params["NAV_FS_MASK"]))


def health_flags(h: HealthParams, s: NavState, t_us: int) -> int:
    """The flags of the state at t_us (µs, the filter's time base)."""
    if not (s.att_ready and s.vel_ready and s.depth_ready and s.pos_ready):
        return NOT_READY
    flags = 0
    if t_us - s.t_att_us > h.sens_timeout_us:
        flags |= AHRS_LOST
    if t_us - s.t_depth_us > h.sens_timeout_us:
        flags |= DEPTH_LOST
    if t_us - s.t_dvl_us > h.dvl_timeout_us:
        flags |= DVL_LOST
    if h.fix_timeout_us > 0 and t_us - s.t_fix_us > h.fix_timeout_us:
        flags |= FIX_LOST
    if s.p_pp > h.pos_var_max:
        flags |= DIVERGED
    return flags


def stops_mission(h: HealthParams, flags: int) -> bool:
    """True when the flags call for the failsafe output."""
    return bool(flags & (h.fs_mask | NOT_READY))


def flag_names(flags: int) -> list[str]:
    return [name for bit, name in FLAG_NAMES.items() if flags & bit]
