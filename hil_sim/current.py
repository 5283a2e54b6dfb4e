"""Ocean current: uniform in space, constant or slowly varying in time, given in the NED frame.

The horizontal current has a speed and a direction it flows TOWARD (0 = north, pi/2 = east); an optional
vertical component is positive down. The optional slow variation is a first-order Gauss-Markov process on
the speed and on the direction, sampled at knots (every `knot_interval_s`) and interpolated linearly in
between, so the current is continuous and `velocity_ned(step_index)` is a pure function of the step index:
the same index always gives the same value, whatever order the indices are asked in.
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass, field

KNOT_M_S = 1852.0 / 3600.0


def _finite(name: str, value: float) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a number, got {value!r}") from exc
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return x


@dataclass(frozen=True)
class CurrentVariation:
    """Seeded first-order Gauss-Markov variation of the current speed and direction.

    speed_sigma_m_s and direction_sigma_rad are the stationary standard deviations; time_constant_s the
    correlation time; the process starts at zero offset (the nominal current) at step 0.
    """

    speed_sigma_m_s: float
    direction_sigma_rad: float
    time_constant_s: float
    seed: int
    knot_interval_s: float = 1.0

    def __post_init__(self) -> None:
        for name in ("speed_sigma_m_s", "direction_sigma_rad", "time_constant_s", "knot_interval_s"):
            x = _finite(name, getattr(self, name))
            strict = name in ("time_constant_s", "knot_interval_s")
            if x < 0.0 or (strict and x == 0.0):
                raise ValueError(f"{name} must be {'> 0' if strict else '>= 0'}, got {x!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int):
            raise ValueError(f"seed must be an integer, got {self.seed!r}")


@dataclass(frozen=True, eq=False)
class OceanCurrent:
    """Uniform ocean current. speed_m_s >= 0 toward toward_rad (NED), vertical_m_s positive down.

    dt_s is the step length that `velocity_ned(step_index)` counts in (the plant's step); it only matters
    when there is a variation.
    """

    speed_m_s: float
    toward_rad: float
    vertical_m_s: float = 0.0
    variation: CurrentVariation | None = None
    dt_s: float = 0.01
    _knots: list = field(default_factory=list, init=False, repr=False)
    _rng: list = field(default_factory=list, init=False, repr=False)

    def __post_init__(self) -> None:
        speed = _finite("speed_m_s", self.speed_m_s)
        if speed < 0.0:
            raise ValueError(f"speed_m_s must be >= 0 (give the direction in toward_rad), got {speed!r}")
        _finite("toward_rad", self.toward_rad)
        _finite("vertical_m_s", self.vertical_m_s)
        dt = _finite("dt_s", self.dt_s)
        if dt <= 0.0:
            raise ValueError(f"dt_s must be > 0, got {dt!r}")
        if self.variation is not None:
            if not isinstance(self.variation, CurrentVariation):
                raise ValueError(f"variation must be a CurrentVariation or None, got {self.variation!r}")
            steps = self.variation.knot_interval_s / dt
            if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
                raise ValueError(f"knot_interval_s {self.variation.knot_interval_s} must be a whole number of "
                                 f"steps of {dt} s")
            self._rng.append(random.Random(self.variation.seed))
            self._knots.append((0.0, 0.0))

    @classmethod
    def none(cls) -> OceanCurrent:
        """No current at all."""
        return cls(speed_m_s=0.0, toward_rad=0.0)

    @classmethod
    def from_knots_degrees(cls, speed_kn: float, toward_deg: float, vertical_m_s: float = 0.0,
                           variation: CurrentVariation | None = None, dt_s: float = 0.01) -> OceanCurrent:
        """The command-line units: speed in knots, direction toward in degrees (0 = north, 90 = east)."""
        return cls(speed_m_s=_finite("speed_kn", speed_kn) * KNOT_M_S,
                   toward_rad=math.radians(_finite("toward_deg", toward_deg)),
                   vertical_m_s=vertical_m_s, variation=variation, dt_s=dt_s)

    @property
    def is_constant(self) -> bool:
        """True when the current never changes with time (no variation, or a variation of zero size)."""
        v = self.variation
        return v is None or (v.speed_sigma_m_s == 0.0 and v.direction_sigma_rad == 0.0)

    def velocity_ned(self, step_index: int) -> tuple[float, float, float]:
        """Current velocity (north, east, down) in m/s at the start of step `step_index` (>= 0)."""
        if isinstance(step_index, bool) or not isinstance(step_index, int) or step_index < 0:
            raise ValueError(f"step_index must be an integer >= 0, got {step_index!r}")
        speed = self.speed_m_s
        toward = self.toward_rad
        if not self.is_constant:
            d_speed, d_dir = self._offsets(step_index)
            speed = max(0.0, speed + d_speed)
            toward = toward + d_dir
        return (speed * math.cos(toward), speed * math.sin(toward), self.vertical_m_s)

    def _offsets(self, step_index: int) -> tuple[float, float]:
        var = self.variation
        steps_per_knot = round(var.knot_interval_s / self.dt_s)
        j, rem = divmod(step_index, steps_per_knot)
        knots = self._knots
        if j + 1 >= len(knots):
            self._extend(j + 2)
        s0, d0 = knots[j]
        if rem == 0:
            return s0, d0
        s1, d1 = knots[j + 1]
        f = rem / steps_per_knot
        return s0 + (s1 - s0) * f, d0 + (d1 - d0) * f

    def _extend(self, count: int) -> None:
        var = self.variation
        rng = self._rng[0]
        knots = self._knots
        phi = math.exp(-var.knot_interval_s / var.time_constant_s)
        drive = math.sqrt(1.0 - phi * phi)
        while len(knots) < count:
            s, d = knots[-1]
            # Exact discretisation of the Gauss-Markov process: stationary sigma whatever the knot interval.
            s = phi * s + var.speed_sigma_m_s * drive * rng.gauss(0.0, 1.0)
            d = phi * d + var.direction_sigma_rad * drive * rng.gauss(0.0, 1.0)
            knots.append((s, d))
