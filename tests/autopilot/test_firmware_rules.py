"""Firmware rules, checked on the source: no division/trig/sqrt in per-frame code.

The import rules (no I/O, clock, logging, wire or bench in the core) are import-linter contracts:
tests/architecture/test_layers.py.
"""
import ast
import inspect

import pytest

import autopilot.arith as arith
import autopilot.frame as frame
import autopilot.gain_schedule as gain_schedule
import autopilot.lookup_table as lookup_table
import autopilot.depth_profile as depth_profile
import autopilot.pitch_authority as pitch_authority
import autopilot.guidance as guidance
import autopilot.smc as smc
import autopilot.speed_control as speed_control
import autopilot.track_geometry as track_geometry
import autopilot.waypoints as waypoints

PER_FRAME = [
    arith.clamp, arith.clamp_sym, arith.sign, arith.wrap_pi, arith.tanh_approx, arith.only_shrink, arith.dot,
    track_geometry.track_errors, guidance.guidance_step, smc.switching, smc.smc_law, smc.heading_error,
    smc.smc_heading_step, smc.smc_pitch_step, speed_control.speed_step, waypoints.inside_sphere,
    waypoints.sequencer_step, frame.frame_step, frame._nav_numbers, frame._active_leg, gain_schedule.gain_scale,
    lookup_table.table_value,
    depth_profile.profile_start, depth_profile.profile_step, pitch_authority.steep_leg_speed, frame.frame_guidance,
    frame.frame_control,
]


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
