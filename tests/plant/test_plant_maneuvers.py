"""Standard manoeuvres and their command line: `auv-sim maneuver steady|turn|zigzag ... --json`."""
from __future__ import annotations

import json
import math

import pytest

from hil_sim.cli_sim import main as auv_sim
from hil_sim.maneuvers import ManeuverError, steady_speed, turning_circle, zigzag
from plant_helpers import nps


@pytest.mark.slow
def test_steady_from_rest_reaches_the_predicted_speed_monotonically():
    r = steady_speed(nps(), 1500.0, duration_s=300.0)
    assert r.predicted_u_m_s == pytest.approx(1.885, abs=5e-4)
    assert abs(r.error_pct) < 0.1
    assert r.monotone
    assert 0.0 < r.t90_s < r.t99_s < 300.0


@pytest.mark.slow
def test_turning_circle_geometry_is_consistent():
    r = turning_circle(nps(), 20.0, 1.5)
    assert r.direction == "port" and r.steady_turn_rate_deg_s < 0.0
    assert abs(r.heading_change_deg) >= 720.0
    assert 0.0 < r.transfer_m < r.advance_m
    assert r.transfer_m < r.tactical_diameter_m
    # a steady circle's diameter and the tactical diameter agree to within the transient's effect
    assert r.tactical_diameter_m == pytest.approx(r.steady_turn_diameter_m, rel=0.15)
    # the vehicle slows in the turn and drifts outward (positive v in a port turn)
    assert r.steady_speed_m_s < 1.5 and r.steady_drift_angle_deg > 0.0


@pytest.mark.slow
def test_turn_to_starboard_mirrors_the_turn_to_port():
    port = turning_circle(nps(), 10.0, 1.5, turns=1.0)
    stbd = turning_circle(nps(), -10.0, 1.5, turns=1.0)
    assert stbd.direction == "starboard"
    assert stbd.tactical_diameter_m == pytest.approx(port.tactical_diameter_m, rel=0.02)
    assert stbd.steady_turn_rate_deg_s == pytest.approx(-port.steady_turn_rate_deg_s, rel=0.02)


@pytest.mark.slow
def test_more_rudder_turns_tighter():
    assert turning_circle(nps(), 20.0, 1.5, turns=1.0).tactical_diameter_m < \
        turning_circle(nps(), 10.0, 1.5, turns=1.0).tactical_diameter_m


def test_zigzag_reports_overshoots_and_period():
    r = zigzag(nps(), 10.0, 10.0, 1.5)
    assert r.completed and len(r.reversal_times_s) == 4
    assert 0.0 < r.first_overshoot_deg < 10.0
    assert 0.0 < r.second_overshoot_deg < 10.0
    assert r.period_s == pytest.approx(r.reversal_times_s[2] - r.reversal_times_s[0])
    assert 5.0 < r.period_s < 120.0


@pytest.mark.parametrize("call, word", [
    (lambda: steady_speed(nps(), 1600.0), "rpm"),
    (lambda: turning_circle(nps(), 25.0, 1.5), "rudder"),
    (lambda: turning_circle(nps(), 10.0, 3.0), "speed"),
    (lambda: zigzag(nps(), 10.0, 0.0, 1.5), "switch"),
    (lambda: zigzag(nps(), 10.0, 10.0, 1.5, reversals=2), "reversals"),
])
def test_impossible_manoeuvres_are_refused(call, word):
    with pytest.raises(ManeuverError, match=word):
        call()


def _cli_json(capsys, argv):
    assert auv_sim(argv) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.slow
def test_cli_steady_prints_one_json_object(capsys):
    out = _cli_json(capsys, ["maneuver", "steady", "--rpm", "1000", "--start-speed", "1.2", "--duration-s", "200",
                             "--json"])
    assert out["maneuver"] == "steady" and out["vehicle"] == "nps_auv"
    assert out["final_u_water_m_s"] == pytest.approx(0.012 * 1000 * 2 * math.pi / 60, rel=0.01)


@pytest.mark.slow
def test_cli_turn_and_zigzag_json(capsys):
    turn = _cli_json(capsys, ["maneuver", "turn", "--rudder-deg", "20", "--speed", "1.5", "--turns", "1", "--json"])
    assert turn["direction"] == "port" and turn["tactical_diameter_m"] > 0.0
    zz = _cli_json(capsys, ["maneuver", "zigzag", "--rudder-deg", "10", "--switch-deg", "10", "--json"])
    assert zz["first_overshoot_deg"] > 0.0 and zz["period_s"] > 0.0


def test_cli_turn_in_a_current_takes_knots_and_degrees(capsys):
    out = _cli_json(capsys, ["maneuver", "turn", "--rudder-deg", "-15", "--turns", "1", "--current-kn", "1.5",
                             "--current-toward-deg", "20", "--json"])
    assert out["current"] == {"speed_kn": 1.5, "toward_deg": 20.0, "vertical_m_s": 0.0}
    assert out["direction"] == "starboard"


@pytest.mark.parametrize("argv, word", [
    (["maneuver", "steady", "--rpm", "nan"], "--rpm"),
    (["maneuver", "steady", "--rpm", "5000"], "rpm"),
    (["maneuver", "turn", "--rudder-deg", "40"], "rudder"),
    (["maneuver", "turn", "--rudder-deg", "10", "--current-kn", "-1"], "--current-kn"),
    (["maneuver", "zigzag", "--vehicle", "no_such_boat"], "no_such_boat"),
])
def test_cli_bad_values_exit_2_with_a_one_line_error(capsys, argv, word):
    assert auv_sim(argv) == 2
    err = capsys.readouterr().err
    assert word in err and err.count("\n") == 1
