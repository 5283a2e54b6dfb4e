"""A MAVLink 2 endpoint over a Link, using pymavlink's generated `common` dialect (v2.0).

    endpoint = MavEndpoint(open_link("udpin:0.0.0.0:14560"), system_id=1, component_id=1)
    endpoint.send(msg)
    for msg in endpoint.poll(): ...

Framing is our own (`mav_framing`), so every byte is counted; decoding the payload of a checked
frame is pymavlink's. Nothing the peer sends can raise out of `poll`: whatever fails is counted.

Hooks, each used by the module named:
- `frame_filter(header, frame) -> str | None`: called for every CRC-valid inbound frame before it is
  decoded; a returned string refuses the frame and is counted under `refused[reason]` (signature
  check: firmware_iface.signing; system-id allow-list: firmware_iface.frame_filters).
- outbound signing: `endpoint.tx_mav.signing` is pymavlink's signing state for frames we send
  (the receive side never uses pymavlink's signature check: that is the frame filter's job).
- `frame_tap(direction, frame)`: sees every sent frame ("out") and every accepted frame ("in")
  (the .tlog writer, firmware_iface.tlog).
- the Link can be wrapped without touching this class (fault injection, firmware_iface.fault_injection).
"""
from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.links import Link
from firmware_iface.mav_framing import FrameHeader, Mav2Framer, parse_header

FrameFilter = Callable[[FrameHeader, bytes], "str | None"]
FrameTap = Callable[[str, bytes], None]

CRC_EXTRAS = {msg_id: cls.crc_extra for msg_id, cls in mavlink.mavlink_map.items()}
# Bounded drain per poll, so a flooding peer cannot hold the caller inside poll() forever.
MAX_READS_PER_POLL = 64


class _NullFile:
    """pymavlink's MAVLink object wants a file; we write frames to the Link ourselves."""

    def write(self, data: bytes) -> None:  # pragma: no cover - never called
        raise AssertionError("MavEndpoint writes through its Link")


@dataclass(slots=True)
class EndpointCounters:
    """Message-level counts of one endpoint (byte-level ones are in the framer and the link)."""

    msgs_in: Counter = field(default_factory=Counter)
    msgs_out: Counter = field(default_factory=Counter)
    refused: Counter = field(default_factory=Counter)
    decode_errors: int = 0
    parser_exceptions: int = 0
    seq_lost: int = 0
    seq_out_of_order: int = 0
    last_error: str = ""


class MavEndpoint:
    """Send and receive common-dialect MAVLink 2 messages as (`system_id`, `component_id`)."""

    def __init__(self, link: Link, system_id: int, component_id: int, *,
                 frame_filter: FrameFilter | None = None, frame_tap: FrameTap | None = None) -> None:
        for name, value in (("system_id", system_id), ("component_id", component_id)):
            if not isinstance(value, int) or not 1 <= value <= 255:
                raise ValueError(f"{name} must be an integer 1..255, got {value!r}")
        self.link = link
        self.system_id = system_id
        self.component_id = component_id
        self.frame_filter = frame_filter
        self.frame_tap = frame_tap
        self.tx_mav = mavlink.MAVLink(_NullFile(), srcSystem=system_id, srcComponent=component_id)
        self._rx_mav = mavlink.MAVLink(_NullFile(), srcSystem=system_id, srcComponent=component_id)
        self.framer = Mav2Framer(CRC_EXTRAS)
        self.counters = EndpointCounters()
        self._last_seq: dict[tuple[int, int], int] = {}

    # --- sending ---------------------------------------------------------------------------------
    def encode(self, msg: mavlink.MAVLink_message) -> bytes:
        """The frame `send` would put on the wire for `msg` (advances the sequence number)."""
        frame = msg.pack(self.tx_mav)
        self.tx_mav.seq = (self.tx_mav.seq + 1) % 256
        return frame

    def send(self, msg: mavlink.MAVLink_message) -> None:
        """Encode and send one message. A field that does not fit its wire type raises (a bug in
        the caller); transport errors are counted by the link."""
        frame = self.encode(msg)
        self.link.send_bytes(frame)
        self.counters.msgs_out[msg.get_type()] += 1
        if self.frame_tap is not None:
            self.frame_tap("out", frame)

    # --- receiving -------------------------------------------------------------------------------
    def poll(self) -> list[mavlink.MAVLink_message]:
        """Every message completed by the bytes readable now, in arrival order; never blocks."""
        messages: list[mavlink.MAVLink_message] = []
        for _ in range(MAX_READS_PER_POLL):
            data = self.link.recv_bytes()
            if not data:
                break
            self.feed(data, messages)
        return messages

    def wait(self, timeout_s: float) -> list[mavlink.MAVLink_message]:
        """Block up to `timeout_s` seconds for data, then `poll`."""
        self.link.wait_readable(timeout_s)
        return self.poll()

    def feed(self, data: bytes, into: list | None = None) -> list[mavlink.MAVLink_message]:
        """Parse bytes obtained elsewhere (a log, a test); appends to and returns `into`."""
        messages = [] if into is None else into
        try:
            frames = self.framer.feed(data)
        except Exception as exc:  # a framer bug must not take the firmware down: count, resync
            self.counters.parser_exceptions += 1
            self.counters.last_error = f"framer: {exc!r}"
            self.framer.reset()
            return messages
        for frame in frames:
            msg = self._decode(frame)
            if msg is not None:
                messages.append(msg)
        return messages

    def _decode(self, frame: bytes) -> mavlink.MAVLink_message | None:
        try:
            header = parse_header(frame)
            if self.frame_filter is not None:
                reason = self.frame_filter(header, frame)
                if reason is not None:
                    self.counters.refused[reason] += 1
                    return None
            msg = self._rx_mav.decode(bytearray(frame))
        except mavlink.MAVError as exc:
            self.counters.decode_errors += 1
            self.counters.last_error = f"decode: {exc}"
            return None
        except Exception as exc:  # hostile payloads must never escape as exceptions
            self.counters.parser_exceptions += 1
            self.counters.last_error = f"decode: {exc!r}"
            return None
        self._track_sequence(header)
        self.counters.msgs_in[msg.get_type()] += 1
        if self.frame_tap is not None:
            self.frame_tap("in", frame)
        return msg

    def _track_sequence(self, header: FrameHeader) -> None:
        key = (header.system_id, header.component_id)
        last = self._last_seq.get(key)
        self._last_seq[key] = header.seq
        if last is None:
            return
        gap = (header.seq - last - 1) % 256
        if gap < 128:
            self.counters.seq_lost += gap
        else:  # a step backwards: duplicate, reordering, or the sender restarted
            self.counters.seq_out_of_order += 1

    # --- reporting -------------------------------------------------------------------------------
    def stats(self) -> dict:
        """All counters of the endpoint, its framer and its link, as plain JSON-able values."""
        framer = self.framer.counters
        return {
            "url": self.link.url,
            "msgs_in": dict(self.counters.msgs_in),
            "msgs_out": dict(self.counters.msgs_out),
            "bad_crc": framer.bad_crc,
            "bad_frames": framer.bad_incompat_flags + framer.abandoned_partial + self.counters.decode_errors,
            "unknown_msg_id": framer.unknown_msg_id,
            "bytes_discarded": framer.bytes_discarded,
            "refused": dict(self.counters.refused),
            "decode_errors": self.counters.decode_errors,
            "parser_exceptions": self.counters.parser_exceptions,
            "seq_lost": self.counters.seq_lost,
            "seq_out_of_order": self.counters.seq_out_of_order,
            "framer": framer.as_dict(),
            "link": self.link.counters.as_dict(),
        }
