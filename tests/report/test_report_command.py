"""`auv-hil report DIR [DIR2 ...]`: every plot written, one or two folders, and the error paths."""
import sys

import pytest

from hil_sim.cli_hil import main
from hil_sim.report import REQUIRED_FILES
from hil_sim.report_figures import FIGURES
from report_helpers import PNG_SIGNATURE, png_size

EXPECTED_PNGS = [name for name, _, _ in FIGURES]


def test_every_figure_of_the_paper_and_the_extras_is_in_the_table():
    assert EXPECTED_PNGS == [
        "fig4_horizontal_track.png", "fig5_vertical_track.png", "fig6_track_3d.png", "fig7_8_heading.png",
        "fig9_10_pitch.png", "errors_d1_per_leg.png", "errors_d2_per_leg.png", "actuators.png",
    ]


@pytest.mark.slow
def test_two_folders_give_every_png_as_a_real_picture_in_the_out_folder(two_run_report):
    status, printed, out = two_run_report
    assert status == 0
    assert sorted(p.name for p in out.glob("*.png")) == sorted(EXPECTED_PNGS)
    for name in EXPECTED_PNGS:
        path = out / name
        assert path.read_bytes()[:8] == PNG_SIGNATURE, name
        width, height = png_size(path)
        assert width >= 800 and height >= 500, (name, width, height)
        assert path.stat().st_size > 20_000, name  # a blank canvas compresses far below this
    assert f"{len(EXPECTED_PNGS)} plots in {out}; index {out / 'report.md'}" in printed


@pytest.mark.slow
def test_the_index_lists_every_png_and_both_runs(two_run_report):
    text = (two_run_report[2] / "report.md").read_text()
    for name in EXPECTED_PNGS:
        assert f"]({name})" in text
    assert "| paper |" in text and "| paper-current |" in text
    assert "1.50 kn toward 020°" in text


@pytest.mark.slow
def test_one_folder_without_out_writes_every_png_into_its_plots_folder(run_copy, capsys):
    assert main(["report", str(run_copy)]) == 0
    out = run_copy / "plots"
    assert sorted(p.name for p in out.glob("*.png")) == sorted(EXPECTED_PNGS)
    assert all((out / name).read_bytes()[:8] == PNG_SIGNATURE for name in EXPECTED_PNGS)
    assert str(out / "report.md") in capsys.readouterr().out


@pytest.mark.parametrize("missing", REQUIRED_FILES)
def test_a_folder_without_a_needed_file_is_refused_in_one_line_naming_it(run_copy, tmp_path, capsys, missing):
    (run_copy / missing).unlink()
    assert main(["report", str(run_copy), "--out", str(tmp_path / "plots")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert f"missing {missing}" in err
    assert not (tmp_path / "plots").exists()


def test_a_folder_that_does_not_exist_is_refused(tmp_path, capsys):
    assert main(["report", str(tmp_path / "nowhere")]) == 2
    assert "no such directory" in capsys.readouterr().err


@pytest.mark.parametrize("file_name, damage, expected", [
    ("truth.csv", "t_s,north_m\n0,0\n", "truth.csv: header"),
    ("frames.csv", None, "frames.csv:"),
    ("metrics.json", "{not json", "metrics.json: not valid JSON"),
    ("params.json", "[1, 2]", "params.json: expected a JSON object"),
])
def test_a_damaged_file_is_refused_in_one_line_naming_it(run_copy, tmp_path, capsys, file_name, damage, expected):
    path = run_copy / file_name
    if damage is None:  # a frame row with a word where a number belongs
        lines = path.read_text().splitlines()
        fields = lines[2].split(",")
        fields[3] = "oops"
        lines[2] = ",".join(fields)
        damage = "\n".join(lines) + "\n"
    path.write_text(damage)
    assert main(["report", str(run_copy), "--out", str(tmp_path / "plots")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert expected in err


def test_without_matplotlib_the_command_says_how_to_install_it(calm_run, tmp_path, capsys, monkeypatch):
    # None in sys.modules makes `import matplotlib` raise ImportError, as on a machine without it.
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    assert main(["report", str(calm_run), "--out", str(tmp_path / "plots")]) == 2
    err = capsys.readouterr().err
    assert "matplotlib is not installed" in err
    assert "pip install -e '.[plot]'" in err
    assert not list(tmp_path.glob("plots/*.png"))


def test_importing_the_report_code_does_not_import_matplotlib():
    import subprocess

    code = ("import sys, hil_sim.report, hil_sim.report_figures, hil_sim.commands.report, hil_sim.cli_hil; "
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.slow
def test_a_run_that_stopped_before_the_last_waypoint_still_gets_every_plot(tmp_path, capsys):
    from report_helpers import write_synthetic_run

    folder = write_synthetic_run(tmp_path / "short", stop_at_s=200.0)  # on BC: C and D never reached
    assert main(["report", str(folder)]) == 0
    assert len(list((folder / "plots").glob("*.png"))) == len(EXPECTED_PNGS)
    text = (folder / "plots" / "report.md").read_text()
    assert "| paper | BC | not reached |" in text
