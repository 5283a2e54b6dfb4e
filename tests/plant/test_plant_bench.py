"""`auv-hil bench plant`: the figures are produced and self-consistent (no timing bar asserted here)."""
from __future__ import annotations

import json

from hil_sim.bench import plant as bench_plant
from hil_sim.cli_dispatch import dispatch
from plant_helpers import nps


def test_measure_returns_the_figures_the_bench_promises():
    figures = bench_plant.measure(nps(), steps=300)
    for key in ("median_us_per_step", "p99_us_per_step", "max_us_per_step", "mean_us_per_step", "steps_per_s"):
        assert figures[key] > 0.0, key
    assert figures["median_us_per_step"] <= figures["p99_us_per_step"] <= figures["max_us_per_step"]
    assert figures["meets_bar"] == (figures["steps_per_s"] >= 25_000)
    assert figures["steps"] == 300 and figures["dt_s"] == 0.01


def test_bench_plant_json_prints_one_object(capsys):
    commands = {"bench": ("hil_sim.commands.bench", "benchmarks")}
    assert dispatch("auv-hil", "test", commands, ["bench", "plant", "--steps", "200", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["benchmark"] == "plant" and out["steps"] == 200


def test_bench_refuses_a_silly_step_count(capsys):
    commands = {"bench": ("hil_sim.commands.bench", "benchmarks")}
    assert dispatch("auv-hil", "test", commands, ["bench", "plant", "--steps", "5"]) == 2
    assert "--steps" in capsys.readouterr().err
