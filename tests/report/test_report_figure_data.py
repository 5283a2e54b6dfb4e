"""What the figures plot, read back from the matplotlib objects: every run's series is there, spans the run,
and carries the values the synthetic run was built with (report_helpers: known decaying d1/d2, actuators)."""
import math

import numpy as np
import pytest

from hil_sim.report import load_runs
from hil_sim.report_figures import FIGURES, _run_label, load_pyplot
from report_helpers import synthetic_d1_m, synthetic_d2_m


@pytest.fixture(scope="module")
def runs(calm_run, current_run):
    return load_runs([calm_run, current_run])


@pytest.fixture(scope="module")
def figures(runs):
    plt = load_pyplot()
    figs = {name: draw(plt, runs) for name, _, draw in FIGURES}
    yield figs
    for fig in figs.values():
        plt.close(fig)


def line(ax, label):
    (found,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return np.asarray(found.get_xdata(), dtype=float), np.asarray(found.get_ydata(), dtype=float)


def test_every_panel_with_a_legend_plots_data(figures):
    for name, fig in figures.items():
        for ax in fig.axes:
            if ax.get_legend() is None:
                continue
            longest = max((len(ln.get_xdata()) for ln in ax.get_lines()), default=0)
            assert longest >= 10, (name, ax.get_title())


def test_the_horizontal_track_is_each_runs_true_position_from_start_to_end(figures, runs):
    ax = figures["fig4_horizontal_track.png"].axes[0]
    for run in runs:
        east, north = line(ax, _run_label(run))
        assert np.array_equal(east, run.truth["east_m"]) and np.array_equal(north, run.truth["north_m"])
        assert north.max() == pytest.approx(600.0, abs=1.0) and east.max() == pytest.approx(300.0, abs=25.0)


@pytest.mark.parametrize("png, column, sym", [("fig7_8_heading.png", "heading_rad", "ψ"),
                                             ("fig9_10_pitch.png", "pitch_rad", "θ")])
def test_the_response_figures_span_each_run_and_show_its_true_angle(figures, runs, png, column, sym):
    top = figures[png].axes[0]
    for run in runs:
        t_s, angle_deg = line(top, f"{sym} {run.label}")
        assert (t_s[0], t_s[-1]) == (run.truth["t_s"][0], run.truth["t_s"][-1])
        assert t_s[-1] == pytest.approx(run.metrics["sim_time_s"])
        wrapped = np.angle(np.exp(1j * (np.radians(angle_deg) - run.truth[column])))
        assert np.max(np.abs(wrapped)) < 1e-9


@pytest.mark.parametrize("png, truth_of, max_key", [
    ("errors_d1_per_leg.png", synthetic_d1_m, "xtrack_max_abs_m"),
    ("errors_d2_per_leg.png", synthetic_d2_m, "vtrack_max_abs_m"),
])
def test_the_error_figures_span_each_leg_and_show_the_errors_the_run_was_scored_on(figures, runs, png, truth_of,
                                                                                    max_key):
    fig = figures[png]
    whole_legs = [ax for ax in fig.axes if ax.get_title().endswith("whole leg")]
    assert [ax.get_title() for ax in whole_legs] == ["leg AB: whole leg", "leg BC: whole leg", "leg CD: whole leg"]
    for k, ax in enumerate(whole_legs):
        for run in runs:
            leg = run.legs[k]
            t_leg, error_m = line(ax, run.label)
            assert t_leg[0] == pytest.approx(0.0, abs=0.11)
            # a leg runs from its activation to the next one's, the last one to the end of the run
            end_s = leg.t_end_s if k + 1 < len(run.legs) else run.metrics["sim_time_s"]
            assert t_leg[-1] == pytest.approx(end_s - leg.t_start_s, abs=0.11)
            assert np.max(np.abs(error_m)) == pytest.approx(run.metrics["legs"][k][max_key], abs=0.01)
            if k == 0:   # the first leg starts where the synthetic run's own leg time starts: the known decay
                assert np.max(np.abs(error_m - truth_of(t_leg))) < 0.01


def test_the_actuator_figure_shows_commanded_and_actual_rudder_of_each_run(figures, runs):
    fig = figures["actuators.png"]
    for run in runs:
        (rudder_ax,) = [ax for ax in fig.axes if ax.get_title() == _run_label(run)]
        t_s, actual_deg = line(rudder_ax, "actual (plant, 100 Hz)")
        assert np.allclose(actual_deg, np.degrees(run.truth["rudder_rad"]))
        assert np.max(actual_deg) == pytest.approx(math.degrees(0.1), rel=1e-3)   # 0.1 rad sine amplitude
        t_f, commanded_deg = line(rudder_ax, "commanded (2 Hz frames)")
        assert np.allclose(commanded_deg, np.degrees(run.frames["rudder_cmd_rad"]))
        assert t_f[-1] <= t_s[-1]
