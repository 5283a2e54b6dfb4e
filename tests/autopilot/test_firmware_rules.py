"""Firmware rules, checked on the source: no forbidden imports, no division/trig/sqrt in per-frame code."""
import ast
import inspect
from pathlib import Path

import pytest

import autopilot.arith as arith
import autopilot.frame as frame
import autopilot.guidance as guidance
import autopilot.smc as smc
import autopilot.speed_control as speed_control
import autopilot.track_geometry as track_geometry
import autopilot.waypoints as waypoints

ROOT = Path(__file__).resolve().parents[2] / "autopilot"
LAW_FILES = ["fixed_point.py", "arith.py", "track_geometry.py", "guidance.py", "smc.py", "speed_control.py",
             "gains.py", "mission.py", "mission_file.py", "geo.py", "waypoints.py", "params.py", "frame.py",
             "reference.py"]
FORBIDDEN = {"time", "logging", "socket", "socketserver", "asyncio", "pymavlink", "serial", "numpy", "hil_sim",
             "firmware_iface", "threading", "random"}

PER_FRAME = [
    arith.clamp, arith.clamp_sym, arith.sign, arith.wrap_pi, arith.tanh_approx, arith.only_shrink, arith.dot,
    track_geometry.track_errors, guidance.guidance_step, smc.switching, smc.smc_law, smc.heading_error,
    smc.smc_heading_step, smc.smc_pitch_step, speed_control.speed_step, waypoints.inside_sphere,
    waypoints.sequencer_step, frame.frame_step, frame._nav_numbers, frame._active_leg,
]


def imported_modules(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module.split(".")[0]


@pytest.mark.parametrize("name", LAW_FILES)
def test_firmware_files_import_no_io_clock_or_bench_modules(name):
    bad = set(imported_modules(ROOT / name)) & FORBIDDEN
    assert not bad, f"{name} imports {sorted(bad)}"


@pytest.mark.parametrize("fn", PER_FRAME, ids=lambda f: f"{f.__module__}.{f.__name__}")
def test_per_frame_code_has_no_division_power_or_math_calls(fn):
    tree = ast.parse(inspect.getsource(fn).lstrip())
    for node in ast.walk(tree):
        assert not (isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Div, ast.FloorDiv, ast.Pow, ast.Mod))), \
            f"{fn.__name__}: {ast.unparse(node)}"
        assert not isinstance(node, ast.AugAssign) or not isinstance(node.op, (ast.Div, ast.FloorDiv, ast.Pow))
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "math":
            assert node.attr == "isfinite", f"{fn.__name__} calls math.{node.attr}"
        if isinstance(node, ast.While):
            raise AssertionError(f"{fn.__name__}: open-ended loop")
