"""Frame filters for `MavEndpoint(frame_filter=...)`: a system-id allow-list, and chaining.

A frame filter is `filter(header, frame) -> reason | None`, called for every CRC-valid inbound frame
before it is decoded; a reason refuses the frame and the endpoint counts it under
`counters.refused[reason]`. `add_frame_filter` puts several on one endpoint (first refusal wins,
in the order they were added), so a sysid allow-list and signature verification can share a link.

    allow = attach_sysid_allowlist(gcs_endpoint, "255,250-254")   # --gcs-sysids 255,250-254
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from firmware_iface.mav_framing import FrameHeader

REASON_SYSID = "sysid_not_allowed"


class _FilterChain:
    """Several frame filters run in order; the first reason given refuses the frame."""

    def __init__(self, filters: list) -> None:
        self.filters = filters

    def __call__(self, header: FrameHeader, frame: bytes) -> str | None:
        for frame_filter in self.filters:
            reason = frame_filter(header, frame)
            if reason is not None:
                return reason
        return None

    def __repr__(self) -> str:
        return f"<frame filters {self.filters!r}>"


def add_frame_filter(endpoint, frame_filter) -> None:
    """Install `frame_filter` on `endpoint` after any filter it already has."""
    current = endpoint.frame_filter
    if current is None:
        endpoint.frame_filter = frame_filter
    elif isinstance(current, _FilterChain):
        current.filters.append(frame_filter)
    else:
        endpoint.frame_filter = _FilterChain([current, frame_filter])


def _parse_sysid(text: str, item: str) -> int:
    item = item.strip()
    if not item.isdigit():
        raise ValueError(f"bad system-id list {text!r}: {item!r} is not a system id 1..255")
    value = int(item)
    if not 1 <= value <= 255:
        note = " (0 is the broadcast address, never a sender)" if value == 0 else ""
        raise ValueError(f"bad system-id list {text!r}: {value} is not a system id 1..255{note}")
    return value


@dataclass
class SysidAllowList:
    """Accept frames only from the listed system ids; refusals are counted per sysid."""

    allowed: frozenset
    accepted: int = 0
    refused_by_sysid: Counter = field(default_factory=Counter)

    def __post_init__(self) -> None:
        if not self.allowed:
            raise ValueError("a system-id allow-list needs at least one id")
        for value in self.allowed:
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 255:
                raise ValueError(f"system id {value!r} is not an integer 1..255")
        self.allowed = frozenset(self.allowed)

    @classmethod
    def parse(cls, text: str) -> SysidAllowList:
        """`"255,250-254"` -> the allow-list {250..255}; ValueError naming the bad item."""
        if not isinstance(text, str) or not text.strip():
            raise ValueError(f"bad system-id list {text!r}: empty")
        allowed: set[int] = set()
        for item in text.split(","):
            low_text, dash, high_text = item.partition("-")
            low = _parse_sysid(text, low_text)
            high = _parse_sysid(text, high_text) if dash else low
            if high < low:
                raise ValueError(f"bad system-id list {text!r}: range {item.strip()!r} runs backwards")
            allowed.update(range(low, high + 1))
        return cls(allowed=frozenset(allowed))

    def to_text(self) -> str:
        """The list in `parse` syntax, as compact ranges ("250-255")."""
        ids = sorted(self.allowed)
        runs, start, prev = [], ids[0], ids[0]
        for cur in ids[1:] + [None]:
            if cur is not None and cur == prev + 1:
                prev = cur
                continue
            runs.append(str(start) if start == prev else f"{start}-{prev}")
            start = prev = cur
        return ",".join(runs)

    def __call__(self, header: FrameHeader, frame: bytes) -> str | None:
        if header.system_id in self.allowed:
            self.accepted += 1
            return None
        self.refused_by_sysid[header.system_id] += 1
        return REASON_SYSID

    @property
    def refused_total(self) -> int:
        return sum(self.refused_by_sysid.values())

    def stats(self) -> dict:
        return {"allowed": self.to_text(), "accepted": self.accepted,
                "refused_by_sysid": {str(k): v for k, v in sorted(self.refused_by_sysid.items())}}


def attach_sysid_allowlist(endpoint, text: str | None) -> SysidAllowList | None:
    """The `--gcs-sysids` factory: parse `text` and install it on `endpoint`; None when text is
    None or empty (no filtering). ValueError naming the bad item."""
    if text is None or not text.strip():
        return None
    allow = SysidAllowList.parse(text)
    add_frame_filter(endpoint, allow)
    return allow
