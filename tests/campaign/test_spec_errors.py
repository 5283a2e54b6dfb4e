"""A bad campaign spec is a one-line error that names the key (exit status 2 on the command line)."""
from __future__ import annotations

import pytest

from hil_sim.campaign.cases import expand
from hil_sim.campaign.spec import SpecError, load_spec
from hil_sim.cli_hil import main

GOOD_HEAD = 'name = "t"\nscenario = "paper"\n'

BAD_SPECS = [
    # (spec body, the key the message must name)
    ('scenario = "paper"\n', "'name'"),
    ('name = "t"\n', "'scenario'"),
    (GOOD_HEAD + 'colour = "red"\n', "'colour'"),
    (GOOD_HEAD + 'link = "serial"\n', "'link'"),
    (GOOD_HEAD + "time_limit_s = -5\n", "'time_limit_s'"),
    (GOOD_HEAD + "[factors]\ncurrent_kn = [0.0, -1.0]\n", "'factors.current_kn'"),
    (GOOD_HEAD + "[factors]\ncurrent_kn = [1.0, 1.0]\n", "'factors.current_kn'"),
    (GOOD_HEAD + '[factors]\ncruise_m_s = ["fast"]\n', "'factors.cruise_m_s'"),
    (GOOD_HEAD + "[factors]\nmodel_error_pct = [120]\n", "'factors.model_error_pct'"),
    (GOOD_HEAD + "[factors]\ndraws = 0\n", "'factors.draws'"),
    (GOOD_HEAD + "[factors]\nseed = 1.5\n", "'factors.seed'"),
    (GOOD_HEAD + "[factors]\nspeed = [1.0]\n", "'factors.speed'"),
    (GOOD_HEAD + '[factors]\narith = ["double"]\n', "'factors.arith'"),
    (GOOD_HEAD + '[factors]\nsensors = ["mems-typo"]\n', "'factors.sensors'"),
    (GOOD_HEAD + "[factors]\nparams = [{NOT_A_PARAM = 1.0}]\n", "'factors.params[0].NOT_A_PARAM'"),
    (GOOD_HEAD + "[factors]\nparams = [{}, {GUID_H_KP = 99.0}]\n", "'factors.params[1].GUID_H_KP'"),
    (GOOD_HEAD + "[bars]\nxtrack_rms = 1.0\n", "'bars.xtrack_rms'"),
    (GOOD_HEAD + "[bars]\ncaptured = 2.0\n", "'bars.captured'"),
    ('name = "t"\nscenario = [1\n', "not valid TOML"),
]


@pytest.mark.parametrize("body, key", BAD_SPECS)
def test_bad_spec_names_the_key(tmp_path, body, key):
    path = tmp_path / "bad.toml"
    path.write_text(body)
    with pytest.raises(SpecError) as err:
        expand(load_spec(path))
    message = str(err.value)
    assert key in message and "\n" not in message


@pytest.mark.parametrize("body, key", [
    (GOOD_HEAD.replace('"paper"', '"no-such-scenario"'), "'scenario'"),
    (GOOD_HEAD + 'missions = ["missing.waypoints"]\n', "'missions'"),
    (GOOD_HEAD + '[factors]\nvehicle = ["no_such_vehicle"]\n', "'factors.vehicle'"),
    (GOOD_HEAD + 'gains = "no_such_gains"\n', "'gains'"),
])
def test_files_the_spec_names_are_checked_before_anything_flies(tmp_path, body, key):
    path = tmp_path / "bad.toml"
    path.write_text(body)
    with pytest.raises(SpecError, match=key):
        expand(load_spec(path))


def test_command_line_prints_one_line_and_exits_2(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(GOOD_HEAD + "[factors]\ncurrent_kn = -1\n")
    assert main(["campaign", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert "factors.current_kn" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "out").exists()
