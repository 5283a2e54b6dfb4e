"""Euler angles <-> unit quaternion for the HIL wire (MAVLink order w, x, y, z).

Convention: aerospace ZYX (heading, then pitch, then roll); the quaternion rotates body FRD
vectors into NED, which is what MAVLink attitude quaternions mean. Edge code, run once per
message, so plain math is fine here.
"""
from __future__ import annotations

import math


def quaternion_from_euler(roll_rad: float, pitch_rad: float, heading_rad: float) -> tuple[float, float, float, float]:
    """(w, x, y, z) of the body-to-NED rotation for the given roll, pitch, heading (rad).
    A non-finite angle gives an all-NaN quaternion, which every receiver refuses."""
    if not (math.isfinite(roll_rad) and math.isfinite(pitch_rad) and math.isfinite(heading_rad)):
        return (math.nan, math.nan, math.nan, math.nan)
    cr, sr = math.cos(0.5 * roll_rad), math.sin(0.5 * roll_rad)
    cp, sp = math.cos(0.5 * pitch_rad), math.sin(0.5 * pitch_rad)
    cy, sy = math.cos(0.5 * heading_rad), math.sin(0.5 * heading_rad)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def euler_from_quaternion(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """(roll, pitch, heading) in rad of a quaternion (normalised here). Heading in (-pi, pi],
    pitch in [-pi/2, pi/2]. The caller checks the norm before trusting the sample."""
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    sin_pitch = max(-1.0, min(1.0, 2.0 * (w * y - z * x)))
    pitch = math.asin(sin_pitch)
    heading = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, heading


def gravity_specific_force_body(roll_rad: float, pitch_rad: float,
                                g_m_s2: float = 9.80665) -> tuple[float, float, float]:
    """What a resting accelerometer reads in body FRD (m/s^2): the reaction to gravity only.
    NaN components for non-finite angles."""
    if not (math.isfinite(roll_rad) and math.isfinite(pitch_rad)):
        return (math.nan, math.nan, math.nan)
    return (
        g_m_s2 * math.sin(pitch_rad),
        -g_m_s2 * math.sin(roll_rad) * math.cos(pitch_rad),
        -g_m_s2 * math.cos(roll_rad) * math.cos(pitch_rad),
    )
