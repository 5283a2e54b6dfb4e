"""Small campaign specs for the tests: a 120 m one-leg mission (about 90 s simulated) or short time limits."""
from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

# Home at the reference origin; A at 5 m depth; B about 120 m north of it at 8 m (QGC WPL 110, written by hand).
SHORT_MISSION = (
    "QGC WPL 110\n"
    "0\t1\t0\t16\t0\t0\t0\t0\t36.8000000000\t-121.9000000000\t0.000000\t1\n"
    "1\t0\t3\t16\t0\t0\t0\t0\t36.8000000000\t-121.9000000000\t-5.000000\t1\n"
    "2\t0\t3\t16\t0\t0\t0\t0\t36.8010810000\t-121.9000000000\t-8.000000\t1\n"
)


@pytest.fixture
def write_spec(tmp_path: Path):
    """write_spec(body) -> path of a spec file in tmp_path (with short.waypoints beside it)."""
    (tmp_path / "short.waypoints").write_text(SHORT_MISSION)

    def write(body: str, name: str = "spec.toml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(body))
        return path

    return write
