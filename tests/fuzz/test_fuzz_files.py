"""Fuzzing the file loaders (mission, gains, vehicle, scenario) and the parameter table: the shipped
files mutated token by token and line by line, plus random text. Property: each loader returns a
valid object or raises its documented error type (one line, naming the file or the line); nothing
else escapes, and what it returns holds only finite numbers."""
import atexit
import math
import re
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from autopilot.gains import GAINS_DIR, GainsError, parse_gains
from autopilot.mission import MissionError
from autopilot.mission_file import parse_qgc_wpl
from autopilot.params import PARAM_TABLE, ParamError, ParamSet
from hil_sim.scenario import SCENARIO_DIR, ScenarioError, load_scenario
from hil_sim.vehicle import VEHICLE_DIR, VehicleFileError, load_vehicle
from fuzz_helpers import FUZZ, count_case

MISSION_TEXT = (SCENARIO_DIR / "paper.waypoints").read_text()
GAINS_TEXT = (GAINS_DIR / "nps_auv_u1p5.toml").read_text()
VEHICLE_TEXT = (VEHICLE_DIR / "nps_auv.toml").read_text()
SCENARIO_TEXT = (SCENARIO_DIR / "paper.toml").read_text()

NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(\.\d+)?([eE][-+]?\d+)?(?![\w.])")
HOSTILE_TOKENS = ["nan", "inf", "-inf", "+inf", "1e999", "-1e999", "0", "-0.0", "1e308", "-1e308", "1e-320",
                  "9223372036854775807", "99999999999999999999999", "0x10", "1_000", "true", '"x"', "[]",
                  "[1, 2]", "{}", "", "abc", "-1", "17", "0.5", "3", "1.5e3", "NaN", "Infinity", "\t", "1 2",
                  "1" + "0" * 400, "7" * 5000, "0.0000001", "1e-400"]
LINE_JUNK = ["", "[meta]", "[heading]", "x = 1", "h = [1.0, 2.0]", "QGC WPL 110", "= =", "[[a]]", "#", "\x00",
             "0\t0\t3\t16\t0\t0\t0\t0\t36.8\t-121.9\t-5\t1", "key = \"unterminated", "é = 1"]

ops_st = st.lists(st.one_of(
    st.tuples(st.just("token"), st.integers(0, 10_000), st.sampled_from(HOSTILE_TOKENS)),
    st.tuples(st.just("delete_line"), st.integers(0, 10_000), st.just("")),
    st.tuples(st.just("dup_line"), st.integers(0, 10_000), st.just("")),
    st.tuples(st.just("swap_lines"), st.integers(0, 10_000), st.integers(0, 10_000).map(str)),
    st.tuples(st.just("insert_line"), st.integers(0, 10_000),
              st.one_of(st.sampled_from(LINE_JUNK), st.text(max_size=30))),
    st.tuples(st.just("truncate"), st.integers(0, 100_000), st.just("")),
    st.tuples(st.just("char"), st.integers(0, 100_000), st.characters()),
), min_size=1, max_size=5)

pytestmark = pytest.mark.slow


def mutate(text: str, ops) -> str:
    for kind, where, arg in ops:
        lines = text.split("\n")
        if kind == "token":
            numbers = list(NUMBER.finditer(text))
            if numbers:
                m = numbers[where % len(numbers)]
                text = text[:m.start()] + arg + text[m.end():]
        elif kind == "delete_line" and lines:
            del lines[where % len(lines)]
            text = "\n".join(lines)
        elif kind == "dup_line" and lines:
            i = where % len(lines)
            lines.insert(i, lines[i])
            text = "\n".join(lines)
        elif kind == "swap_lines" and lines:
            i, j = where % len(lines), int(arg) % len(lines)
            lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
        elif kind == "insert_line":
            lines.insert(where % (len(lines) + 1), arg)
            text = "\n".join(lines)
        elif kind == "truncate":
            text = text[:where % (len(text) + 1)]
        elif kind == "char" and text:
            i = where % len(text)
            text = text[:i] + arg + text[i + 1:]
    return text


def one_line_naming(exc: Exception, *names: str) -> None:
    message = str(exc)
    assert message and "\n" not in message.strip(), message
    assert any(name in message for name in names), message


def all_finite(*numbers) -> bool:
    return all(math.isfinite(x) for x in numbers)


# --- missions --------------------------------------------------------------------------------------
def check_mission(text: str) -> None:
    try:
        parsed = parse_qgc_wpl(text)
    except MissionError as exc:
        one_line_naming(exc, "line ", "waypoint", "leg")
        return
    count_case("mission file (accepted)")
    assert all_finite(parsed.home.lat_deg, parsed.home.lon_deg, parsed.home.alt_m)
    for wp in parsed.mission.waypoints:
        assert all_finite(wp.north_m, wp.east_m, wp.depth_m)


@FUZZ
@given(ops=ops_st)
def test_mutated_mission_files_parse_or_raise_a_mission_error_naming_the_line(ops):
    count_case("mission file: QGC WPL 110 mutated")
    check_mission(mutate(MISSION_TEXT, ops))


