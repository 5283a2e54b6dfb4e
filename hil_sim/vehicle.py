"""Vehicle files: load a TOML vehicle description into a validated, immutable `Vehicle`.

A vehicle file is data (hil_sim/vehicles/nps_auv.toml, remus100.toml; the schema, units, signs and the
prime-system scaling are documented in docs/vehicle-file.md). Every key is checked: an unknown or missing
key, a wrong type or a non-finite number raises `VehicleFileError` naming the key and the file; nothing
defaults silently. The 6x6 mass matrix (rigid body + added mass) and its inverse are built here, once
per load, so the plant never factorises anything per step.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np

from hil_sim.toml_file import read_toml

VEHICLE_DIR = Path(__file__).resolve().parent / "vehicles"

# The coefficient names the plant uses, per force/moment group. The NPS AUV names come first; the
# names with |.| and Xuu, Kdr are terms of the paper's Eqs. 1-6 that the NPS data does not carry.
COEFFICIENT_GROUPS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "X": ("Xpp", "Xqq", "Xrr", "Xpr", "Xudot", "Xwq", "Xvp", "Xvr", "Xqds", "Xqdb2", "Xrdr", "Xvv", "Xww",
          "Xvdr", "Xwds", "Xwdb2", "Xdsds", "Xdrdr", "Xqdsn", "Xwdsn", "Xdsdsn", "Xuu"),
    "Y": ("Ypdot", "Yrdot", "Ypq", "Yqr", "Yvdot", "Yp", "Yr", "Yvq", "Ywp", "Ywr", "Yv", "Yvw", "Ydr",
          "Yr|r|", "Yv|r|", "Yv|v|"),
    "Z": ("Zqdot", "Zpp", "Zpr", "Zrr", "Zwdot", "Zq", "Zvp", "Zvr", "Zw", "Zvv", "Zds", "Zdb2", "Zqn", "Zwn",
          "Zdsn", "Zq|q|", "Zw|q|", "Zw|w|"),
    "K": ("Kpdot", "Krdot", "Kpq", "Kqr", "Kvdot", "Kp", "Kr", "Kvq", "Kwp", "Kwr", "Kv", "Kvw", "Kdb2", "Kpn",
          "Kprop", "Kdr", "Kp|p|", "Kv|v|"),
    "M": ("Mqdot", "Mpp", "Mpr", "Mrr", "Mwdot", "Muq", "Mvp", "Mvr", "Muw", "Mvv", "Mds", "Mdb2", "Mqn", "Mwn",
          "Mdsn", "Mq|q|", "Mw|q|", "Mw|w|"),
    "N": ("Npdot", "Nrdot", "Npq", "Nqr", "Nvdot", "Np", "Nr", "Nvq", "Nwp", "Nwr", "Nv", "Nvw", "Ndr", "Nprop",
          "Nr|r|", "Nv|r|", "Nv|v|"),
})

# No physical quantity of a vehicle file comes near this; larger values only overflow the model
# (L**5 scaling, the mass matrix) into inf or NaN, so they are refused by key instead.
MAX_MAGNITUDE = 1e12

_SECTIONS = ("vehicle", "sources", "particulars", "crossflow", "propeller", "actuators", "coefficients")
_INERTIA_KEYS = ("Ix", "Iy", "Iz", "Ixy", "Iyz", "Ixz")


class VehicleFileError(ValueError):
    """A vehicle file that cannot be used; the message names the file and the offending key."""


@dataclass(frozen=True, eq=False)
class Vehicle:
    """One vehicle, SI units throughout (angles in rad). Built only by `load_vehicle`.

    `coeff` maps each nondimensional coefficient name ("Yv", "Nr", "Ydr", "Yv|v|", ...) to its value.
    `mass_matrix` is the 6x6 rigid-body + added-mass matrix (kg, kg m, kg m^2) in body axes about the
    origin CO; `mass_matrix_inv` its inverse and `mass_matrix_inv_flat` the same as 36 row-major floats.
    """

    name: str
    description: str
    source_path: str
    sources: Mapping[str, str]
    length_m: float
    rho_kg_m3: float
    g_m_s2: float
    mass_kg: float
    weight_n: float
    buoyancy_n: float
    cg_m: tuple[float, float, float]
    cb_m: tuple[float, float, float]
    inertia_kg_m2: tuple[float, float, float, float, float, float]
    coeff: Mapping[str, float]
    coeff_sources: Mapping[str, str]
    coeff_notes: Mapping[str, str]
    crossflow_cdy: float
    crossflow_cdz: float
    crossflow_height_m: float
    crossflow_width_m: float
    crossflow_strips: int
    prop_speed_per_rad_s: float
    prop_cd0: float
    prop_thrust_loading: float
    rudder_max_rad: float
    stern_max_rad: float
    bow_max_rad: float
    rpm_max: float
    actuator_tau_s: float
    mass_matrix: np.ndarray
    mass_matrix_inv: np.ndarray
    mass_matrix_inv_flat: tuple[float, ...]

    def scale(self, power: int) -> float:
        """0.5 * rho * L**power: the prime-system scale of force terms (power 2..5)."""
        return 0.5 * self.rho_kg_m3 * self.length_m ** power

    def steady_speed_m_s(self, rpm: float) -> float:
        """Surge speed through the water at which thrust equals drag for a shaft speed in rpm."""
        return self.prop_speed_per_rad_s * rpm * (2.0 * math.pi / 60.0)

    def rpm_for_speed(self, u_m_s: float) -> float:
        """Shaft speed (rpm) whose steady surge speed through the water is u_m_s."""
        return u_m_s / self.prop_speed_per_rad_s * (60.0 / (2.0 * math.pi))


def vehicle_path(name_or_path: str | Path) -> Path:
    """A bare name ("nps_auv") means hil_sim/vehicles/<name>.toml; anything else is a file path."""
    text = str(name_or_path)
    if isinstance(name_or_path, Path) or "/" in text or text.endswith(".toml"):
        return Path(name_or_path)
    return VEHICLE_DIR / f"{text}.toml"


def available_vehicles() -> list[str]:
    """Names of the vehicle files shipped in hil_sim/vehicles/."""
    return sorted(p.stem for p in VEHICLE_DIR.glob("*.toml"))


def load_vehicle(name_or_path: str | Path) -> Vehicle:
    """Read, validate and build a vehicle. Raises VehicleFileError (naming file and key) on any defect."""
    path = vehicle_path(name_or_path)
    data = read_toml(path, VehicleFileError, label=str(path), what="the vehicle file",
                     hint=f"; shipped vehicles: {', '.join(available_vehicles())}")
    return _build(_Reader(path), data)


class _Reader:
    """Typed access to the parsed TOML with error messages that name the file and the key."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, where: str, key: str | None, problem: str) -> VehicleFileError:
        place = f"[{where}]" if key is None else f"[{where}] '{key}'"
        return VehicleFileError(f"{self.path}: {place}: {problem}")

    def exact_keys(self, table: Mapping, where: str, expected: tuple[str, ...]) -> None:
        for key in table:
            if key not in expected:
                raise self.fail(where, key, f"unknown key (expected one of: {', '.join(expected)})")
        for key in expected:
            if key not in table:
                raise self.fail(where, key, "missing")

    def table(self, parent: Mapping, key: str, where: str) -> Mapping:
        value = parent[key]
        if not isinstance(value, dict):
            raise self.fail(where, key, f"must be a table, got {type(value).__name__}")
        return value

    def string(self, table: Mapping, key: str, where: str) -> str:
        value = table[key]
        if not isinstance(value, str) or not value.strip():
            raise self.fail(where, key, "must be a non-empty string")
        return value

    def number(self, table: Mapping, key: str, where: str, *, positive: bool = False,
               non_negative: bool = False) -> float:
        value = table[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(where, key, f"must be a number, got {type(value).__name__} {value!r}")
        try:
            value = float(value)
        except OverflowError:   # a TOML integer beyond any float
            raise self.fail(where, key, f"must be within +-{MAX_MAGNITUDE:g}, got an integer too large for a "
                                        "float") from None
        if not math.isfinite(value):
            raise self.fail(where, key, f"must be finite, got {value!r}")
        if abs(value) > MAX_MAGNITUDE:
            raise self.fail(where, key, f"must be within +-{MAX_MAGNITUDE:g}, got {value!r}")
        if positive and not value > 0.0:
            raise self.fail(where, key, f"must be > 0, got {value!r}")
        if non_negative and value < 0.0:
            raise self.fail(where, key, f"must be >= 0, got {value!r}")
        return value

    def vector3(self, table: Mapping, key: str, where: str) -> tuple[float, float, float]:
        value = table[key]
        if not isinstance(value, list) or len(value) != 3:
            raise self.fail(where, key, "must be a list of 3 numbers [x, y, z] in metres")
        items = {str(i): v for i, v in enumerate(value)}
        return tuple(self.number(items, str(i), f"{where}.{key}") for i in range(3))  # type: ignore[return-value]

    def source(self, table: Mapping, key: str, where: str, sources: Mapping[str, str]) -> str:
        value = self.string(table, key, where)
        if value not in sources:
            raise self.fail(where, key, f"source {value!r} is not listed in [sources] ({', '.join(sources)})")
        return value


def _build(rd: _Reader, data: Mapping) -> Vehicle:
    rd.exact_keys(data, "top level", _SECTIONS)
    head = rd.table(data, "vehicle", "top level")
    rd.exact_keys(head, "vehicle", ("name", "description"))
    name = rd.string(head, "name", "vehicle")
    description = rd.string(head, "description", "vehicle")

    src_table = rd.table(data, "sources", "top level")
    if not src_table:
        raise rd.fail("sources", None, "must list at least one source")
    sources = {key: rd.string(src_table, key, "sources") for key in src_table}

    part = rd.table(data, "particulars", "top level")
    rd.exact_keys(part, "particulars", ("source", "length_m", "rho_kg_m3", "g_m_s2", "weight_n", "buoyancy_n",
                                        "cg_m", "cb_m", "inertia_kg_m2"))
    rd.source(part, "source", "particulars", sources)
    length_m = rd.number(part, "length_m", "particulars", positive=True)
    rho = rd.number(part, "rho_kg_m3", "particulars", positive=True)
    g = rd.number(part, "g_m_s2", "particulars", positive=True)
    weight_n = rd.number(part, "weight_n", "particulars", positive=True)
    buoyancy_n = rd.number(part, "buoyancy_n", "particulars", non_negative=True)
    cg_m = rd.vector3(part, "cg_m", "particulars")
    cb_m = rd.vector3(part, "cb_m", "particulars")
    inertia_t = rd.table(part, "inertia_kg_m2", "particulars")
    rd.exact_keys(inertia_t, "particulars.inertia_kg_m2", _INERTIA_KEYS)
    inertia = tuple(rd.number(inertia_t, k, "particulars.inertia_kg_m2", positive=k in ("Ix", "Iy", "Iz"))
                    for k in _INERTIA_KEYS)

    cf = rd.table(data, "crossflow", "top level")
    rd.exact_keys(cf, "crossflow", ("source", "Cdy", "Cdz", "height_m", "width_m", "strips"))
    rd.source(cf, "source", "crossflow", sources)
    strips = cf["strips"]
    if isinstance(strips, bool) or not isinstance(strips, int) or not 3 <= strips <= 101:
        raise rd.fail("crossflow", "strips", f"must be an integer from 3 to 101, got {strips!r}")

    prop = rd.table(data, "propeller", "top level")
    rd.exact_keys(prop, "propeller", ("source", "speed_per_rad_s", "Cd0", "thrust_loading"))
    rd.source(prop, "source", "propeller", sources)

    act = rd.table(data, "actuators", "top level")
    rd.exact_keys(act, "actuators", ("source", "rudder_max_deg", "stern_max_deg", "bow_max_deg", "rpm_max", "tau_s"))
    rd.source(act, "source", "actuators", sources)
    for key in ("rudder_max_deg", "stern_max_deg", "bow_max_deg"):
        if rd.number(act, key, "actuators", positive=True) >= 90.0:
            raise rd.fail("actuators", key, "must be below 90 degrees")

    coeff, coeff_sources, coeff_notes = _coefficients(rd, rd.table(data, "coefficients", "top level"), sources)

    mass_kg = weight_n / g
    try:
        with np.errstate(over="raise", invalid="raise", divide="raise"):
            mm = mass_matrix(length_m, rho, mass_kg, cg_m, inertia, coeff)
            sym_eig = np.linalg.eigvalsh(0.5 * (mm + mm.T))
            positive_definite = bool(np.all(sym_eig > 0.0))
            inv = np.linalg.inv(mm) if positive_definite else None
    except (ArithmeticError, np.linalg.LinAlgError) as exc:
        raise rd.fail("particulars", None, f"the mass matrix (rigid body + added mass) cannot be built from "
                                           f"these values: {exc}") from None
    if not positive_definite:
        raise rd.fail("particulars", None, "the mass matrix (rigid body + added mass) is not positive definite")
    if not (np.all(np.isfinite(mm)) and np.all(np.isfinite(inv))):
        raise rd.fail("particulars", None, "the mass matrix (rigid body + added mass) or its inverse is not finite")
    mm.setflags(write=False)
    inv.setflags(write=False)

    return Vehicle(
        name=name, description=description, source_path=str(rd.path), sources=MappingProxyType(sources),
        length_m=length_m, rho_kg_m3=rho, g_m_s2=g, mass_kg=mass_kg, weight_n=weight_n, buoyancy_n=buoyancy_n,
        cg_m=cg_m, cb_m=cb_m, inertia_kg_m2=inertia,  # type: ignore[arg-type]
        coeff=MappingProxyType(coeff), coeff_sources=MappingProxyType(coeff_sources),
        coeff_notes=MappingProxyType(coeff_notes),
        crossflow_cdy=rd.number(cf, "Cdy", "crossflow", non_negative=True),
        crossflow_cdz=rd.number(cf, "Cdz", "crossflow", non_negative=True),
        crossflow_height_m=rd.number(cf, "height_m", "crossflow", positive=True),
        crossflow_width_m=rd.number(cf, "width_m", "crossflow", positive=True),
        crossflow_strips=strips,
        prop_speed_per_rad_s=rd.number(prop, "speed_per_rad_s", "propeller", positive=True),
        prop_cd0=rd.number(prop, "Cd0", "propeller", positive=True),
        prop_thrust_loading=rd.number(prop, "thrust_loading", "propeller", positive=True),
        rudder_max_rad=math.radians(rd.number(act, "rudder_max_deg", "actuators")),
        stern_max_rad=math.radians(rd.number(act, "stern_max_deg", "actuators")),
        bow_max_rad=math.radians(rd.number(act, "bow_max_deg", "actuators")),
        rpm_max=rd.number(act, "rpm_max", "actuators", positive=True),
        actuator_tau_s=rd.number(act, "tau_s", "actuators", positive=True),
        mass_matrix=mm, mass_matrix_inv=inv,
        mass_matrix_inv_flat=tuple(float(x) for x in inv.reshape(36)),
    )


def _coefficients(rd: _Reader, table: Mapping, sources: Mapping[str, str]):
    rd.exact_keys(table, "coefficients", tuple(COEFFICIENT_GROUPS))
    coeff: dict[str, float] = {}
    coeff_sources: dict[str, str] = {}
    coeff_notes: dict[str, str] = {}
    owner = {n: g for g, names in COEFFICIENT_GROUPS.items() for n in names}
    for group, names in COEFFICIENT_GROUPS.items():
        where = f"coefficients.{group}"
        entries = rd.table(table, group, "coefficients")
        for key in entries:
            if key not in names:
                hint = f"; it belongs in [coefficients.{owner[key]}]" if key in owner else ""
                raise rd.fail(where, key, f"unknown coefficient{hint} (known here: {', '.join(names)})")
        for key in names:
            if key not in entries:
                raise rd.fail(where, key, "missing coefficient (write it as 0 with a note if the data has none)")
            entry = entries[key]
            if not isinstance(entry, dict):
                raise rd.fail(where, key, "must be an inline table { value = ..., source = \"...\" }")
            inner = f"{where}.{key}"
            for sub in entry:
                if sub not in ("value", "source", "note"):
                    raise rd.fail(inner, sub, "unknown key (expected value, source, note)")
            for sub in ("value", "source"):
                if sub not in entry:
                    raise rd.fail(inner, sub, "missing")
            coeff[key] = rd.number(entry, "value", inner)
            coeff_sources[key] = rd.source(entry, "source", inner, sources)
            if "note" in entry:
                coeff_notes[key] = rd.string(entry, "note", inner)
    return coeff, coeff_sources, coeff_notes


def _skew(a) -> np.ndarray:
    x, y, z = a
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def mass_matrix(length_m: float, rho_kg_m3: float, mass_kg: float, cg_m, inertia_kg_m2,
                coeff: Mapping[str, float]) -> np.ndarray:
    """M = M_RB + M_A (6x6, SI) about the body origin; added mass from the prime 'dot' derivatives."""
    ix, iy, iz, ixy, iyz, ixz = inertia_kg_m2
    inertia = np.array([[ix, -ixy, -ixz], [-ixy, iy, -iyz], [-ixz, -iyz, iz]])
    s = _skew(cg_m)
    m_rb = np.block([[mass_kg * np.eye(3), -mass_kg * s], [mass_kg * s, inertia]])
    c = coeff
    prime = np.array([
        [c["Xudot"], 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, c["Yvdot"], 0.0, c["Ypdot"], 0.0, c["Yrdot"]],
        [0.0, 0.0, c["Zwdot"], 0.0, c["Zqdot"], 0.0],
        [0.0, c["Kvdot"], 0.0, c["Kpdot"], 0.0, c["Krdot"]],
        [0.0, 0.0, c["Mwdot"], 0.0, c["Mqdot"], 0.0],
        [0.0, c["Nvdot"], 0.0, c["Npdot"], 0.0, c["Nrdot"]],
    ])
    t = np.diag([1.0, 1.0, 1.0, length_m, length_m, length_m])
    m_a = -0.5 * rho_kg_m3 * length_m ** 3 * (t @ prime @ t)
    return m_rb + m_a
