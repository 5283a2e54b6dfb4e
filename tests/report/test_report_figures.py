"""What the figures show: overlay styles, equal aspect, depth downward, waypoints labelled."""
import pytest

from hil_sim.report import load_runs
from hil_sim.report_figures import heading_response, horizontal_track, load_pyplot, track_3d, vertical_track


@pytest.fixture(scope="module")
def drawn(calm_run, current_run):
    plt = load_pyplot()
    runs = load_runs([calm_run, current_run])
    figs = {f.__name__: f(plt, runs) for f in (heading_response, horizontal_track, track_3d, vertical_track)}
    yield figs
    for fig in figs.values():
        plt.close(fig)


def _line_styles_by_label(ax):
    return {line.get_label(): line.get_linestyle() for line in ax.get_lines()}


def test_the_run_without_current_is_solid_and_the_run_with_current_dashed(drawn):
    styles = _line_styles_by_label(drawn["heading_response"].axes[0])
    assert styles["ψ paper"] == "-"
    assert styles["ψ paper-current"] == "--"


def test_the_horizontal_track_has_equal_aspect_and_labelled_waypoints(drawn):
    ax = drawn["horizontal_track"].axes[0]
    assert ax.get_aspect() == 1.0
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("east (m)", "north (m)")
    labels = [t.get_text() for t in ax.texts]
    for name in "ABCD":
        assert any(label.startswith(f"{name} ") for label in labels), labels


def test_depth_grows_downward_in_the_vertical_and_3d_tracks(drawn):
    bottom, top = drawn["vertical_track"].axes[0].get_ylim()
    assert bottom > top
    z_low, z_high = drawn["track_3d"].axes[0].get_zlim()
    assert z_low > z_high


def test_both_runs_are_in_every_track_legend(drawn):
    for name in ("horizontal_track", "vertical_track", "track_3d"):
        texts = [t.get_text() for t in drawn[name].axes[0].get_legend().get_texts()]
        assert any(t.startswith("paper (no current)") for t in texts), (name, texts)
        assert any(t.startswith("paper-current (current 1.5 kn toward 020°)") for t in texts), (name, texts)
