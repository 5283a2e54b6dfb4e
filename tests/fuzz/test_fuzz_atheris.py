"""The atheris harness, when atheris is installed (it is optional: hypothesis is the gate)."""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from fuzz_helpers import count_case

pytest.importorskip("atheris", reason="atheris is optional and not installed here; hypothesis is the gate")

HARNESS = Path(__file__).with_name("atheris_decoders.py")
ROOT = Path(__file__).resolve().parents[2]


def test_the_atheris_harness_runs_its_cases_without_a_crash(tmp_path):
    runs = int(os.environ.get("FUZZ_EXAMPLES", "") or 20000)
    done = subprocess.run([sys.executable, str(HARNESS), f"-atheris_runs={runs}", f"-artifact_prefix={tmp_path}/"],
                          cwd=ROOT, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    count = int(re.search(r"atheris cases run: (\d+)", done.stdout).group(1))
    assert count >= runs
    count_case("atheris: endpoint + HIL decoders, coverage-guided", count)
