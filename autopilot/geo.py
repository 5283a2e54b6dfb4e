"""Geodetic latitude/longitude <-> local NED about home: the one geodesy of both processes.

A local equirectangular map on WGS-84 with the radii of curvature M (meridian) and N (prime vertical)
taken at home, computed once when the origin is made (trig and sqrt there only):
    north = (lat - lat0) * M(lat0),   east = wrap(lon - lon0) * N(lat0) * cos(lat0)   (angles in radians),
longitude wrapped into (-180, 180] degrees, so a mission may cross the antimeridian. Altitudes are metres,
positive up; depth_m = -(alt_m - home_alt_m). Horizontal error against the exact tangent-plane conversion
(tests/autopilot/test_geo_oracle.py, pymap3d) grows with the square of the distance d from home: at 36.8 N
7e-8 * d^2 (7 cm at 1 km, 0.6 m at 3 km), and within 3e-7 * d^2 up to 70 degrees of latitude.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)


@dataclass(frozen=True)
class GeoOrigin:
    """Home: the origin of the local NED frame, with its metres-per-degree scale factors."""

    lat_deg: float
    lon_deg: float
    alt_m: float
    m_per_deg_lat: float
    m_per_deg_lon: float


def make_origin(lat_deg: float, lon_deg: float, alt_m: float = 0.0) -> GeoOrigin:
    """The tangent-plane origin at (lat_deg, lon_deg, alt_m); ValueError for an invalid position."""
    for name, value in (("lat_deg", lat_deg), ("lon_deg", lon_deg), ("alt_m", alt_m)):
        if not math.isfinite(value):
            raise ValueError(f"home {name} is not finite ({value!r})")
    if not -89.0 <= lat_deg <= 89.0:
        raise ValueError(f"home lat_deg {lat_deg} is outside [-89, 89] (flat-earth is unusable near the poles)")
    if not -180.0 <= lon_deg <= 180.0:
        raise ValueError(f"home lon_deg {lon_deg} is outside [-180, 180]")
    phi = math.radians(lat_deg)
    s = math.sin(phi)
    w = math.sqrt(1.0 - WGS84_E2 * s * s)
    r_meridian = WGS84_A_M * (1.0 - WGS84_E2) / (w * w * w)
    r_prime = WGS84_A_M / w
    per_rad = math.pi / 180.0
    return GeoOrigin(lat_deg, lon_deg, alt_m, r_meridian * per_rad, r_prime * math.cos(phi) * per_rad)


def _wrap_lon_deg(dlon: float) -> float:
    if dlon > 180.0:
        return dlon - 360.0
    if dlon <= -180.0:
        return dlon + 360.0
    return dlon


def geodetic_to_ned(origin: GeoOrigin, lat_deg: float, lon_deg: float, alt_m: float) -> tuple:
    """(north_m, east_m, depth_m) of a point, alt_m being metres above home's altitude datum."""
    north = (lat_deg - origin.lat_deg) * origin.m_per_deg_lat
    east = _wrap_lon_deg(lon_deg - origin.lon_deg) * origin.m_per_deg_lon
    return north, east, -(alt_m - origin.alt_m)


def ned_to_geodetic(origin: GeoOrigin, north_m: float, east_m: float, depth_m: float) -> tuple:
    """(lat_deg, lon_deg, alt_m) of a local NED point; the inverse of geodetic_to_ned."""
    lat = origin.lat_deg + north_m / origin.m_per_deg_lat
    lon = origin.lon_deg + east_m / origin.m_per_deg_lon
    if lon > 180.0:
        lon -= 360.0
    elif lon <= -180.0:
        lon += 360.0
    return lat, lon, origin.alt_m - depth_m
