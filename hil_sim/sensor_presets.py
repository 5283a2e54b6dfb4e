"""Sensor suites as data: the `survey` and `mems` presets, each figure with its public source, and files.

A SensorSpec is one vehicle's sensor suite, one-sigma figures in the units its field names say (degrees at
this edge; hil_sim.sensor_models converts to SI). `ideal` is no spec at all: the simulator sends today's
navigation solution (the truth) and the firmware's filter is bypassed. The sources of every figure are in
docs/sensors.md (table "Presets and their sources"); the short tag after each number below points there.

A file (`--sensors FILE.toml`) holds the same keys at the top level; every key is required, unknown keys
are refused.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path

from hil_sim.toml_file import read_toml

PLANT_STEP_US = 10_000


class SensorSpecError(ValueError):
    """A sensor suite that cannot be used; the message names the key or the preset."""


@dataclass(frozen=True)
class SensorSpec:
    """One-sigma errors, rates and limits of a sensor suite (per-run biases and scale errors are drawn
    once per run from a normal distribution with the sigma given)."""

    name: str
    ahrs_rate_hz: float
    heading_sigma_deg: float
    heading_bias_deg: float
    attitude_sigma_deg: float
    rate_sigma_deg_s: float
    rate_bias_deg_h: float
    dvl_rate_hz: float
    dvl_sigma_m_s: float
    dvl_water_sigma_m_s: float
    dvl_scale_sigma: float
    dvl_range_m: float
    depth_rate_hz: float
    depth_sigma_m: float
    usbl_period_s: float
    usbl_sigma_m: float
    usbl_latency_s: float
    gps_period_s: float
    gps_sigma_m: float
    gps_max_depth_m: float

    def __post_init__(self):
        for f in fields(self):
            if f.name == "name":
                continue
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value < 0:
                raise SensorSpecError(f"sensor suite {self.name!r}: '{f.name}' must be a finite number >= 0, "
                                      f"got {value!r}")
        for key in ("ahrs_rate_hz", "dvl_rate_hz", "depth_rate_hz"):
            rate = getattr(self, key)
            if rate <= 0 or _period_us(1.0 / rate) is None:
                raise SensorSpecError(f"sensor suite {self.name!r}: '{key}' {rate!r} must be > 0 with a period "
                                      f"that is a whole number of 10 ms plant steps")
        for key in ("usbl_period_s", "gps_period_s", "usbl_latency_s"):
            value = getattr(self, key)
            if value > 0 and _period_us(value) is None:
                raise SensorSpecError(f"sensor suite {self.name!r}: '{key}' {value!r} must be a whole number of "
                                      f"10 ms plant steps (0 = none)")

    def period_us(self, key: str) -> int:
        """The schedule of one stream in µs (0 = the stream is off)."""
        value = getattr(self, key)
        if key.endswith("_hz"):
            return _period_us(1.0 / value) or 0
        return _period_us(value) or 0 if value > 0 else 0


def _period_us(seconds: float) -> int | None:
    us = round(seconds * 1e6)
    if us <= 0 or abs(us - seconds * 1e6) > 1.0 or us % PLANT_STEP_US:
        return None
    return us


# survey: FOG INS + DVL class (the preset; sources in docs/sensors.md).
SURVEY = SensorSpec(
    name="survey",
    ahrs_rate_hz=20.0,             # AHRS >= 20 Hz (issue)
    heading_sigma_deg=0.02,        # FOG INS class [PHINS]
    heading_bias_deg=0.02,         # [PHINS]
    attitude_sigma_deg=0.01,       # roll/pitch 0.01 deg [PHINS]
    rate_sigma_deg_s=0.01,         # FOG rate noise class (issue)
    rate_bias_deg_h=0.01,          # FOG bias class (issue: navigation grade)
    dvl_rate_hz=5.0,               # DVL ping 1-8 Hz [DVL1000]
    dvl_sigma_m_s=0.003,           # +-0.2 % +-0.1 cm/s [Workhorse]
    dvl_water_sigma_m_s=0.006,     # water track: twice the bottom-track noise (model assumption)
    dvl_scale_sigma=0.002,         # 0.2 % [Workhorse]
    dvl_range_m=75.0,              # bottom lock to ~75 m [DVL1000]
    depth_rate_hz=10.0,
    depth_sigma_m=0.01,            # 0.01 % FS of a 100 m sensor [Digiquartz]
    usbl_period_s=2.0,             # survey USBL fix every 2 s (issue)
    usbl_sigma_m=0.5,              # ~0.2 % of slant range at 250 m [HiPAP]
    usbl_latency_s=0.3,            # acoustic travel + processing (issue)
    gps_period_s=1.0,
    gps_sigma_m=1.5,               # 2.0 m CEP with SBAS ~ 1.7 m per axis [GNSS]
    gps_max_depth_m=0.5,           # GPS only within 0.5 m of the surface (issue)
)

# mems: small-AUV class (MEMS AHRS, small DVL, small USBL).
MEMS = SensorSpec(
    name="mems",
    ahrs_rate_hz=20.0,
    heading_sigma_deg=0.3,         # heading 1 deg RMS [MTi-300]: 0.3 white + 1 bias
    heading_bias_deg=1.0,          # [MTi-300], [NAV440]
    attitude_sigma_deg=0.2,        # roll/pitch 0.2 deg RMS [MTi-300]
    rate_sigma_deg_s=0.1,          # 0.01 deg/s/sqrt(Hz) x sqrt(10 Hz) ~ 0.03, with margin (issue: 0.1) [MTi-300]
    rate_bias_deg_h=10.0,          # bias stability 10 deg/h [MTi-300], [MTi-1]
    dvl_rate_hz=5.0,               # 2-15 Hz by altitude [A50]
    dvl_sigma_m_s=0.01,            # small DVL (issue) [A50]
    dvl_water_sigma_m_s=0.02,      # water track: twice the bottom-track noise (model assumption)
    dvl_scale_sigma=0.01,          # long-term +-1.01 % [A50]
    dvl_range_m=50.0,              # altitude 0.05-50 m [A50]
    depth_rate_hz=10.0,
    depth_sigma_m=0.02,            # 2 mm resolution; 0.02 m with temperature and wave effects (issue) [MS5837]
    usbl_period_s=5.0,             # small USBL update (issue)
    usbl_sigma_m=2.0,              # ~1.8 m at 100 m [UGPS G2]
    usbl_latency_s=1.0,            # (issue)
    gps_period_s=1.0,              # 1 Hz (issue)
    gps_sigma_m=2.1,               # 2.5 m CEP autonomous ~ 2.1 m per axis [GNSS]
    gps_max_depth_m=0.5,
)

PRESETS = {"survey": SURVEY, "mems": MEMS}
PRESET_NAMES = ("ideal", *PRESETS)


def load_sensor_spec(name_or_path: str) -> SensorSpec | None:
    """A preset by name (None for `ideal`: the navigation-solution path) or a TOML file of SensorSpec keys."""
    if name_or_path == "ideal":
        return None
    if name_or_path in PRESETS:
        return PRESETS[name_or_path]
    path = Path(name_or_path)
    if path.suffix != ".toml":
        raise SensorSpecError(f"--sensors {name_or_path!r}: not a preset ({', '.join(PRESET_NAMES)}) "
                              f"nor a .toml file")
    data = read_toml(path, SensorSpecError, label=f"sensor file {path}", what="it")
    names = [f.name for f in fields(SensorSpec) if f.name != "name"]
    for key in data:
        if key not in names:
            raise SensorSpecError(f"sensor file {path}: unknown key '{key}'")
    for key in names:
        if key not in data:
            raise SensorSpecError(f"sensor file {path}: missing key '{key}'")
    return SensorSpec(name=path.stem, **data)


def nav_param_overrides(spec: SensorSpec | None) -> tuple[tuple[str, float], ...]:
    """The firmware's NAV_* sensor parameters for a suite (its datasheet sigmas, not this run's draws);
    () for `ideal`, where the filter does not run."""
    if spec is None:
        return ()
    return (("NAV_HDG_SIG_DEG", spec.heading_sigma_deg), ("NAV_ATT_SIG_DEG", spec.attitude_sigma_deg),
            ("NAV_GYR_SIG_DPS", spec.rate_sigma_deg_s), ("NAV_DVL_SIG_MPS", spec.dvl_sigma_m_s),
            ("NAV_DVW_SIG_MPS", spec.dvl_water_sigma_m_s), ("NAV_DEP_SIG_M", spec.depth_sigma_m),
            # the priors of the filter's heading bias and DVL scale states (parameter floor 0.01)
            ("NAV_HB_SIG_DEG", max(spec.heading_bias_deg, 0.01)),
            ("NAV_SCL_SIG_PCT", max(100.0 * spec.dvl_scale_sigma, 0.01)))
