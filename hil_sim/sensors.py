"""The vehicle's navigation sensors as the bench models them: truth, optionally with noise and quantisation.

The autopilot never sees the plant: it sees a NavInput made here from a plant snapshot. With no noise spec
this is the truth (the in-process bench and the default HIL runs); with one, seeded Gaussian noise and a
quantisation step are applied per channel group, deterministically for a seed.
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass

from autopilot.records import NavInput


@dataclass(frozen=True)
class SensorNoise:
    """One-sigma noise and quantisation steps per channel group (SI units). Zero means off."""

    heading_sigma_rad: float = 0.0
    attitude_sigma_rad: float = 0.0
    depth_sigma_m: float = 0.0
    velocity_sigma_m_s: float = 0.0
    position_sigma_m: float = 0.0
    rate_sigma_rad_s: float = 0.0
    heading_step_rad: float = 0.0
    depth_step_m: float = 0.0
    velocity_step_m_s: float = 0.0
    position_step_m: float = 0.0
    seed: int = 0

    def __post_init__(self):
        for name, value in self.__dict__.items():
            if name != "seed" and (not math.isfinite(value) or value < 0):
                raise ValueError(f"sensor noise '{name}' must be a finite non-negative number, got {value!r}")

    @property
    def is_off(self) -> bool:
        return all(v == 0 for k, v in self.__dict__.items() if k != "seed")


def _quantise(x: float, step: float) -> float:
    return x if step == 0 else round(x / step) * step


def _wrap_pi(x: float) -> float:
    return (x + math.pi) % (2.0 * math.pi) - math.pi


class NavSensors:
    """Turns plant snapshots into NavInput records (truth + optional seeded noise)."""

    def __init__(self, noise: SensorNoise | None = None):
        self._noise = noise if noise is not None and not noise.is_off else None
        self._rng = random.Random(noise.seed if noise else 0)

    def measure(self, s) -> NavInput:
        n = self._noise
        if n is None:
            return NavInput(t_us=s.t_us, north_m=s.north_m, east_m=s.east_m, depth_m=s.depth_m,
                            roll_rad=s.roll_rad, pitch_rad=s.pitch_rad, heading_rad=s.heading_rad,
                            u_m_s=s.u_water_m_s, v_m_s=s.v_water_m_s, w_m_s=s.w_water_m_s,
                            p_rad_s=s.p_rad_s, q_rad_s=s.q_rad_s, r_rad_s=s.r_rad_s)
        g = self._rng.gauss
        return NavInput(
            t_us=s.t_us,
            north_m=_quantise(s.north_m + g(0, n.position_sigma_m), n.position_step_m),
            east_m=_quantise(s.east_m + g(0, n.position_sigma_m), n.position_step_m),
            depth_m=_quantise(s.depth_m + g(0, n.depth_sigma_m), n.depth_step_m),
            roll_rad=s.roll_rad + g(0, n.attitude_sigma_rad),
            pitch_rad=s.pitch_rad + g(0, n.attitude_sigma_rad),
            heading_rad=_wrap_pi(_quantise(s.heading_rad + g(0, n.heading_sigma_rad), n.heading_step_rad)),
            u_m_s=_quantise(s.u_water_m_s + g(0, n.velocity_sigma_m_s), n.velocity_step_m_s),
            v_m_s=_quantise(s.v_water_m_s + g(0, n.velocity_sigma_m_s), n.velocity_step_m_s),
            w_m_s=_quantise(s.w_water_m_s + g(0, n.velocity_sigma_m_s), n.velocity_step_m_s),
            p_rad_s=s.p_rad_s + g(0, n.rate_sigma_rad_s),
            q_rad_s=s.q_rad_s + g(0, n.rate_sigma_rad_s),
            r_rad_s=s.r_rad_s + g(0, n.rate_sigma_rad_s),
        )
