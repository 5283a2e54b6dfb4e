"""The sliding-mode gains file the firmware loads (TOML), validated key by key.

Schema (the design tool `hil_sim.design` writes the same):

    [meta]     vehicle (str), u0_m_s (> 0), source (str)
    [heading]  x = [psi_err_rad, v_m_s, r_rad_s]:               h[3], k[3], hb_inv, eta, boundary_layer, poles?
    [pitch]    x = [theta_i_rad_s, theta_err_rad, w_m_s, q_rad_s]: h[4], k[4], hb_inv, eta, boundary_layer, poles?

    [limits]   rudder_max_deg, stern_max_deg, rpm_max (> 0; optional): the actuator full scales the design is for
    [params]   NAME = value (optional): parameter values for this vehicle, applied over the table's defaults

delta = -k.x - hb_inv * eta * f(sigma / boundary_layer), sigma = h.x; hb_inv = (h^T b)^-1.
An unknown or missing key, a wrong type or length, a non-finite number, hb_inv = 0, eta < 0 or
boundary_layer <= 0 is a GainsError naming the file and the key. Files in autopilot/gains/ are found by
name (`load_gains("paper_bian_wang")`), or by a vehicle's name when it has exactly one shipped design
(`load_gains("remus100")` is remus100_u1p5.toml); anything that looks like a path is read as a path.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from autopilot.toml_file import parse_toml, read_text

GAINS_DIR = Path(__file__).with_name("gains")

_PLANE_SIZES = {"heading": 3, "pitch": 4}
_PLANE_REQUIRED = ("h", "k", "hb_inv", "eta", "boundary_layer")
_PLANE_OPTIONAL = ("poles",)
_META_KEYS = ("vehicle", "u0_m_s", "source")


class GainsError(ValueError):
    """A gains file that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class GainsMeta:
    vehicle: str
    u0_m_s: float
    source: str


@dataclass(frozen=True)
class SmcGains:
    """One plane's sliding-mode law: sigma = h.x, delta = -k.x - hb_inv*eta*f(sigma/boundary_layer)."""

    h: tuple
    k: tuple
    hb_inv: float
    eta: float
    boundary_layer: float
    poles: tuple | None  # for the record only: floats, or complex from [re, im] pairs


@dataclass(frozen=True)
class ActuatorLimits:
    """The vehicle's actuator limits = the HIL link's full scales (degrees and rpm, as in the file)."""

    rudder_max_deg: float
    stern_max_deg: float
    rpm_max: float


# parameter -> (ActuatorLimits field, what it limits): a command limit may not exceed the full scale
LIMITED_PARAMS = {"SMC_RUD_MAX_DEG": ("rudder_max_deg", "rudder"), "SMC_STN_MAX_DEG": ("stern_max_deg", "stern plane"),
                  "SPD_RPM_MAX": ("rpm_max", "propeller")}


@dataclass(frozen=True)
class Gains:
    origin: str  # the file it came from
    meta: GainsMeta
    heading: SmcGains
    pitch: SmcGains
    limits: ActuatorLimits | None = None
    params: tuple = ()   # ((NAME, value), ...) from [params]


def check_command_limits(params, gains: Gains) -> None:
    """GainsError if a command-limit parameter exceeds the full scale in the gains file's [limits]: the wire
    would clip what the laws believe they command, and their saturation flags would be wrong."""
    if gains.limits is None:
        return
    for name, (field, what) in LIMITED_PARAMS.items():
        full = getattr(gains.limits, field)
        value = params[name]
        if value > full + 1e-9:
            unit = "rpm" if field == "rpm_max" else "deg"
            raise GainsError(f"parameter {name} = {value:g} {unit} is above the {what}'s full scale {full:g} {unit} "
                             f"({gains.origin} [limits], vehicle {gains.meta.vehicle}): lower it to {full:g} or less")


def available_gains() -> list[str]:
    """Names of the gains files shipped in autopilot/gains/."""
    return sorted(p.stem for p in GAINS_DIR.glob("*.toml"))


def load_gains(name_or_path) -> Gains:
    """Load and validate a gains file by name (autopilot/gains/NAME.toml) or by path."""
    text_arg = str(name_or_path)
    looks_like_path = (isinstance(name_or_path, Path) or "/" in text_arg or "\\" in text_arg
                       or text_arg.endswith(".toml"))
    path = Path(text_arg) if looks_like_path else GAINS_DIR / f"{text_arg}.toml"
    if not path.is_file() and not looks_like_path:
        designs = sorted(GAINS_DIR.glob(f"{text_arg}_u*.toml"))   # a vehicle's name: its one shipped design
        if len(designs) == 1:
            path = designs[0]
    if not path.is_file():
        known = ", ".join(available_gains()) or "none"
        raise GainsError(f"gains {text_arg!r}: no such file {path} (shipped gains: {known})")
    return parse_gains(read_text(path, GainsError, label=f"gains {path}", what="the file"), origin=str(path))


