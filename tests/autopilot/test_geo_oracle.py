"""autopilot.geo against independent oracles: the published WGS-84 series for the length of a degree, and
pymap3d's exact geodetic <-> tangent-plane NED conversion (a test-only dependency)."""
import math

import pymap3d
import pytest

from autopilot.geo import geodetic_to_ned, make_origin, ned_to_geodetic

# Length of a degree on WGS-84 as the published cosine series (e.g. the "Length of a degree" tables of the
# Geographic coordinate system literature; coefficients rounded to about 1 cm):
#   latitude:  111132.92 - 559.82 cos 2p + 1.175 cos 4p - 0.0023 cos 6p   (m per degree)
#   longitude: 111412.84 cos p - 93.5 cos 3p + 0.118 cos 5p


def published_m_per_deg(lat_deg: float) -> tuple[float, float]:
    p = math.radians(lat_deg)
    lat = 111132.92 - 559.82 * math.cos(2 * p) + 1.175 * math.cos(4 * p) - 0.0023 * math.cos(6 * p)
    lon = 111412.84 * math.cos(p) - 93.5 * math.cos(3 * p) + 0.118 * math.cos(5 * p)
    return lat, lon


@pytest.mark.parametrize("lat_deg", [0.0, 15.0, 30.0, 36.8, 45.0, -60.0, 75.0, 89.0])
def test_metres_per_degree_match_the_published_wgs84_series(lat_deg):
    origin = make_origin(lat_deg, 10.0)
    want_lat, want_lon = published_m_per_deg(lat_deg)
    assert origin.m_per_deg_lat == pytest.approx(want_lat, abs=0.1)
    assert origin.m_per_deg_lon == pytest.approx(want_lon, abs=0.1)


HOMES = [(36.80, -121.90, 0.0), (0.0, 0.0, 0.0), (-33.86, 151.21, 12.0), (70.0, 20.0, -5.0),
         (36.80, 179.999, 0.0), (-10.0, -179.9995, 0.0)]
# Horizontal error bound against the exact tangent plane, |lat| <= 70 (autopilot/geo.py docstring): k * d^2.
K_PER_M = 3e-7


def ring(distance_m: float, n: int = 12):
    for i in range(n):
        a = 2 * math.pi * i / n
        yield distance_m * math.cos(a), distance_m * math.sin(a)


@pytest.mark.parametrize("home", HOMES, ids=lambda h: f"{h[0]},{h[1]}")
@pytest.mark.parametrize("distance_m", [100.0, 1000.0, 3000.0])
def test_ned_to_geodetic_lands_where_the_exact_conversion_says(home, distance_m):
    origin = make_origin(*home)
    for north_m, east_m in ring(distance_m):
        lat, lon, alt = ned_to_geodetic(origin, north_m, east_m, 7.0)
        assert -180.0 < lon <= 180.0
        assert alt == pytest.approx(home[2] - 7.0)
        n, e, _ = pymap3d.geodetic2ned(lat, lon, alt, *home)
        err_m = math.hypot(n - north_m, e - east_m)
        assert err_m <= K_PER_M * distance_m ** 2 + 1e-6, (north_m, east_m, err_m)


@pytest.mark.parametrize("home", HOMES, ids=lambda h: f"{h[0]},{h[1]}")
def test_geodetic_to_ned_recovers_the_exact_tangent_plane_offset(home):
    origin = make_origin(*home)
    for north_m, east_m in ring(500.0):
        lat, lon, alt = pymap3d.ned2geodetic(north_m, east_m, 0.0, *home)
        n, e, _ = geodetic_to_ned(origin, lat, lon, alt)
        assert math.hypot(n - north_m, e - east_m) <= K_PER_M * 500.0 ** 2


def test_the_default_home_is_accurate_to_centimetres_over_the_reference_mission():
    home = (36.80, -121.90, 0.0)
    origin = make_origin(*home)
    for north_m, east_m in [(300.0, 0.0), (300.0, 300.0), (600.0, 300.0), (0.0, 1000.0)]:
        lat, lon, alt = ned_to_geodetic(origin, north_m, east_m, 0.0)
        n, e, _ = pymap3d.geodetic2ned(lat, lon, alt, *home)
        assert math.hypot(n - north_m, e - east_m) <= 0.08


def test_one_km_east_of_home_near_the_antimeridian_wraps_to_the_western_hemisphere():
    origin = make_origin(36.80, 179.999, 0.0)
    lat, lon, _ = ned_to_geodetic(origin, 0.0, 1000.0, 0.0)
    assert lon == pytest.approx(179.999 + 1000.0 / origin.m_per_deg_lon - 360.0, abs=1e-12)
    assert lon == pytest.approx(-179.98979, abs=1e-5)
    _, want_lon, _ = pymap3d.ned2geodetic(0.0, 1000.0, 0.0, 36.80, 179.999, 0.0)
    assert math.remainder(lon - want_lon, 360.0) == pytest.approx(0.0, abs=1e-6)
    north_m, east_m, _ = geodetic_to_ned(origin, lat, lon, 0.0)
    assert (north_m, east_m) == pytest.approx((0.0, 1000.0), abs=1e-6)
    _, west_east_m, _ = geodetic_to_ned(origin, lat, 179.989, 0.0)
    assert west_east_m == pytest.approx(-0.010 * origin.m_per_deg_lon)
