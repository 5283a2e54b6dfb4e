"""The 6-DOF vehicle plant: state, actuators, current, fixed-step RK4 at dt (0.01 s by default).

    plant = Plant(load_vehicle("nps_auv"), current=OceanCurrent.none(), dt_s=0.01)
    plant.reset(north_m=0.0, east_m=30.0, depth_m=1.0, heading_rad=0.0, u_m_s=1.5)
    plant.command(rudder_rad, stern_plane_rad, propeller_rpm)   # held until changed
    plant.step(); s = plant.snapshot()

The model itself is in hil_sim.plant_forces (right-hand side) and hil_sim.plant_rk4 (the step); the
equations, frames and sign conventions are written up in docs/plant.md. Sign conventions (NPS AUV data):
positive rudder -> yaw moment to port (the vehicle turns left, r < 0); positive stern plane -> nose-down
pitch moment (theta decreases, the vehicle dives).

Time is an integer: t_us = step_index * dt_us, never an accumulated float.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from hil_sim.current import OceanCurrent
from hil_sim.plant_forces import build_rhs
from hil_sim.plant_rk4 import RPM_TO_RAD_S, build_stepper
from hil_sim.vehicle import Vehicle

STATE_NAMES = ("u_m_s", "v_m_s", "w_m_s", "p_rad_s", "q_rad_s", "r_rad_s", "north_m", "east_m", "depth_m",
               "roll_rad", "pitch_rad", "heading_rad", "rudder_rad", "stern_plane_rad", "bow_port_rad",
               "bow_stbd_rad", "propeller_rpm")
"""The flat state order of state_vector(), set_state_vector() and state_derivative()."""

COMMAND_NAMES = ("rudder_rad", "stern_plane_rad", "bow_port_rad", "bow_stbd_rad", "propeller_rpm")
"""The command order used by state_derivative() (the actuator order of the state), not by command()."""

CLAMP_CHANNELS = ("rudder", "stern_plane", "bow_port", "bow_stbd", "propeller")


class PlantStateError(ArithmeticError):
    """The integration produced a non-finite state (the message names the state and the step)."""


@dataclass(frozen=True, slots=True)
class PlantSnapshot:
    """The plant's true state at t_us. Body axes x fwd, y stbd, z down; NED position; ZYX Euler angles.

    u/v/w_m_s are the absolute body velocity (over ground); u/v/w_water_m_s the velocity relative to the
    water; vn/ve/vd_m_s the ground velocity in NED; current_* the current in NED; rudder_rad,
    stern_plane_rad, propeller_rpm (and the bow planes) the ACTUAL actuator positions after the lag.
    """

    t_us: int
    north_m: float
    east_m: float
    depth_m: float
    roll_rad: float
    pitch_rad: float
    heading_rad: float
    u_m_s: float
    v_m_s: float
    w_m_s: float
    p_rad_s: float
    q_rad_s: float
    r_rad_s: float
    u_water_m_s: float
    v_water_m_s: float
    w_water_m_s: float
    vn_m_s: float
    ve_m_s: float
    vd_m_s: float
    current_vn_m_s: float
    current_ve_m_s: float
    current_vd_m_s: float
    rudder_rad: float
    stern_plane_rad: float
    propeller_rpm: float
    bow_port_rad: float
    bow_stbd_rad: float


def _real(name: str, value) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a number, got {value!r}") from exc
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return x


def _wrap_pi(angle_rad: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    a = math.remainder(angle_rad, 2.0 * math.pi)
    return math.pi if a == -math.pi else a


def _rotation(phi: float, theta: float, psi: float):
    """Body -> NED rotation (ZYX Euler) as a row-major 9-tuple."""
    sphi, cphi = math.sin(phi), math.cos(phi)
    sth, cth = math.sin(theta), math.cos(theta)
    spsi, cpsi = math.sin(psi), math.cos(psi)
    return (cpsi * cth, cpsi * sth * sphi - spsi * cphi, cpsi * sth * cphi + spsi * sphi,
            spsi * cth, spsi * sth * sphi + cpsi * cphi, spsi * sth * cphi - cpsi * sphi,
            -sth, cth * sphi, cth * cphi)


class Plant:
    """The vehicle plant. Not thread-safe; one owner steps it."""

    def __init__(self, vehicle: Vehicle, current: OceanCurrent | None = None, dt_s: float = 0.01) -> None:
        if not isinstance(vehicle, Vehicle):
            raise ValueError(f"vehicle must be a hil_sim.vehicle.Vehicle, got {type(vehicle).__name__}")
        dt = _real("dt_s", dt_s)
        dt_us = round(dt * 1e6)
        if dt <= 0.0 or dt_us < 1 or abs(dt * 1e6 - dt_us) > 1e-6 * max(1.0, dt_us):
            raise ValueError(f"dt_s must be a positive whole number of microseconds, got {dt_s!r}")
        if dt > 0.5 * vehicle.actuator_tau_s:
            raise ValueError(f"dt_s {dt} is too long for the actuator lag of {vehicle.actuator_tau_s} s")
        current = OceanCurrent.none() if current is None else current
        if not isinstance(current, OceanCurrent):
            raise ValueError(f"current must be an OceanCurrent or None, got {type(current).__name__}")
        if not current.is_constant and abs(current.dt_s - dt) > 1e-12:
            raise ValueError(f"the current's variation counts steps of {current.dt_s} s but the plant steps "
                             f"{dt} s; build the OceanCurrent with dt_s={dt}")
        self.vehicle = vehicle
        self.current = current
        self.dt_s = dt
        self.dt_us = dt_us
        self._limits = (vehicle.rudder_max_rad, vehicle.stern_max_rad, vehicle.bow_max_rad, vehicle.bow_max_rad,
                        vehicle.rpm_max)
        self._inv_tau = 1.0 / vehicle.actuator_tau_s
        self._rhs = build_rhs(vehicle)
        self._step = build_stepper(self._rhs, dt, vehicle.actuator_tau_s, self._limits)
        self._const_current = current.is_constant
        self._c_now = current.velocity_ned(0)
        self._clamps = dict.fromkeys(CLAMP_CHANNELS, 0)
        self._x: list[float] = [0.0] * 17
        self._cmd: list[float] = [0.0] * 5
        self._k = 0
        self.reset()

    # ------------------------------------------------------------------ set-up and commands
    def reset(self, north_m: float = 0.0, east_m: float = 0.0, depth_m: float = 0.0, heading_rad: float = 0.0,
              u_m_s: float = 0.0, roll_rad: float = 0.0, pitch_rad: float = 0.0, rpm: float | None = None,
              water_relative: bool = True) -> None:
        """Start again at step 0 with all rates zero and the planes and rudder at 0.

        u_m_s is the surge speed through the water (water_relative=True: the vehicle starts in steady
        straight motion relative to the water, carried by the current) or over ground (False: body velocity
        (u_m_s, 0, 0) absolute). rpm=None sets the shaft to the rpm whose steady speed is u_m_s; either way
        the propeller starts at that rpm with the same command held (clamped and counted if out of range).
        Clamp counts start again from zero.
        """
        vals = {k: _real(k, val) for k, val in (("north_m", north_m), ("east_m", east_m), ("depth_m", depth_m),
                                              ("heading_rad", heading_rad), ("u_m_s", u_m_s),
                                              ("roll_rad", roll_rad), ("pitch_rad", pitch_rad))}
        if abs(vals["pitch_rad"]) >= math.radians(85.0):
            raise ValueError(f"pitch_rad {pitch_rad!r}: the Euler kinematics are singular near +-90 deg")
        rpm_v = self.vehicle.rpm_for_speed(vals["u_m_s"]) if rpm is None else _real("rpm", rpm)
        self._k = 0
        self._clamps = dict.fromkeys(CLAMP_CHANNELS, 0)
        self._c_now = self.current.velocity_ned(0)
        phi, th, psi = vals["roll_rad"], vals["pitch_rad"], _wrap_pi(vals["heading_rad"])
        u, v, w = vals["u_m_s"], 0.0, 0.0
        if water_relative:
            R = _rotation(phi, th, psi)
            cn, ce, cd = self._c_now
            u += R[0] * cn + R[3] * ce + R[6] * cd
            v += R[1] * cn + R[4] * ce + R[7] * cd
            w += R[2] * cn + R[5] * ce + R[8] * cd
        self.command(0.0, 0.0, rpm_v)
        self._x = [u, v, w, 0.0, 0.0, 0.0, vals["north_m"], vals["east_m"], vals["depth_m"], phi, th, psi,
                   0.0, 0.0, 0.0, 0.0, self._cmd[4]]

    def command(self, rudder_rad: float, stern_plane_rad: float, propeller_rpm: float,
                bow_port_rad: float = 0.0, bow_stbd_rad: float = 0.0) -> None:
        """Set the actuator commands (rad, rad, rpm, rad, rad), held until the next call.

        Non-finite or non-numeric values raise ValueError naming the channel (and change nothing); values
        beyond the vehicle's limits are clamped and counted in clamp_counts.
        """
        raw = (_real("rudder_rad", rudder_rad), _real("stern_plane_rad", stern_plane_rad),
               _real("bow_port_rad", bow_port_rad), _real("bow_stbd_rad", bow_stbd_rad),
               _real("propeller_rpm", propeller_rpm))
        cmd = [0.0] * 5
        for i, (value, lim, channel) in enumerate(zip(raw, self._limits, CLAMP_CHANNELS)):
            if value > lim:
                value = lim
                self._clamps[channel] += 1
            elif value < -lim:
                value = -lim
                self._clamps[channel] += 1
            cmd[i] = value
        self._cmd = cmd

    # ------------------------------------------------------------------ stepping
    def step(self) -> None:
        """Advance one RK4 step of dt_s. Raises PlantStateError if the state stops being finite."""
        k = self._k
        c0 = self._c_now
        c1 = c0 if self._const_current else self.current.velocity_ned(k + 1)
        x = self._step(self._x, self._cmd, c0, c1)
        total = sum(x)
        if total - total != 0.0:
            self._raise_non_finite(x, k)
        self._x = x
        self._c_now = c1
        self._k = k + 1

    def _raise_non_finite(self, x, k) -> None:
        bad = [n for n, v in zip(STATE_NAMES, x) if not math.isfinite(v)]
        raise PlantStateError(f"plant state became non-finite at step {k + 1} ({', '.join(bad)}); "
                              f"state before the step: {dict(zip(STATE_NAMES, self._x))}")

    @property
    def step_index(self) -> int:
        """Steps taken since reset()."""
        return self._k

    @property
    def t_us(self) -> int:
        """Simulated time in integer microseconds: step_index * dt_us."""
        return self._k * self.dt_us

    @property
    def clamp_counts(self) -> dict[str, int]:
        """How many commands were clamped per channel since reset() (a copy)."""
        return dict(self._clamps)

    @property
    def commands(self) -> dict[str, float]:
        """The held (clamped) commands by name (COMMAND_NAMES)."""
        return dict(zip(COMMAND_NAMES, self._cmd))

    # ------------------------------------------------------------------ state access
    def snapshot(self) -> PlantSnapshot:
        """The true state now, with derived water-relative and ground velocities (see PlantSnapshot)."""
        u, v, w, p, q, r, xn, xe, xd, phi, th, psi, d_r, d_s, d_bp, d_bs, rpm = self._x
        R = _rotation(phi, th, psi)
        cn, ce, cd = self._c_now
        return PlantSnapshot(
            t_us=self.t_us, north_m=xn, east_m=xe, depth_m=xd, roll_rad=phi, pitch_rad=th,
            heading_rad=_wrap_pi(psi), u_m_s=u, v_m_s=v, w_m_s=w, p_rad_s=p, q_rad_s=q, r_rad_s=r,
            u_water_m_s=u - (R[0] * cn + R[3] * ce + R[6] * cd),
            v_water_m_s=v - (R[1] * cn + R[4] * ce + R[7] * cd),
            w_water_m_s=w - (R[2] * cn + R[5] * ce + R[8] * cd),
            vn_m_s=R[0] * u + R[1] * v + R[2] * w, ve_m_s=R[3] * u + R[4] * v + R[5] * w,
            vd_m_s=R[6] * u + R[7] * v + R[8] * w,
            current_vn_m_s=cn, current_ve_m_s=ce, current_vd_m_s=cd,
            rudder_rad=d_r, stern_plane_rad=d_s, propeller_rpm=rpm, bow_port_rad=d_bp, bow_stbd_rad=d_bs)

    def state_vector(self) -> list[float]:
        """A copy of the flat state, in STATE_NAMES order (rpm for the propeller, not rad/s)."""
        return list(self._x)

    def set_state_vector(self, x: Sequence[float]) -> None:
        """Replace the flat state (STATE_NAMES order); step_index and commands are kept.

        Raises ValueError for a wrong length, a non-finite value or an actuator position beyond its limit.
        """
        vals = self._checked_state(x)
        for i, lim in zip(range(12, 17), self._limits):
            if abs(vals[i]) > lim * (1.0 + 1e-12):
                raise ValueError(f"{STATE_NAMES[i]} = {vals[i]!r} is beyond the actuator limit {lim!r}")
        if abs(vals[10]) >= math.radians(85.0):
            raise ValueError(f"pitch_rad {vals[10]!r}: the Euler kinematics are singular near +-90 deg")
        self._x = vals

    def state_derivative(self, x: Sequence[float], commands: Sequence[float] | Mapping[str, float]) -> list[float]:
        """d(state)/dt at state x (STATE_NAMES order) with commands held, for numerical linearisation.

        commands: five values in COMMAND_NAMES order (rudder, stern plane, bow port, bow stbd in rad;
        propeller in rpm), or a mapping with exactly those names. As in the source model, actuator positions
        in x are saturated before use and commands are clamped to the limits (not counted). The current is
        the one at the plant's present step. The plant's own state is not changed.
        """
        vals = self._checked_state(x)
        if isinstance(commands, Mapping):
            if set(commands) != set(COMMAND_NAMES):
                raise ValueError(f"commands must have exactly the keys {COMMAND_NAMES}, got {sorted(commands)}")
            cmd = [_real(n, commands[n]) for n in COMMAND_NAMES]
        else:
            cmd = list(commands)
            if len(cmd) != 5:
                raise ValueError(f"commands must have 5 values {COMMAND_NAMES}, got {len(cmd)}")
            cmd = [_real(n, c) for n, c in zip(COMMAND_NAMES, cmd)]
        act = vals[12:17]
        for i, lim in enumerate(self._limits):
            act[i] = min(lim, max(-lim, act[i]))
            cmd[i] = min(lim, max(-lim, cmd[i]))
        u, v, w, p, q, r, _, _, _, phi, th, psi = vals[:12]
        c0 = self._c_now
        if self._const_current:
            a = (0.0, 0.0, 0.0)
        else:
            c1 = self.current.velocity_ned(self._k + 1)
            a = tuple((b - e) / self.dt_s for b, e in zip(c1, c0))
        rates = self._rhs(u, v, w, p, q, r, phi, th, psi, act[0], act[1], act[2], act[3], act[4] * RPM_TO_RAD_S,
                          c0[0], c0[1], c0[2], a[0], a[1], a[2])
        inv_tau = self._inv_tau
        return list(rates) + [(c - d) * inv_tau for c, d in zip(cmd, act)]

    @staticmethod
    def _checked_state(x: Sequence[float]) -> list[float]:
        vals = list(x)
        if len(vals) != len(STATE_NAMES):
            raise ValueError(f"state must have {len(STATE_NAMES)} values {STATE_NAMES}, got {len(vals)}")
        return [_real(n, val) for n, val in zip(STATE_NAMES, vals)]
