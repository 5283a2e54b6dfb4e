"""QGC WPL 110 text: parse, write, round trip, and refusals naming the line; flat-earth geodesy."""
import math

import pytest

from autopilot.geo import geodetic_to_ned, make_origin, ned_to_geodetic
from autopilot.mission import Mission, MissionError
from autopilot.mission_file import format_qgc_wpl, parse_qgc_wpl

HOME = make_origin(36.80, -121.90, 0.0)
REF = [(0.0, 0.0, 5.0), (300.0, 0.0, 30.0), (300.0, 300.0, 40.0), (600.0, 300.0, 40.0)]


def row(index, frame, lat, lon, alt, current=0, command=16, p1=0.0, auto=1):
    fields = [index, current, frame, command, p1, 0.0, 0.0, 0.0, lat, lon, alt, auto]
    return "\t".join(str(f) for f in fields)


def text_of(rows):
    return "\n".join(["QGC WPL 110"] + rows) + "\n"


def ref_rows(frame=3, home_alt=0.0):
    rows = [row(0, 0, HOME.lat_deg, HOME.lon_deg, home_alt, current=1)]
    origin = make_origin(HOME.lat_deg, HOME.lon_deg, home_alt)
    for i, (n, e, d) in enumerate(REF, start=1):
        lat, lon, alt = ned_to_geodetic(origin, n, e, d)
        rows.append(row(i, frame, f"{lat:.10f}", f"{lon:.10f}", alt - (home_alt if frame in (3, 6) else 0.0)))
    return rows


def assert_ref(mission, tol=1e-3):
    assert len(mission.waypoints) == 4
    for wp, (n, e, d) in zip(mission.waypoints, REF):
        assert (wp.north_m, wp.east_m, wp.depth_m) == pytest.approx((n, e, d), abs=tol)


def test_reference_mission_round_trips_through_text():
    text = format_qgc_wpl(Mission.from_points(REF), HOME)
    assert text.startswith("QGC WPL 110\n0\t1\t0\t16\t")
    assert all(len(line.split("\t")) == 12 for line in text.splitlines()[1:])
    parsed = parse_qgc_wpl(text)
    assert_ref(parsed.mission)
    assert parsed.home.lat_deg == HOME.lat_deg
    assert format_qgc_wpl(parsed.mission, parsed.home) == text   # stable on a second pass


@pytest.mark.parametrize("frame", [3, 6])
def test_relative_altitude_frames_give_depth_as_negative_altitude(frame):
    assert_ref(parse_qgc_wpl(text_of(ref_rows(frame=frame))).mission)


@pytest.mark.parametrize("frame", [0, 5])
def test_absolute_frames_are_relative_to_homes_altitude(frame):
    assert_ref(parse_qgc_wpl(text_of(ref_rows(frame=frame, home_alt=12.5))).mission)


def test_space_separated_fields_and_blank_lines_are_accepted():
    text = text_of(ref_rows()).replace("\t", "   ") + "\n\n"
    assert_ref(parse_qgc_wpl(text).mission)


@pytest.mark.parametrize("mutate, message", [
    (lambda rows: ["QGC WPL 100"] + rows[1:], "line 1: expected the header"),
    (lambda rows: rows[:1], "line 2: no home item"),
    (lambda rows: rows[:3] + [rows[3].replace("\t16\t", "\t22\t", 1)] + rows[4:], "line 4: command 22 not supported"),
    (lambda rows: rows[:2] + [row(1, 11, 36.8, -121.9, -10)] + rows[3:], "line 3: frame 11 not supported"),
    (lambda rows: rows[:2] + [row(1, 1, 36.8, -121.9, -10)] + rows[3:], "line 3: frame 1 not supported"),
    (lambda rows: rows[:2] + [row(5, 3, 36.8, -121.9, -10)] + rows[3:], "line 3: item index 5, expected 1"),
    (lambda rows: rows[:2] + ["1\t0\t3\t16\t0\t0\t0"] + rows[3:], "line 3: expected 12 fields, got 7"),
    (lambda rows: rows[:2] + [row(1, 3, "abc", -121.9, -10)] + rows[3:], "line 3: lat 'abc' is not a number"),
    (lambda rows: rows[:2] + [row(1, 3, 36.8, "nan", -10)] + rows[3:], "line 3: lon 'nan' is not finite"),
    (lambda rows: rows[:2] + [row(1, 3, 95.0, -121.9, -10)] + rows[3:], "line 3: lat 95.0 out of range"),
    (lambda rows: rows[:2] + [row(1, 3, 36.8, -121.9, -10, p1=-5.0)] + rows[3:], "line 3: param1 \\(hold time\\)"),
    (lambda rows: rows[:2] + [row(1, 3, 36.8, -121.9, -10, auto=0)] + rows[3:], "line 3: autocontinue 0"),
    (lambda rows: rows[:2] + [row(1, "x", 36.8, -121.9, -10)] + rows[3:], "line 3: frame 'x' is not an integer"),
])
def test_malformed_or_unsupported_lines_are_refused_naming_the_line(mutate, message):
    rows = ["QGC WPL 110"] + ref_rows()
    text = "\n".join(mutate(rows)) + "\n"
    with pytest.raises(MissionError, match=message):
        parse_qgc_wpl(text)


def test_mission_errors_from_a_file_point_at_the_line():
    rows = ref_rows()
    # item 2 repeats the position of item 1: leg 1 (waypoint 1 -> 2) has zero length
    rows[3] = "\t".join(["3"] + rows[2].split("\t")[1:])
    with pytest.raises(MissionError, match="leg 1 .*waypoint 1 is item 2 on line 4.*waypoint 2 is item 3 on line 5"):
        parse_qgc_wpl(text_of(rows))


def test_empty_text_is_refused():
    with pytest.raises(MissionError, match="line 1: empty file"):
        parse_qgc_wpl("")


def test_home_only_file_is_refused_as_too_short():
    with pytest.raises(MissionError, match="at least 2 waypoints"):
        parse_qgc_wpl(text_of(ref_rows()[:1]))


@pytest.mark.parametrize("lat", [0.0, 36.8, -60.0])
def test_flat_earth_scale_matches_the_wgs84_radii(lat):
    o = make_origin(lat, 10.0)
    phi = math.radians(lat)
    # standard series for the length of one degree of latitude and longitude on WGS-84
    m_lat = 111132.92 - 559.82 * math.cos(2 * phi) + 1.175 * math.cos(4 * phi)
    m_lon = 111412.84 * math.cos(phi) - 93.5 * math.cos(3 * phi)
    assert o.m_per_deg_lat == pytest.approx(m_lat, rel=1e-5)
    assert o.m_per_deg_lon == pytest.approx(m_lon, rel=1e-5)


def test_geodetic_and_ned_conversions_are_inverse():
    o = make_origin(36.8, -121.9, 3.0)
    for n, e, d in [(0, 0, 0), (1234.5, -987.6, 40.0), (-5000, 5000, 100)]:
        back = geodetic_to_ned(o, *ned_to_geodetic(o, n, e, d))
        assert back == pytest.approx((n, e, d), abs=1e-9)


def test_longitude_difference_wraps_across_the_antimeridian():
    o = make_origin(0.0, 179.999)
    north, east, _ = geodetic_to_ned(o, 0.0, -179.999, 0.0)
    assert east == pytest.approx(0.002 * o.m_per_deg_lon)
