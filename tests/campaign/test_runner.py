"""Running a campaign: rows for every case, failures recorded, resume, bars and the exit status, --only."""
from __future__ import annotations

import dataclasses
import json

import pytest

from hil_sim.campaign.cases import expand
from hil_sim.campaign.execute import run_case
from hil_sim.campaign.results import read_rows
from hil_sim.campaign.runner import ExecutorChoice, run_campaign
from hil_sim.campaign.spec import load_spec
from hil_sim.cli_hil import main

SHORT = """
name = "short"
scenario = "paper"
missions = ["short.waypoints"]
[factors]
current_kn = [0.0, 0.5]
current_toward_deg = [90]
cruise_m_s = [1.5]
model_error_pct = [10]
draws = 1
seed = 3
"""


def _campaign(spec_path, out, **kw):
    spec = load_spec(spec_path)
    cases = kw.pop("cases", None) or expand(spec)
    return spec, cases, run_campaign(spec, cases, out, ExecutorChoice(workers=1), spec_arg=str(spec_path),
                                     plots=False, **kw)


def test_every_case_gets_a_row_scored_from_truth(write_spec, tmp_path):
    _, cases, figures = _campaign(write_spec(SHORT), tmp_path / "out")
    rows = read_rows(tmp_path / "out" / "results.csv")
    assert [r["case"] for r in rows] == [c.case for c in cases]
    assert figures["ok"] == 2 and figures["all_reached"] == 2
    for row in rows:
        assert row["status"] == "ok" and row["leg1_name"] == "AB" and float(row["mission_time_s"]) > 30
        assert float(row["worst_xtrack_max_abs_m"]) >= 20.0          # it started 30 m right of AB
    assert (tmp_path / "out" / "summary.md").read_text().count("--only") == 2


def test_a_failing_case_is_recorded_and_the_campaign_goes_on(write_spec, tmp_path):
    spec = load_spec(write_spec(SHORT))
    good, other = expand(spec)
    broken = dataclasses.replace(other, mission_path=str(tmp_path / "deleted.waypoints"))
    _, _, figures = _campaign(write_spec(SHORT), tmp_path / "out", cases=[broken, good])
    rows = {r["case"]: r for r in read_rows(tmp_path / "out" / "results.csv")}
    assert rows[broken.case]["status"] == "error" and "deleted.waypoints" in rows[broken.case]["error"]
    assert rows[broken.case]["bars_pass"] == "False"
    assert rows[good.case]["status"] == "ok" and figures["errors"] == 1


def test_a_case_past_its_wall_clock_limit_is_a_timeout():
    spec_cases = expand(load_spec_from_text())
    result = run_case(spec_cases[0], wall_limit_s=1e-6)
    assert result["status"] == "timeout" and "wall-clock limit" in result["error"]


def load_spec_from_text():
    import tempfile
    from pathlib import Path

    folder = Path(tempfile.mkdtemp())
    (folder / "s.toml").write_text('name = "t"\nscenario = "paper"\ntime_limit_s = 20\n')
    return load_spec(folder / "s.toml")


def test_resume_skips_the_finished_cases_and_drops_a_torn_last_line(write_spec, tmp_path):
    path = write_spec(SHORT)
    out = tmp_path / "out"
    _, cases, _ = _campaign(path, out, cases=expand(load_spec(path))[:1])
    first = read_rows(out / "results.csv")
    with open(out / "results.csv", "a") as fh:
        fh.write(f"{cases[0].case[:4]},scenario,nps_a")                  # a row cut short by a kill
    _, all_cases, figures = _campaign(path, out, resume=True)
    rows = read_rows(out / "results.csv")
    assert figures["cases_resumed"] == 1 and figures["cases_run"] == 1
    assert [r["case"] for r in rows] == [c.case for c in all_cases]
    assert rows[0] == first[0]                                             # not flown again (same wall_s)


@pytest.mark.parametrize("bars, status", [("captured = 1.0\nrudder_reversals_per_min = 1000", 0),
                                          ("captured = 1.0\nxtrack_max_abs_m = 1.0", 1)])
def test_bars_decide_the_exit_status(write_spec, tmp_path, bars, status, capsys):
    path = write_spec(SHORT.replace("current_kn = [0.0, 0.5]", "current_kn = [0.0]") + "\n[bars]\n" + bars)
    assert main(["campaign", str(path), "--workers", "1", "--out", str(tmp_path / "out"), "--no-plots",
                 "--json"]) == status
    figures = json.loads(capsys.readouterr().out)
    assert figures["failed"] == status


def test_only_reruns_one_case_with_a_run_folder_and_the_same_numbers(write_spec, tmp_path, capsys):
    path = write_spec(SHORT)
    _campaign(path, tmp_path / "out")
    row = read_rows(tmp_path / "out" / "results.csv")[1]
    folder = tmp_path / "one"
    assert main(["campaign", str(path), "--only", row["case"][:6], "--out", str(folder), "--json"]) == 0
    again = json.loads(capsys.readouterr().out)["result"]
    metrics = json.loads((folder / "metrics.json").read_text())
    assert (folder / "truth.csv").exists() and metrics["all_reached"]
    for key in ("worst_settled_xtrack_rms_m", "worst_xtrack_max_abs_m", "worst_vtrack_max_abs_m",
                "mission_time_s", "rudder_reversals_per_min", "saturation_fraction"):
        assert repr(again[key]) == row[key] or (again[key] is None and row[key] == "")
