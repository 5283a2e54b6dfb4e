"""`auv-hil run`, `auv-hil design` and `auv-sim maneuver` with bad values and broken files, as real
processes: exit status 2, nothing on stdout, and ONE line on stderr that names the bad value."""
import pytest

from cli_cases import CASES, all_outcomes, remove_files

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module", autouse=True)
def _cleanup():
    yield
    remove_files()


@pytest.mark.parametrize("case_id, program, argv, named", CASES, ids=[c[0] for c in CASES])
def test_a_bad_value_is_a_one_line_error_naming_it_with_exit_status_2(case_id, program, argv, named):
    outcome = all_outcomes()[case_id]
    lines = outcome.stderr.strip().splitlines()
    assert outcome.returncode == 2, outcome.stderr[-2000:]
    assert len(lines) == 1, outcome.stderr[-2000:]
    assert lines[0].startswith(f"{program}") and ": error: " in lines[0], lines[0]
    assert named in lines[0], lines[0]
    assert "Traceback" not in outcome.stderr and outcome.stdout == ""


def test_every_case_has_its_own_name():
    ids = [c[0] for c in CASES]
    assert len(ids) == len(set(ids))
