"""The layers of docs/architecture.md, enforced by import-linter (contracts in pyproject.toml [tool.importlinter]).

The same contracts are run twice: on the tree as it is (all kept) and on a copy of the tree with one forbidden
import added per contract (each contract broken, by the very import that was added).
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("autopilot", "firmware_iface", "hil_sim")
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")

# contract id -> (file to change, the forbidden import appended to it, the edge lint-imports must report)
MUTATIONS = {
    "core-pure": ("autopilot/guidance.py", "import time", "autopilot.guidance -> time"),
    "edge-below-app-and-bench": ("firmware_iface/codec.py", "import hil_sim.truth_log",
                                 "firmware_iface.codec -> hil_sim.truth_log"),
    "bench-not-app": ("hil_sim/metrics.py", "import autopilot.app.cli", "hil_sim.metrics -> autopilot.app.cli"),
    "app-not-bench": ("autopilot/app/gcs_link.py", "from hil_sim import plant",
                      "autopilot.app.gcs_link -> hil_sim.plant"),
    "plant-no-autopilot": ("hil_sim/current.py", "from autopilot import arith", "hil_sim.current -> autopilot.arith"),
    "wire-in-edge": ("hil_sim/report.py", "import pymavlink.mavutil", "hil_sim.report -> pymavlink"),
}


def lint_imports(tree: Path) -> subprocess.CompletedProcess:
    """Runs lint-imports on `tree` (a directory holding pyproject.toml and the three packages)."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    return subprocess.run([str(LINT_IMPORTS), "--no-cache", "--no-logo", str(tree / "pyproject.toml")], cwd=tree,
                          env=env, capture_output=True, text=True, timeout=120)


def copy_tree(dest: Path) -> Path:
    shutil.copy(ROOT / "pyproject.toml", dest / "pyproject.toml")
    for package in PACKAGES:
        shutil.copytree(ROOT / package, dest / package, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return dest


def broken_sections(output: str, names: dict[str, str]) -> dict[str, str]:
    """Cuts lint-imports' report into one text per broken contract (each starts with the name underlined)."""
    starts = sorted((output.index(heading), cid) for cid, name in names.items()
                    if (heading := f"{name}\n{'-' * len(name)}\n") in output)
    ends = [start for start, _ in starts[1:]] + [len(output)]
    return {cid: output[start:end] for (start, cid), end in zip(starts, ends)}


@pytest.fixture(scope="module")
def contract_names():
    import tomllib
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    return {c["id"]: c["name"] for c in config["contracts"]}


def test_every_contract_is_exercised_by_a_mutation(contract_names):
    assert set(contract_names) == set(MUTATIONS)


def test_the_tree_keeps_every_layer_contract():
    result = lint_imports(ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout


def test_a_forbidden_import_breaks_its_contract(tmp_path, contract_names):
    tree = copy_tree(tmp_path)
    for path, line, _ in MUTATIONS.values():
        with open(tree / path, "a") as f:
            f.write(f"\n{line}  # forbidden-import mutation\n")
    result = lint_imports(tree)
    assert result.returncode == 1, result.stdout + result.stderr
    assert f"{len(MUTATIONS)} broken" in result.stdout, result.stdout
    sections = broken_sections(result.stdout, contract_names)
    assert set(sections) == set(MUTATIONS), result.stdout
    for contract_id, (_, _, edge) in MUTATIONS.items():
        assert edge in sections[contract_id], f"{contract_id}: {edge} not reported in\n{sections[contract_id]}"
