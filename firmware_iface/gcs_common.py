"""What the ground-station protocol machines share: addressing, text notes and STATUSTEXT.

The machines (gcs_mission, gcs_params, gcs_commands) do no I/O. They take a decoded message and the
time, and return a list of what to send: pymavlink message objects, and `TextNote`s (an operator
message with a severity) that the service turns into STATUSTEXT. Keeping notes as data lets the unit
tables check that a refusal names the bad item without decoding STATUSTEXT chunks.
"""
from __future__ import annotations

from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

STATUSTEXT_CHUNK_CHARS = 50       # STATUSTEXT.text is char[50]
STATUSTEXT_MAX_CHUNKS = 4         # longer notes are cut (with "...") so one note never floods a link
SEVERITY_ERROR = mavlink.MAV_SEVERITY_ERROR
SEVERITY_WARNING = mavlink.MAV_SEVERITY_WARNING
SEVERITY_NOTICE = mavlink.MAV_SEVERITY_NOTICE
SEVERITY_INFO = mavlink.MAV_SEVERITY_INFO
SEVERITY_CRITICAL = mavlink.MAV_SEVERITY_CRITICAL


@dataclass(frozen=True, slots=True)
class TextNote:
    """An operator message (becomes STATUSTEXT). `severity` is a MAV_SEVERITY value."""

    severity: int
    text: str


def sender(msg) -> tuple[int, int]:
    """(system id, component id) of the message's sender."""
    return msg.get_srcSystem(), msg.get_srcComponent()


def addressed_to(msg, system_id: int, component_id: int) -> bool:
    """True when `msg` targets us: its target_system is 0 (broadcast) or ours, and its
    target_component (if it has one) is 0 or ours. Messages without target fields are for everyone."""
    target_system = getattr(msg, "target_system", 0)
    target_component = getattr(msg, "target_component", 0)
    return target_system in (0, system_id) and target_component in (0, component_id)


def statustext_messages(severity: int, text: str, chunk_id: int) -> list:
    """STATUSTEXT message(s) for `text`: one message when it fits 50 characters, else MAVLink 2
    chunks (same `id` = `chunk_id`, 1..65535; `chunk_seq` 0, 1, ...; a short last chunk ends the
    text, an exact multiple of 50 gets an empty closing chunk). Non-ASCII characters become '?'
    because receivers decode the field as ASCII/UTF-8 bytes of fixed width."""
    clean = text.encode("ascii", "replace").decode("ascii")
    limit = STATUSTEXT_CHUNK_CHARS * STATUSTEXT_MAX_CHUNKS - 1   # a short last chunk needs no empty closer
    if len(clean) > limit:
        clean = clean[: limit - 3] + "..."
    if len(clean) <= STATUSTEXT_CHUNK_CHARS:
        return [mavlink.MAVLink_statustext_message(severity=severity, text=clean.encode("ascii"), id=0,
                                                   chunk_seq=0)]
    chunks = [clean[i:i + STATUSTEXT_CHUNK_CHARS] for i in range(0, len(clean), STATUSTEXT_CHUNK_CHARS)]
    if len(chunks[-1]) == STATUSTEXT_CHUNK_CHARS:
        chunks.append("")
    return [mavlink.MAVLink_statustext_message(severity=severity, text=chunk.encode("ascii"), id=chunk_id,
                                               chunk_seq=seq)
            for seq, chunk in enumerate(chunks)]


def enum_name(enum: str, value: int) -> str:
    """The common dialect's name of `value` in `enum` (e.g. MAV_MISSION_INVALID_SEQUENCE), or the
    number as text when the dialect does not know it."""
    entry = mavlink.enums.get(enum, {}).get(value)
    return entry.name if entry is not None else str(value)
