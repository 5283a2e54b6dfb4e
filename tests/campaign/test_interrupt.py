"""Ctrl-C in the middle of a pool campaign: exit 130, results.csv holds whole rows only, --resume finishes it."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from hil_sim.campaign.results import read_rows

SPEC = """
name = "interrupt"
scenario = "paper"
time_limit_s = 15
[factors]
current_kn = [0.5, 1.0, 1.5]
current_toward_deg = [0, 90, 180, 270]
seed = 2
"""


def _campaign(spec, out, *extra):
    return [sys.executable, "-m", "hil_sim.cli_hil", "campaign", str(spec), "--workers", "2", "--out", str(out),
            "--no-plots", "--quiet", *extra]


@pytest.mark.slow
def test_ctrl_c_leaves_whole_rows_and_resume_finishes(write_spec, tmp_path):
    spec = write_spec(SPEC)
    out = tmp_path / "out"
    proc = subprocess.Popen(_campaign(spec, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 120
        while len(read_rows(out / "results.csv")) < 1:
            assert proc.poll() is None and time.monotonic() < deadline, "no case finished"
            time.sleep(0.02)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 130
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
    rows = read_rows(out / "results.csv")
    assert 1 <= len(rows) < 12 and all(r["status"] == "ok" and r["error"] == "" for r in rows)
    assert (out / "results.csv").read_text().endswith("\n")
    done = subprocess.run(_campaign(spec, out, "--resume", "--json"), capture_output=True, text=True, timeout=300,
                          check=False)
    assert done.returncode == 0, done.stderr
    resumed = {r["case"]: r for r in read_rows(out / "results.csv")}
    assert len(resumed) == 12
    for row in rows:
        assert resumed[row["case"]]["wall_s"] == row["wall_s"]        # kept, not flown again
