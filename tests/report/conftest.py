"""Report fixtures: synthetic run folders (fast), each report drawn once per session and shared."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from report_helpers import write_synthetic_run  # noqa: E402


@pytest.fixture(scope="session")
def calm_run(tmp_path_factory) -> Path:
    return write_synthetic_run(tmp_path_factory.mktemp("calm"), scenario="paper")


@pytest.fixture(scope="session")
def current_run(tmp_path_factory) -> Path:
    return write_synthetic_run(tmp_path_factory.mktemp("current"), scenario="paper-current", current_kn=1.5)


@pytest.fixture(scope="session")
def two_run_report(calm_run, current_run, tmp_path_factory):
    """`auv-hil report CALM CURRENT --out PLOTS`, run once: (exit status, printed text, PLOTS)."""
    import contextlib
    import io

    from hil_sim.cli_hil import main

    out = tmp_path_factory.mktemp("two_run_plots")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        status = main(["report", str(calm_run), str(current_run), "--out", str(out)])
    return status, printed.getvalue(), out


@pytest.fixture()
def run_copy(calm_run, tmp_path) -> Path:
    """A private copy of the calm run folder, for tests that damage it."""
    import shutil

    return Path(shutil.copytree(calm_run, tmp_path / "run"))
