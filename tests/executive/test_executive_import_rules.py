"""The executive is firmware: it never reads the time or logs by itself (clocks are injected)."""
import ast
import pathlib

import pytest

import autopilot

FIRMWARE_FILES = ["executive.py", "task_table.py", "timing_stats.py"]
FORBIDDEN = {"time", "logging", "socket", "serial", "pymavlink", "numpy", "hil_sim", "datetime"}


@pytest.mark.parametrize("name", FIRMWARE_FILES)
def test_the_executive_modules_import_no_clock_io_or_logging(name):
    source = (pathlib.Path(autopilot.__file__).parent / name).read_text()
    imported = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            imported |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module.split(".")[0])
    assert imported & FORBIDDEN == set()