def parse_gains(text: str, origin: str = "<text>") -> Gains:
    """Validate gains TOML text; `origin` names it in error messages."""
    doc = parse_toml(text, GainsError, label=f"gains {origin}")
    _check_keys(origin, "", doc, required=("meta", "heading", "pitch"), optional=("limits", "params"))
    return Gains(
        origin=origin,
        meta=_parse_meta(origin, doc["meta"]),
        heading=_parse_plane(origin, "heading", doc["heading"]),
        pitch=_parse_plane(origin, "pitch", doc["pitch"]),
        limits=_parse_limits(origin, doc["limits"]) if "limits" in doc else None,
        params=_parse_params(origin, doc["params"]) if "params" in doc else (),
    )


def _parse_limits(origin: str, table) -> ActuatorLimits:
    keys = ("rudder_max_deg", "stern_max_deg", "rpm_max")
    _check_keys(origin, "limits.", table, required=keys, optional=())
    values = {}
    for key in keys:
        v = _number(origin, f"limits.{key}", table[key])
        if not v > 0.0:
            raise GainsError(f"gains {origin}: 'limits.{key}' must be > 0, got {v}")
        values[key] = v
    return ActuatorLimits(**values)


def _parse_params(origin: str, table) -> tuple:
    from autopilot.params import ParamError, check_value

    if not isinstance(table, dict):
        raise GainsError(f"gains {origin}: 'params' must be a table")
    out = []
    for name, value in table.items():
        try:
            out.append((name, check_value(name, value)))
        except ParamError as exc:
            raise GainsError(f"gains {origin}: [params] {exc}") from None
    return tuple(out)


def _check_keys(origin: str, prefix: str, table, required, optional) -> None:
    if not isinstance(table, dict):
        raise GainsError(f"gains {origin}: '{prefix.rstrip('.')}' must be a table")
    for key in table:
        if key not in required and key not in optional:
            raise GainsError(f"gains {origin}: unknown key '{prefix}{key}'")
    for key in required:
        if key not in table:
            raise GainsError(f"gains {origin}: missing key '{prefix}{key}'")


def _number(origin: str, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise GainsError(f"gains {origin}: '{key}' must be a number, got {value!r}")
    try:
        value = float(value)
    except OverflowError:   # a TOML integer beyond any float
        raise GainsError(f"gains {origin}: '{key}' must be finite, got an integer too large for a float") from None
    if not math.isfinite(value):
        raise GainsError(f"gains {origin}: '{key}' must be finite, got {value!r}")
    return value


def _vector(origin: str, key: str, value, size: int) -> tuple:
    if not isinstance(value, list) or len(value) != size:
        raise GainsError(f"gains {origin}: '{key}' must be a list of {size} numbers, got {value!r}")
    return tuple(_number(origin, f"{key}[{i}]", v) for i, v in enumerate(value))


def _string(origin: str, key: str, value) -> str:
    if not isinstance(value, str) or not value.strip():
        raise GainsError(f"gains {origin}: '{key}' must be a non-empty string")
    return value


def _parse_meta(origin: str, table) -> GainsMeta:
    _check_keys(origin, "meta.", table, required=_META_KEYS, optional=())
    u0 = _number(origin, "meta.u0_m_s", table["u0_m_s"])
    if not u0 > 0.0:
        raise GainsError(f"gains {origin}: 'meta.u0_m_s' must be > 0, got {u0}")
    return GainsMeta(
        vehicle=_string(origin, "meta.vehicle", table["vehicle"]),
        u0_m_s=u0,
        source=_string(origin, "meta.source", table["source"]),
    )


def _parse_poles(origin: str, key: str, value) -> tuple:
    if not isinstance(value, list):
        raise GainsError(f"gains {origin}: '{key}' must be a list")
    poles = []
    for i, item in enumerate(value):
        if isinstance(item, list):
            re_im = _vector(origin, f"{key}[{i}]", item, 2)
            poles.append(complex(*re_im))
        else:
            poles.append(_number(origin, f"{key}[{i}]", item))
    return tuple(poles)


def _parse_plane(origin: str, plane: str, table) -> SmcGains:
    prefix = f"{plane}."
    _check_keys(origin, prefix, table, required=_PLANE_REQUIRED, optional=_PLANE_OPTIONAL)
    size = _PLANE_SIZES[plane]
    hb_inv = _number(origin, prefix + "hb_inv", table["hb_inv"])
    eta = _number(origin, prefix + "eta", table["eta"])
    phi = _number(origin, prefix + "boundary_layer", table["boundary_layer"])
    if hb_inv == 0.0:
        raise GainsError(f"gains {origin}: '{prefix}hb_inv' must be non-zero")
    if eta < 0.0:
        raise GainsError(f"gains {origin}: '{prefix}eta' must be >= 0, got {eta}")
    if not phi > 0.0:
        raise GainsError(f"gains {origin}: '{prefix}boundary_layer' must be > 0, got {phi}")
    poles = _parse_poles(origin, prefix + "poles", table["poles"]) if "poles" in table else None
    return SmcGains(
        h=_vector(origin, prefix + "h", table["h"], size),
        k=_vector(origin, prefix + "k", table["k"], size),
        hb_inv=hb_inv, eta=eta, boundary_layer=phi, poles=poles,
    )
