"""The vehicle's navigation sensors modelled from the plant's truth, seeded (docs/sensors.md).

    suite = SensorSuite(spec, seed=1, seabed_depth_m=100.0)
    for snap in plant snapshots (every 10 ms step):  samples = suite.samples_at(snap)

Each stream runs on its own schedule of whole plant steps (a sample is taken when t_us is a multiple of its
period). Models, per sample unless said otherwise (N = a normal draw of the sigma given):
- AHRS: roll, pitch + N(attitude); heading + b_psi + N(heading), wrapped; rates + b_rate + N(rate), where
  b_psi and the three b_rate are drawn once per run.
- DVL: bottom track = (1 + s) * (u, v, w) over the ground + N(dvl) per axis, valid only when the altitude
  (seabed_depth_m - depth) is within dvl_range_m; water track = (1 + s) * (u, v, w) through the water
  + N(dvl_water), always valid; s (scale error) drawn once per run.
- Depth: true depth + N(depth).
- USBL: the position at the measurement time + N(usbl) per axis, delivered usbl_latency_s later with the
  measurement time stamp. GPS: the position + N(gps) per axis, only while depth <= gps_max_depth_m, and
  once at t = 0 whatever the depth (the launch fix: a vehicle leaves the surface with a GPS position).
The random draws come from one generator in a fixed order, so a seed gives the same samples every run.
"""
from __future__ import annotations

import math
import random

from autopilot.nav.samples import (
    FIX_GPS,
    FIX_USBL,
    AhrsSample,
    DepthSample,
    DvlSample,
    FixSample,
)
from hil_sim.sensor_presets import SensorSpec

DEFAULT_SEABED_DEPTH_M = 100.0
_DEG = math.pi / 180.0


def _wrap_pi(x: float) -> float:
    return (x + math.pi) % (2.0 * math.pi) - math.pi


class SensorSuite:
    """Samples of one run's sensors from plant snapshots."""

    def __init__(self, spec: SensorSpec, seed: int = 1, seabed_depth_m: float = DEFAULT_SEABED_DEPTH_M):
        if not (math.isfinite(seabed_depth_m) and seabed_depth_m > 0):
            raise ValueError(f"seabed_depth_m must be a positive number, got {seabed_depth_m!r}")
        self.spec = spec
        self.seed = int(seed)
        self.seabed_depth_m = float(seabed_depth_m)
        self._rng = random.Random(self.seed)
        g = self._rng.gauss
        # per-run constants, drawn first and in this order
        self.heading_bias_rad = g(0.0, spec.heading_bias_deg * _DEG)
        rate_bias = spec.rate_bias_deg_h * _DEG / 3600.0
        self.rate_bias_rad_s = (g(0.0, rate_bias), g(0.0, rate_bias), g(0.0, rate_bias))
        self.dvl_scale = 1.0 + g(0.0, spec.dvl_scale_sigma)
        self._ahrs_us = spec.period_us("ahrs_rate_hz")
        self._dvl_us = spec.period_us("dvl_rate_hz")
        self._depth_us = spec.period_us("depth_rate_hz")
        self._usbl_us = spec.period_us("usbl_period_s")
        self._gps_us = spec.period_us("gps_period_s")
        self._usbl_latency_us = spec.period_us("usbl_latency_s")
        self._pending_fixes: list[tuple[int, FixSample]] = []   # (release t_us, fix), release order
        self.counts = {"ahrs": 0, "dvl": 0, "dvl_bottom": 0, "depth": 0, "usbl": 0, "gps": 0}
        self.fixes_withheld = 0
        self._withhold: tuple[int, int] | None = None

    def withhold_fixes(self, start_s: float, duration_s: float) -> None:
        """Measure but do not deliver the USBL fixes measured in [start_s, start_s + duration_s) (a test of
        dead reckoning; the random draws are the same as without it)."""
        start_us = round(start_s * 1e6)
        self._withhold = (start_us, start_us + round(duration_s * 1e6))

    def samples_at(self, s) -> list:
        """The samples due at the snapshot's time, in a fixed order (AHRS, DVL, depth, fixes released)."""
        t = s.t_us
        out = []
        g = self._rng.gauss
        spec = self.spec
        if t % self._ahrs_us == 0:
            att = spec.attitude_sigma_deg * _DEG
            rate = spec.rate_sigma_deg_s * _DEG
            bp, bq, br = self.rate_bias_rad_s
            out.append(AhrsSample(
                t_us=t, roll_rad=s.roll_rad + g(0.0, att), pitch_rad=s.pitch_rad + g(0.0, att),
                heading_rad=_wrap_pi(s.heading_rad + self.heading_bias_rad + g(0.0, spec.heading_sigma_deg * _DEG)),
                p_rad_s=s.p_rad_s + bp + g(0.0, rate), q_rad_s=s.q_rad_s + bq + g(0.0, rate),
                r_rad_s=s.r_rad_s + br + g(0.0, rate)))
            self.counts["ahrs"] += 1
        if t % self._dvl_us == 0:
            k = self.dvl_scale
            sb, sw = spec.dvl_sigma_m_s, spec.dvl_water_sigma_m_s
            bt = (k * s.u_m_s + g(0.0, sb), k * s.v_m_s + g(0.0, sb), k * s.w_m_s + g(0.0, sb))
            wt = (k * s.u_water_m_s + g(0.0, sw), k * s.v_water_m_s + g(0.0, sw), k * s.w_water_m_s + g(0.0, sw))
            bottom = self.seabed_depth_m - s.depth_m <= spec.dvl_range_m
            if not bottom:
                bt = (0.0, 0.0, 0.0)
            out.append(DvlSample(t, bottom, *bt, True, *wt))
            self.counts["dvl"] += 1
            self.counts["dvl_bottom"] += int(bottom)
        if t % self._depth_us == 0:
            out.append(DepthSample(t, s.depth_m + g(0.0, spec.depth_sigma_m)))
            self.counts["depth"] += 1
        if self._usbl_us and t > 0 and t % self._usbl_us == 0:
            fix = FixSample(t, s.north_m + g(0.0, spec.usbl_sigma_m), s.east_m + g(0.0, spec.usbl_sigma_m),
                            spec.usbl_sigma_m, FIX_USBL)
            if self._withhold is not None and self._withhold[0] <= t < self._withhold[1]:
                self.fixes_withheld += 1
            else:
                self._pending_fixes.append((t + self._usbl_latency_us, fix))
        if t == 0 or (self._gps_us and t % self._gps_us == 0 and s.depth_m <= spec.gps_max_depth_m):
            out.append(FixSample(t, s.north_m + g(0.0, spec.gps_sigma_m), s.east_m + g(0.0, spec.gps_sigma_m),
                                 spec.gps_sigma_m, FIX_GPS))
            self.counts["gps"] += 1
        while self._pending_fixes and self._pending_fixes[0][0] <= t:
            out.append(self._pending_fixes.pop(0)[1])
            self.counts["usbl"] += 1
        return out
