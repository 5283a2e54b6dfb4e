"""One real in-process run of the paper scenario through the run folder writer and the report."""
import pytest
from hil_sim.report import write_report
from hil_sim.report_figures import FIGURES
from hil_sim.run_folder import write_run_folder
from hil_sim.run_inproc import AutopilotSetup, run_inproc
from hil_sim.scenario import load_scenario
from report_helpers import PNG_SIGNATURE

pytestmark = pytest.mark.slow


def test_a_real_run_folder_gives_every_png_and_an_index_with_its_scores(tmp_path):
    folder = tmp_path / "paper"
    metrics = write_run_folder(run_inproc(load_scenario("paper"), AutopilotSetup()), folder)
    result = write_report([folder])
    assert result.out_dir == folder / "plots"
    assert [p.name for p in result.pngs] == [name for name, _, _ in FIGURES]
    assert all(p.read_bytes()[:8] == PNG_SIGNATURE and p.stat().st_size > 20_000 for p in result.pngs)
    index = result.index_path.read_text()
    settled_ab = metrics["legs"][0]["settled_xtrack_rms_m"]
    assert f"| paper | AB | {metrics['waypoints'][1]['t_s']:.1f} |" in index
    assert f"| {settled_ab:.2f} |" in index
