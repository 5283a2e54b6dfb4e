"""The shipped campaign specs load, and the robustness spec covers what it promises."""
from __future__ import annotations

from pathlib import Path

import pytest

from hil_sim.campaign.cases import expand
from hil_sim.campaign.spec import load_spec

CAMPAIGNS = Path(__file__).resolve().parents[2] / "hil_sim" / "campaigns"


@pytest.mark.parametrize("path", sorted(CAMPAIGNS.glob("*.toml")), ids=lambda p: p.name)
def test_shipped_spec_expands(path):
    cases = expand(load_spec(path))
    assert cases and all(Path(c.mission_path).is_file() for c in cases)


def test_robustness_spec_is_the_promised_sweep():
    cases = expand(load_spec(CAMPAIGNS / "robustness.toml"))
    assert len(cases) >= 100
    assert {c.current_kn for c in cases} == {0.0, 1.0, 2.0}
    assert len({c.current_toward_deg for c in cases}) == 8
    assert min(c.cruise_m_s for c in cases) == 1.0 and max(c.cruise_m_s for c in cases) == 1.8
    assert {c.model_error_pct for c in cases} == {20.0}
    assert {c.mission for c in cases} == {"scenario"} and all(c.mission_path.endswith("paper.waypoints") for c in cases)
