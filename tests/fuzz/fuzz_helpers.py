"""Shared pieces of the fuzz tests: the settings profile, the case counter, frame builders.

FUZZ_EXAMPLES=N sets the examples per property for a long run (and lets hypothesis explore new
cases each time); the default keeps tests/fuzz under ~40 s on the shared machine and is
derandomized, so a red CI run is reproducible.
"""
from __future__ import annotations

import os
from collections import Counter

from hypothesis import HealthCheck, settings

from firmware_iface.codec import CRC_EXTRAS, MavEndpoint
from firmware_iface.links_memory import memory_pair
from firmware_iface.mav_framing import crc16_mcrf4xx

DEFAULT_EXAMPLES = 700
_requested = os.environ.get("FUZZ_EXAMPLES", "").strip()
EXPLORING = _requested.isdigit() and int(_requested) > 0
EXAMPLES = int(_requested) if EXPLORING else DEFAULT_EXAMPLES

settings.register_profile(
    "fuzz", max_examples=EXAMPLES, deadline=None, database=None, derandomize=not EXPLORING,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])
FUZZ = settings.get_profile("fuzz")

CASES: Counter = Counter()


def count_case(name: str, n: int = 1) -> None:
    """`n` more cases of property `name` (conftest prints the table at the end of the session)."""
    CASES[name] += n


def endpoint(system_id: int = 1, component_id: int = 1, **kwargs) -> MavEndpoint:
    return MavEndpoint(memory_pair()[0], system_id, component_id, **kwargs)


def v2_frame(msg_id: int, payload: bytes, *, seq: int = 0, sysid: int = 1, compid: int = 1,
             crc_extra: int | None = None, signed: bool = False, signature: bytes = b"") -> bytes:
    """A MAVLink 2 frame with a CORRECT CRC for `msg_id` (or the CRC_EXTRA given), any payload."""
    flags = 1 if signed else 0
    header = bytes([0xFD, len(payload), flags, 0, seq & 0xFF, sysid, compid,
                    msg_id & 0xFF, (msg_id >> 8) & 0xFF, (msg_id >> 16) & 0xFF])
    extra = CRC_EXTRAS.get(msg_id, 0) if crc_extra is None else crc_extra
    crc = crc16_mcrf4xx(bytes([extra]), crc16_mcrf4xx(header[1:] + payload))
    return header + payload + crc.to_bytes(2, "little") + (signature if signed else b"")


def v1_frame(msg_id: int, payload: bytes, seq: int = 0) -> bytes:
    """A MAVLink 1 frame (0xFE) with its CRC: this link must discard it as garbage."""
    header = bytes([0xFE, len(payload), seq & 0xFF, 1, 1, msg_id & 0xFF])
    crc = crc16_mcrf4xx(bytes([CRC_EXTRAS.get(msg_id, 0)]), crc16_mcrf4xx(header[1:] + payload))
    return header + payload + crc.to_bytes(2, "little")


def endpoint_accounts_for_every_frame(ep: MavEndpoint) -> bool:
    """frames cut by the framer == accepted + refused by reason + decode errors + parser exceptions."""
    c = ep.counters
    return ep.framer.counters.frames_ok == (sum(c.msgs_in.values()) + sum(c.refused.values())
                                            + c.decode_errors + c.parser_exceptions)


def framer_accounts_for_every_byte(framer) -> bool:
    c = framer.counters
    return c.bytes_in == c.bytes_in_frames + c.bytes_discarded + framer.pending_bytes
