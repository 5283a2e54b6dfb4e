"""`auv-hil run --current-kn --current-toward-deg` flies the paper mission in the paper-current scenario's current."""
from __future__ import annotations

import json

import pytest

from hil_sim.cli_hil import main


def _metrics(tmp_path, name, *args):
    assert main(["run", "--duration-s", "20", "--out", str(tmp_path / name), *args]) in (0, 1)
    return json.loads((tmp_path / name / "metrics.json").read_text())


@pytest.mark.slow
def test_current_options_reproduce_the_paper_current_scenario(tmp_path):
    given = _metrics(tmp_path, "a", "--scenario", "paper", "--current-kn", "1.5", "--current-toward-deg", "20")
    named = _metrics(tmp_path, "b", "--scenario", "paper-current")
    assert given["current"] == named["current"] and given["legs"] == named["legs"]
    assert given["legs"] != _metrics(tmp_path, "c", "--scenario", "paper")["legs"]


def test_a_negative_current_is_refused_by_name(capsys):
    assert main(["run", "--current-kn", "-1"]) == 2
    assert "--current-kn" in capsys.readouterr().err
