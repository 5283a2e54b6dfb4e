"""docs/ground-station.md carries the generated parameter and rate tables exactly, and names every ACK code
the mission protocol can send."""
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.gcs_param_doc import (PARAM_BEGIN, PARAM_END, RATE_BEGIN, RATE_END, param_table_markdown,
                                          rate_table_markdown)

DOC = Path(__file__).resolve().parents[2] / "docs" / "ground-station.md"


def _between(text: str, begin: str, end: str) -> str:
    assert begin in text and end in text, f"markers {begin!r} / {end!r} missing from {DOC.name}"
    return text.split(begin, 1)[1].split(end, 1)[0].strip()


def test_the_parameter_table_in_the_doc_is_the_generated_one():
    assert _between(DOC.read_text(), PARAM_BEGIN, PARAM_END) == param_table_markdown()


def test_the_rate_table_in_the_doc_is_the_generated_one():
    assert _between(DOC.read_text(), RATE_BEGIN, RATE_END) == rate_table_markdown()


def test_every_mission_result_the_protocol_uses_is_documented():
    text = DOC.read_text()
    for code in ("ACCEPTED", "ERROR", "UNSUPPORTED_FRAME", "UNSUPPORTED", "NO_SPACE", "INVALID", "INVALID_PARAM1",
                 "INVALID_PARAM5_X", "INVALID_PARAM6_Y", "INVALID_PARAM7", "INVALID_SEQUENCE", "DENIED",
                 "OPERATION_CANCELLED"):
        assert f"MAV_MISSION_{code}" in text, code
        assert hasattr(mavlink, f"MAV_MISSION_{code}")
