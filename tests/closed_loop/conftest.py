"""Closed-loop runs are expensive (about 2 s each): each is flown once per test session and shared."""
import functools

import pytest

from hil_sim.run_folder import build_metrics
from hil_sim.run_inproc import AutopilotSetup, run_inproc
from hil_sim.scenario import load_scenario


@functools.cache
def flown(scenario: str, gains: str = "nps_auv_u1p5", arith: str = "float", overrides: tuple = ()):
    record = run_inproc(load_scenario(scenario), AutopilotSetup(gains=gains, arith=arith, param_overrides=overrides))
    return record, build_metrics(record)


@pytest.fixture(scope="session")
def fly():
    return flown
