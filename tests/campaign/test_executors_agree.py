"""Serial, a local process pool and a Dask LocalCluster give the same results.csv numbers for one spec."""
from __future__ import annotations

import pytest

from hil_sim.campaign.cases import expand
from hil_sim.campaign.results import MACHINE_COLUMNS, read_rows
from hil_sim.campaign.runner import ExecutorChoice, run_campaign
from hil_sim.campaign.spec import load_spec

# Four cases of 20 s simulated on the paper mission: model error, currents and two speeds, so they differ.
SPEC = """
name = "agree"
scenario = "paper"
time_limit_s = 20
[factors]
current_kn = [1.5]
current_toward_deg = [20, 200]
cruise_m_s = [1.2, 1.6]
model_error_pct = [20]
seed = 11
"""


def _numbers(spec_path, out, choice):
    spec = load_spec(spec_path)
    run_campaign(spec, expand(spec), out, choice, spec_arg=str(spec_path), plots=False)
    return [{k: v for k, v in row.items() if k not in MACHINE_COLUMNS} for row in read_rows(out / "results.csv")]


@pytest.mark.slow
def test_serial_pool_and_dask_give_identical_numbers(write_spec, tmp_path):
    path = write_spec(SPEC)
    serial = _numbers(path, tmp_path / "serial", ExecutorChoice(workers=1))
    assert len(serial) == 4 and all(r["status"] == "ok" for r in serial)
    assert len({r["worst_vtrack_max_abs_m"] for r in serial}) == 4      # four different flights
    pool = _numbers(path, tmp_path / "pool", ExecutorChoice(workers=2))
    assert pool == serial
    try:
        import distributed  # noqa: F401
    except ImportError:
        pytest.skip("Dask distributed is not installed (pip install -e '.[cluster]'): Dask leg not compared")
    dask = _numbers(path, tmp_path / "dask", ExecutorChoice(workers=2, dask="local"))
    assert dask == serial
