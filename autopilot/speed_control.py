"""Surge-speed control: PI on the speed through the water, to propeller rpm, with feedforward.

    rpm = ff * u_com * (1 + c_s * delta_s^2) + Kp (u_com - u) + Ki integral((u_com - u) dt),   saturated at +-rpm_max
ff is the steady-state propeller speed per m/s: for the default vehicle thrust equals drag when
u = 0.012 * n (n in rad/s), so ff = 1/0.012 rad/s per m/s = 795.8 rpm per m/s (a parameter).
c_s (1/rad^2, SPD_FF_STN2) adds the drag of the deflected stern plane, delta_s the frame's stern command: with
the plane's drag X = Xdsds u^2 delta^2 against a propeller whose net thrust is Cd0 u^2 ((n/n0)^2 - 1), the
balance needs n/n0 = sqrt(1 + |Xdsds|/Cd0 delta^2) ~ 1 + c_s delta^2, c_s = |Xdsds| / (2 Cd0) (1.30 for the
NPS AUV: 20 deg of plane needs 16 % more rpm). It holds the speed, and so the planes' authority, in a steep dive.
The integral is held in metres (integral of the speed error) and multiplied by Ki at the output; it is
clamped to +-integ_max (= the integral term limit / Ki); in a frame whose output saturates the update
is kept only if it shrinks the integral.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith, clamp, clamp_sym, only_shrink

INTEG_CAP_M = 16000.0


@dataclass(frozen=True)
class SpeedParams:
    ar: Arith
    kp_rpm_per_m_s: Any
    ki_rpm_per_m: Any
    ff_rpm_per_m_s: Any
    rpm_max: Any
    integ_max_m: Any
    dt_s: Any
    ff_stern2_per_rad2: Any = None   # c_s; None: no plane-drag term


@dataclass(frozen=True)
class SpeedState:
    integ_m: Any


@dataclass(frozen=True)
class SpeedInfo:
    saturated: bool
    ff_rpm: Any
    i_term_rpm: Any


def make_speed_params(ar: Arith, kp_rpm_per_m_s: float, ki_rpm_per_m: float, ff_rpm_per_m_s: float,
                      rpm_max: float, i_limit_rpm: float, dt_s: float, ff_stern2_per_rad2: float = 0.0) -> SpeedParams:
    """Build the law's constants (config time)."""
    if not (rpm_max > 0.0 and dt_s > 0.0):
        raise ValueError("speed: rpm_max and dt_s must be > 0")
    integ_max = min(i_limit_rpm / ki_rpm_per_m, INTEG_CAP_M) if ki_rpm_per_m > 0.0 else 0.0
    return SpeedParams(
        ar=ar, kp_rpm_per_m_s=ar.num(kp_rpm_per_m_s), ki_rpm_per_m=ar.num(ki_rpm_per_m),
        ff_rpm_per_m_s=ar.num(ff_rpm_per_m_s), rpm_max=ar.num(rpm_max), integ_max_m=ar.num(integ_max),
        dt_s=ar.num(dt_s), ff_stern2_per_rad2=ar.num(ff_stern2_per_rad2) if ff_stern2_per_rad2 > 0.0 else None,
    )


def initial_speed_state(p: SpeedParams) -> SpeedState:
    return SpeedState(integ_m=p.ar.zero)


def speed_step(p: SpeedParams, s: SpeedState, u_com_m_s, u_m_s, stern_rad=None):
    """Propeller command (rpm) for speed command u_com_m_s given speed u_m_s (both through the water), and the
    frame's stern-plane command stern_rad (for the plane-drag feedforward; None: none)."""
    err = u_com_m_s - u_m_s
    ff = p.ff_rpm_per_m_s * u_com_m_s
    if p.ff_stern2_per_rad2 is not None and stern_rad is not None:
        ff = ff + ff * (p.ff_stern2_per_rad2 * (stern_rad * stern_rad))
    base = ff + p.kp_rpm_per_m_s * err
    integ = clamp(s.integ_m + err * p.dt_s, -p.integ_max_m, p.integ_max_m)
    rpm, saturated = clamp_sym(base + p.ki_rpm_per_m * integ, p.rpm_max)
    # anti-windup: the command is at its limit, so the integral may only shrink
    integ = only_shrink(s.integ_m, integ, saturated)
    i_term = p.ki_rpm_per_m * integ
    return rpm, SpeedState(integ_m=integ), SpeedInfo(saturated=saturated, ff_rpm=ff, i_term_rpm=i_term)
