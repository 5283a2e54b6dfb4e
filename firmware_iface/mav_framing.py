"""MAVLink 2 framing: cut a byte stream into CRC-checked frames, resynchronising on garbage.

Written here rather than using pymavlink's parser so that every received byte is accounted for
(issue 7 fuzzes this): bytes_in == bytes_in_frames + bytes_discarded + pending_bytes, always.

Frame layout (MAVLink 2): 0xFD, len, incompat_flags, compat_flags, seq, sysid, compid,
msgid (3 bytes LE), payload[len], crc (2 bytes LE), [signature: 13 bytes if incompat bit 0].
The CRC is CRC-16/MCRF4XX over everything after the magic byte up to the payload, plus the
message's CRC_EXTRA byte, so a frame can only be checked when its message id is known.

Resynchronisation: a candidate that fails any check gives up only its magic byte and the scan
restarts one byte later, so a false 0xFD in garbage or in a corrupted frame never swallows the
genuine frame behind it. When a candidate is still incomplete, a complete valid frame found
further on in the buffer proves the candidate false (a frame that lost bytes on the wire), so it is
abandoned at once instead of holding the good frame hostage until more bytes arrive.
"""
from __future__ import annotations

import struct
from collections.abc import Mapping
from dataclasses import asdict, dataclass

try:
    from fastcrc.crc16 import mcrf4xx as _mcrf4xx
except ImportError:  # pure-Python fallback with the same result, just slower
    _mcrf4xx = None

MAGIC_V2 = 0xFD
HEADER_LEN = 10
CRC_LEN = 2
SIGNATURE_LEN = 13
IFLAG_SIGNED = 0x01


def crc16_mcrf4xx(data: bytes, crc: int = 0xFFFF) -> int:
    """CRC-16/MCRF4XX (MAVLink's "X.25" checksum) of `data`, continuing from `crc`."""
    if _mcrf4xx is not None:
        return _mcrf4xx(bytes(data), crc)
    for byte in data:
        tmp = byte ^ (crc & 0xFF)
        tmp = (tmp ^ (tmp << 4)) & 0xFF
        crc = ((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4)) & 0xFFFF
    return crc


@dataclass(frozen=True, slots=True)
class FrameHeader:
    """The fields of a MAVLink 2 header a receiver needs to route or refuse a frame."""

    payload_len: int
    incompat_flags: int
    compat_flags: int
    seq: int
    system_id: int
    component_id: int
    msg_id: int

    @property
    def signed(self) -> bool:
        return bool(self.incompat_flags & IFLAG_SIGNED)


_HEADER = struct.Struct("<BBBBBBBHB")


def parse_header(frame: bytes) -> FrameHeader:
    """Header of a frame that starts with the magic byte and holds at least HEADER_LEN bytes."""
    _, plen, incompat, compat, seq, sysid, compid, id_low, id_high = _HEADER.unpack_from(frame, 0)
    return FrameHeader(plen, incompat, compat, seq, sysid, compid, id_low | (id_high << 16))


@dataclass(slots=True)
class FramerCounters:
    """What the framer did with every byte it was fed."""

    bytes_in: int = 0
    frames_ok: int = 0
    bytes_in_frames: int = 0
    bytes_discarded: int = 0
    bad_crc: int = 0
    bad_incompat_flags: int = 0
    unknown_msg_id: int = 0
    abandoned_partial: int = 0

    def as_dict(self) -> dict:
        return asdict(self)


class Mav2Framer:
    """Incremental MAVLink 2 frame extractor.

    `crc_extras` maps message id -> CRC_EXTRA (from the dialect). `feed(data)` returns the frames
    completed by `data`, each as bytes from the magic byte to the end of the CRC (or signature).
    MAVLink 1 frames (0xFE) are not accepted on this link and are discarded as garbage.
    """

    def __init__(self, crc_extras: Mapping[int, int]) -> None:
        self._crc_extras = dict(crc_extras)
        self._buf = bytearray()
        self.counters = FramerCounters()

    @property
    def pending_bytes(self) -> int:
        """Bytes held while waiting for the rest of a candidate frame (never more than a frame)."""
        return len(self._buf)

    def reset(self) -> None:
        """Drop the pending bytes (counted as discarded), e.g. after a link was reopened."""
        self.counters.bytes_discarded += len(self._buf)
        self._buf.clear()

    def feed(self, data: bytes) -> list[bytes]:
        """Add received bytes; return the complete, CRC-valid frames they finish, in order."""
        self.counters.bytes_in += len(data)
        buf = self._buf
        buf += data
        frames: list[bytes] = []
        i = 0
        counters = self.counters
        while True:
            j = buf.find(MAGIC_V2, i)
            if j < 0:
                counters.bytes_discarded += len(buf) - i
                i = len(buf)
                break
            counters.bytes_discarded += j - i
            i = j
            verdict, total = self._check(buf, i)
            if verdict == "ok":
                frames.append(bytes(buf[i:i + total]))
                counters.frames_ok += 1
                counters.bytes_in_frames += total
                i += total
            elif verdict == "incomplete":
                later = self._find_complete_frame_after(buf, i)
                if later < 0:
                    break
                counters.abandoned_partial += 1
                counters.bytes_discarded += later - i
                i = later
            else:
                if verdict == "bad_crc":
                    counters.bad_crc += 1
                elif verdict == "bad_incompat_flags":
                    counters.bad_incompat_flags += 1
                else:
                    counters.unknown_msg_id += 1
                counters.bytes_discarded += 1
                i += 1
        del buf[:i]
        return frames

    def _check(self, buf: bytearray, i: int) -> tuple[str, int]:
        """Verdict on the candidate at buf[i] (a magic byte) and its total length when known."""
        available = len(buf) - i
        if available < 3:
            return "incomplete", 0
        plen = buf[i + 1]
        incompat = buf[i + 2]
        if incompat & ~IFLAG_SIGNED:
            return "bad_incompat_flags", 0
        total = HEADER_LEN + plen + CRC_LEN + (SIGNATURE_LEN if incompat & IFLAG_SIGNED else 0)
        if available < HEADER_LEN:
            return "incomplete", total
        msg_id = buf[i + 7] | (buf[i + 8] << 8) | (buf[i + 9] << 16)
        crc_extra = self._crc_extras.get(msg_id)
        if crc_extra is None:
            return "unknown_msg_id", total
        if available < HEADER_LEN + plen + CRC_LEN:
            return "incomplete", total
        crc_end = i + HEADER_LEN + plen
        crc = crc16_mcrf4xx(buf[i + 1:crc_end])
        crc = crc16_mcrf4xx(bytes((crc_extra,)), crc)
        if crc != (buf[crc_end] | (buf[crc_end + 1] << 8)):
            return "bad_crc", total
        if available < total:
            return "incomplete", total
        return "ok", total

    def _find_complete_frame_after(self, buf: bytearray, i: int) -> int:
        """Index of the first complete valid frame starting after buf[i], or -1."""
        k = buf.find(MAGIC_V2, i + 1)
        while k >= 0:
            if self._check(buf, k)[0] == "ok":
                return k
            k = buf.find(MAGIC_V2, k + 1)
        return -1
