"""Serial bandwidth budget of the HIL link: bytes per second of the configured streams against
the line rate, per direction (a UART is full duplex: each direction has the whole baud rate).

Frame sizes come from really encoding each stream's message with pymavlink (MAVLink 2 framing:
10-byte header + payload after trailing-zero truncation + 2-byte CRC, + 13 if signed), using
content whose last payload byte is non-zero, i.e. the longest frame the stream can produce.
A byte costs 10 bits on an 8N1 line (start + 8 data + stop).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

from pymavlink.dialects.v20 import common as mavlink

from autopilot.records import ActuatorCommand
from firmware_iface.hil_contract import DEFAULT_STATE_RATE_HZ, CONTROL_PERIOD_US, HEARTBEAT_PERIOD_US
from firmware_iface.hil_messages import (
    AutopilotMode,
    actuator_controls_from_command,
    autopilot_heartbeat,
    hil_state_quaternion_from_snapshot,
    odometry_from_snapshot,
    simulator_heartbeat,
)
from firmware_iface.mav_framing import SIGNATURE_LEN

SIM_TO_AUTOPILOT = "sim->autopilot"
AUTOPILOT_TO_SIM = "autopilot->sim"
BITS_PER_BYTE_8N1 = 10
DEFAULT_LIMIT_FRACTION = 0.80
STANDARD_BAUDS = (9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600)


class BandwidthError(ValueError):
    """A stream configuration that would load a direction of the line beyond the limit."""


@dataclass(frozen=True, slots=True)
class Stream:
    """One periodic message on the link: `frame_bytes` on the wire, `rate_hz` times a second."""

    name: str
    direction: str
    frame_bytes: int
    rate_hz: float

    @property
    def bytes_per_s(self) -> float:
        return self.frame_bytes * self.rate_hz


def frame_bytes(msg: mavlink.MAVLink_message, *, signed: bool = False) -> int:
    """Length in bytes of the MAVLink 2 frame pymavlink encodes for `msg`."""
    packer = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    return len(msg.pack(packer)) + (SIGNATURE_LEN if signed else 0)


def _representative_snapshot() -> SimpleNamespace:
    """A plant snapshot with every field non-zero, so no payload byte is truncated away."""
    return SimpleNamespace(
        t_us=123_456_789_000, north_m=301.25, east_m=-12.5, depth_m=31.0, roll_rad=0.01,
        pitch_rad=-0.07, heading_rad=1.2, u_m_s=1.6, v_m_s=0.05, w_m_s=0.02, p_rad_s=0.001,
        q_rad_s=-0.002, r_rad_s=0.03, u_water_m_s=1.5, v_water_m_s=0.04, w_water_m_s=0.01,
        vn_m_s=0.9, ve_m_s=1.3, vd_m_s=0.1, rudder_rad=0.05, stern_plane_rad=-0.02, propeller_rpm=1200.0)


def hil_streams(*, state_rate_hz: float = DEFAULT_STATE_RATE_HZ, global_rate_hz: float | None = None,
                control_rate_hz: float = 1e6 / CONTROL_PERIOD_US,
                heartbeat_rate_hz: float = 1e6 / HEARTBEAT_PERIOD_US, signed: bool = False) -> tuple[Stream, ...]:
    """The HIL loop's streams. `global_rate_hz` (HIL_STATE_QUATERNION) defaults to the state rate;
    0 leaves a stream out. Lockstep sends one state sample per control frame: pass
    state_rate_hz=global_rate_hz=control_rate_hz for its budget."""
    for name, rate in (("state_rate_hz", state_rate_hz), ("control_rate_hz", control_rate_hz),
                       ("heartbeat_rate_hz", heartbeat_rate_hz),
                       ("global_rate_hz", state_rate_hz if global_rate_hz is None else global_rate_hz)):
        if not (math.isfinite(rate) and rate >= 0):
            raise ValueError(f"{name} must be finite and >= 0, got {rate!r}")
    snap = _representative_snapshot()
    command = ActuatorCommand(rudder_rad=0.1, stern_plane_rad=-0.05, propeller_rpm=1200.0)
    rows = (
        ("ODOMETRY", SIM_TO_AUTOPILOT, odometry_from_snapshot(snap, session=7), state_rate_hz),
        ("HIL_STATE_QUATERNION", SIM_TO_AUTOPILOT, hil_state_quaternion_from_snapshot(snap),
         state_rate_hz if global_rate_hz is None else global_rate_hz),
        ("HEARTBEAT (simulator)", SIM_TO_AUTOPILOT, simulator_heartbeat(lockstep=True, running=True),
         heartbeat_rate_hz),
        ("HIL_ACTUATOR_CONTROLS", AUTOPILOT_TO_SIM,
         actuator_controls_from_command(command, snap.t_us, armed=True, lockstep=True), control_rate_hz),
        ("HEARTBEAT (autopilot)", AUTOPILOT_TO_SIM, autopilot_heartbeat(AutopilotMode.MISSION, armed=True),
         heartbeat_rate_hz),
    )
    return tuple(Stream(name, direction, frame_bytes(msg, signed=signed), float(rate))
                 for name, direction, msg, rate in rows if rate > 0)


@dataclass(frozen=True, slots=True)
class DirectionLoad:
    direction: str
    bytes_per_s: float
    fraction: float          # of the line's byte rate
    streams: tuple[Stream, ...]


@dataclass(frozen=True, slots=True)
class BudgetReport:
    """The load of each direction of a line of `baud` baud, against `limit_fraction`."""

    baud: int
    line_bytes_per_s: float
    limit_fraction: float
    directions: tuple[DirectionLoad, ...]

    @property
    def worst_fraction(self) -> float:
        return max((d.fraction for d in self.directions), default=0.0)

    def to_markdown(self) -> str:
        """The budget as a Markdown table (one row per stream, one total per direction)."""
        lines = [f"Line: {self.baud} baud 8N1 = {self.line_bytes_per_s:.0f} B/s per direction; "
                 f"limit {self.limit_fraction:.0%}.", "",
                 "| direction | stream | frame (B) | rate (Hz) | B/s | share of line |",
                 "| --- | --- | ---: | ---: | ---: | ---: |"]
        for load in self.directions:
            for s in load.streams:
                lines.append(f"| {load.direction} | {s.name} | {s.frame_bytes} | {s.rate_hz:g} | "
                             f"{s.bytes_per_s:.0f} | {s.bytes_per_s / self.line_bytes_per_s:.1%} |")
            lines.append(f"| {load.direction} | **total** | | | **{load.bytes_per_s:.0f}** | "
                         f"**{load.fraction:.1%}** |")
        return "\n".join(lines)


def budget(streams: tuple[Stream, ...] | list[Stream], baud: int, *,
           limit_fraction: float = DEFAULT_LIMIT_FRACTION, bits_per_byte: int = BITS_PER_BYTE_8N1) -> BudgetReport:
    """Compute the load without judging it."""
    if not isinstance(baud, int) or baud <= 0:
        raise ValueError(f"baud must be a positive integer, got {baud!r}")
    if not 0 < limit_fraction <= 1:
        raise ValueError(f"limit_fraction must be in (0, 1], got {limit_fraction!r}")
    line = baud / bits_per_byte
    directions = []
    for direction in sorted({s.direction for s in streams}):
        members = tuple(s for s in streams if s.direction == direction)
        total = sum(s.bytes_per_s for s in members)
        directions.append(DirectionLoad(direction, total, total / line, members))
    return BudgetReport(baud, line, limit_fraction, tuple(directions))


def check_budget(streams: tuple[Stream, ...] | list[Stream], baud: int, *,
                 limit_fraction: float = DEFAULT_LIMIT_FRACTION,
                 bits_per_byte: int = BITS_PER_BYTE_8N1) -> BudgetReport:
    """The budget report if every direction is within `limit_fraction` of the line; otherwise
    BandwidthError saying which direction, how full, and what to lower (or what baud would do)."""
    report = budget(streams, baud, limit_fraction=limit_fraction, bits_per_byte=bits_per_byte)
    limit_bytes = report.line_bytes_per_s * limit_fraction
    problems = []
    for load in report.directions:
        if load.bytes_per_s <= limit_bytes:
            continue
        largest = max(load.streams, key=lambda s: s.bytes_per_s)
        others = load.bytes_per_s - largest.bytes_per_s
        fitting_rate = (limit_bytes - others) / largest.frame_bytes
        needed_baud = load.bytes_per_s * bits_per_byte / limit_fraction
        baud_hint = next((b for b in STANDARD_BAUDS if b >= needed_baud), math.ceil(needed_baud))
        if fitting_rate > 0:
            lower = f"lower the {largest.name} rate from {largest.rate_hz:g} Hz to at most {fitting_rate:.1f} Hz"
        else:
            scale = limit_bytes / load.bytes_per_s
            lower = (f"{largest.name} alone cannot make room: scale every {load.direction} stream down to "
                     f"{scale:.0%} of its rate ({largest.name} at most {largest.rate_hz * scale:.1f} Hz)")
        problems.append(
            f"{load.direction} needs {load.bytes_per_s:.0f} B/s = {load.fraction:.0%} of a {baud} baud line "
            f"({report.line_bytes_per_s:.0f} B/s at {bits_per_byte} bits/byte), over the {limit_fraction:.0%} "
            f"limit of {limit_bytes:.0f} B/s; largest stream {largest.name} ({largest.rate_hz:g} Hz x "
            f"{largest.frame_bytes} B = {largest.bytes_per_s:.0f} B/s): {lower}, or raise the baud rate "
            f"to {baud_hint} or more")
    if problems:
        raise BandwidthError("serial bandwidth budget exceeded: " + "; ".join(problems))
    return report


def lockstep_speed_limit(baud: int, *, with_global_state: bool = True, signed: bool = False,
                         limit_fraction: float = DEFAULT_LIMIT_FRACTION,
                         bits_per_byte: int = BITS_PER_BYTE_8N1) -> float:
    """The highest real-time factor a lockstep run can reach on a line of `baud` baud.

    In lockstep the streams are per control frame of SIMULATED time (one ODOMETRY, optionally one
    HIL_STATE_QUATERNION, one HIL_ACTUATOR_CONTROLS per 500 ms), so at N x real time they cost N
    times their simulated-time rate in wall-clock bytes per second. The busier direction, within
    `limit_fraction` of the line, sets the ceiling. (Heartbeats are 1 Hz of wall time: negligible.)
    """
    streams = hil_streams(state_rate_hz=1e6 / CONTROL_PERIOD_US,
                          global_rate_hz=(1e6 / CONTROL_PERIOD_US) if with_global_state else 0.0,
                          heartbeat_rate_hz=0.0, signed=signed)
    report = budget(streams, baud, limit_fraction=limit_fraction, bits_per_byte=bits_per_byte)
    busiest = max(d.bytes_per_s for d in report.directions)
    return report.line_bytes_per_s * limit_fraction / busiest