@FUZZ
@given(text=st.text(max_size=400))
def test_random_text_as_a_mission_file_raises_only_mission_errors(text):
    count_case("mission file: random text")
    check_mission(text)


# --- gains -----------------------------------------------------------------------------------------
@FUZZ
@given(ops=ops_st)
def test_mutated_gains_files_load_or_raise_a_gains_error_naming_the_key(ops):
    count_case("gains file: mutated")
    try:
        gains = parse_gains(mutate(GAINS_TEXT, ops), origin="fuzz.toml")
    except GainsError as exc:
        one_line_naming(exc, "fuzz.toml")
        return
    count_case("gains file: mutated (accepted)")
    for plane in (gains.heading, gains.pitch):
        assert all_finite(*plane.h, *plane.k, plane.hb_inv, plane.eta, plane.boundary_layer)
        assert plane.hb_inv != 0 and plane.eta >= 0 and plane.boundary_layer > 0
    assert gains.meta.u0_m_s > 0


# --- vehicle and scenario files (read from a path) ------------------------------------------------------
_TMP = Path(tempfile.mkdtemp(prefix="fuzz-files-"))
atexit.register(lambda: shutil.rmtree(_TMP, ignore_errors=True))   # also after a --collect-only


@FUZZ
@given(ops=ops_st)
def test_mutated_vehicle_files_load_or_raise_a_vehicle_file_error_naming_the_key(ops):
    count_case("vehicle file: mutated")
    path = _TMP / "vehicle.toml"
    path.write_text(mutate(VEHICLE_TEXT, ops), encoding="utf-8", errors="surrogatepass")
    try:
        vehicle = load_vehicle(path)
    except VehicleFileError as exc:
        one_line_naming(exc, str(path))
        return
    count_case("vehicle file: mutated (accepted)")
    assert all_finite(vehicle.length_m, vehicle.mass_kg, *vehicle.coeff.values(), *vehicle.mass_matrix_inv_flat)


@FUZZ
@given(ops=ops_st)
def test_mutated_scenario_files_load_or_raise_a_scenario_error_naming_the_key(ops):
    count_case("scenario file: mutated")
    path = _TMP / "scenario.toml"
    path.write_text(mutate(SCENARIO_TEXT, ops), encoding="utf-8", errors="surrogatepass")
    try:
        scenario = load_scenario(str(path))
    except ScenarioError as exc:
        one_line_naming(exc, str(path))
        return
    count_case("scenario file: mutated (accepted)")
    assert all_finite(scenario.speed_command_m_s, scenario.time_limit_s, scenario.home_lat_deg,
                      scenario.home_lon_deg, scenario.start_north_m, scenario.start_east_m, scenario.start_depth_m,
                      scenario.start_heading_rad, scenario.start_u_m_s, scenario.current_speed_m_s,
                      scenario.current_toward_rad, scenario.current_vertical_m_s)
    assert scenario.speed_command_m_s > 0 and scenario.time_limit_s > 0


# --- the parameter table ---------------------------------------------------------------------------
NAMES = [d.name for d in PARAM_TABLE]
name_st = st.one_of(st.sampled_from(NAMES), st.sampled_from(NAMES).map(str.lower), st.text(max_size=20),
                    st.none(), st.integers(), st.binary(max_size=8))
value_st = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**300, 10**300),
                     st.sampled_from([True, False, None, "1", [1.0], {}, b"\x01", complex(1, 0)]))


def _near_range(name):
    d = PARAM_TABLE[NAMES.index(name)]
    span = max(1.0, d.max - d.min)
    return st.tuples(st.just(name), st.one_of(st.floats(d.min - 0.1 * span, d.max + 0.1 * span),
                                              st.integers(int(d.min) - 2, int(d.max) + 2),
                                              st.sampled_from([d.min, d.max, d.default])))


pair_st = st.one_of(st.sampled_from(NAMES).flatmap(_near_range), st.tuples(name_st, value_st))


@FUZZ
@given(pair=pair_st)
def test_with_value_returns_a_valid_set_or_refuses_with_a_param_error_leaving_the_old_set(pair):
    name, value = pair
    count_case("ParamSet.with_value: any name, any value")
    before = ParamSet.default()
    try:
        after = before.with_value(name, value)
    except ParamError as exc:
        one_line_naming(exc, "parameter")
        assert before == ParamSet.default()          # the old set is untouched
        return
    count_case("ParamSet.with_value: any name, any value (accepted)")
    d = PARAM_TABLE[NAMES.index(name)]
    new = after[name]
    assert math.isfinite(new) and d.min <= new <= d.max and (not d.integer or isinstance(new, int))
    assert all(after[n] == before[n] for n in NAMES if n != name)


def test_an_integer_too_large_for_a_float_is_a_param_error():
    with pytest.raises(ParamError):
        ParamSet.default().with_value("WP_RADIUS_M", 10**400)
