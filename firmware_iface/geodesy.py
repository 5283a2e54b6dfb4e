"""Local NED (metres about home) <-> geodetic latitude/longitude for the HIL wire.

The contract defines the map, so that both sides agree exactly: a local equirectangular
projection on the WGS-84 ellipsoid, with the radii of curvature taken at home,
    lat = lat0 + north / M(lat0),   lon = lon0 + east / (N(lat0) * cos lat0)   (radians),
    M = a(1 - e^2) / (1 - e^2 sin^2 lat0)^1.5,   N = a / sqrt(1 - e^2 sin^2 lat0).
Over a mission of a few km it departs from a true tangent plane by centimetres, which does not
matter because the control-grade position travels in ODOMETRY as local NED.
"""
from __future__ import annotations

import math

from firmware_iface.hil_contract import Home

WGS84_A_M = 6378137.0
WGS84_E2 = 6.69437999014e-3


def radii_of_curvature_m(lat_deg: float) -> tuple[float, float]:
    """(meridian M, prime vertical N) radii of curvature of WGS-84 at `lat_deg`, in metres."""
    s = math.sin(math.radians(lat_deg))
    d = 1.0 - WGS84_E2 * s * s
    return WGS84_A_M * (1.0 - WGS84_E2) / (d * math.sqrt(d)), WGS84_A_M / math.sqrt(d)


def ned_to_geodetic(home: Home, north_m: float, east_m: float, depth_m: float) -> tuple[float, float, float]:
    """(lat_deg, lon_deg, alt_m AMSL) of a local NED point; altitude = home altitude - depth."""
    m_m, n_m = radii_of_curvature_m(home.lat_deg)
    lat_deg = home.lat_deg + math.degrees(north_m / m_m)
    lon_deg = home.lon_deg + math.degrees(east_m / (n_m * math.cos(math.radians(home.lat_deg))))
    return lat_deg, lon_deg, home.alt_m - depth_m


def geodetic_to_ned(home: Home, lat_deg: float, lon_deg: float, alt_m: float) -> tuple[float, float, float]:
    """Inverse of `ned_to_geodetic`: (north_m, east_m, depth_m)."""
    m_m, n_m = radii_of_curvature_m(home.lat_deg)
    north_m = math.radians(lat_deg - home.lat_deg) * m_m
    east_m = math.radians(lon_deg - home.lon_deg) * n_m * math.cos(math.radians(home.lat_deg))
    return north_m, east_m, home.alt_m - alt_m


def metres_per_degree(home: Home) -> tuple[float, float]:
    """(north, east) metres per degree of latitude / longitude at home."""
    m_m, n_m = radii_of_curvature_m(home.lat_deg)
    return math.radians(1.0) * m_m, math.radians(1.0) * n_m * math.cos(math.radians(home.lat_deg))
