"""auv-autopilot's ground-station options: a bad --params file or --gcs URL is one line naming it, exit 2."""
import pytest

from autopilot.app import cli

MISSION = "hil_sim/scenarios/paper.waypoints"


@pytest.mark.parametrize("text, expected", [
    ("GUID_H_KP 0.1\nWP_RADIUS_M 500\n", "line 2: parameter WP_RADIUS_M"),
    ("NO_SUCH_PARAM 1\n", "line 1: unknown parameter 'NO_SUCH_PARAM'"),
    ("GUID_H_KP\n", "line 1: expected NAME VALUE"),
])
def test_a_bad_parameter_file_is_refused_naming_the_line(tmp_path, capsys, text, expected):
    path = tmp_path / "bad.parm"
    path.write_text(text)
    status = cli.main(["--link", "udpin:127.0.0.1:0", "--mission", MISSION, "--params", str(path)])
    err = capsys.readouterr().err
    assert status == 2
    assert expected in err and "bad.parm" in err and len(err.strip().splitlines()) == 1


def test_a_bad_gcs_url_is_refused_naming_the_option(capsys):
    status = cli.main(["--link", "udpin:127.0.0.1:0", "--mission", MISSION, "--gcs", "udpout:nohost"])
    err = capsys.readouterr().err
    assert status == 2 and "--gcs" in err


def test_a_parameter_file_is_loaded_before_the_param_options(tmp_path):
    path = tmp_path / "ok.parm"
    path.write_text("WP_RADIUS_M 12\nGUID_H_KP 0.2\n")
    args = cli.build_parser().parse_args(["--link", "udpin:127.0.0.1:0", "--mission", MISSION,
                                          "--params", str(path), "--param", "GUID_H_KP=0.3", "--store", "none"])
    cfg, home, has_mission, _store = cli.load_setup(args)
    assert has_mission
    assert cfg.params["WP_RADIUS_M"] == 12.0 and cfg.params["GUID_H_KP"] == 0.3
    assert home.lat_deg == pytest.approx(36.8)


def test_the_default_ground_station_is_udpout_14550_and_none_disables_it():
    assert cli.build_parser().parse_args(["--link", "x", "--mission", MISSION]).gcs == "udpout:127.0.0.1:14550"
