"""MAVLink FTP (FILE_TRANSFER_PROTOCOL) refused at once: every request is answered with a NAK.

The vehicle has no file system to serve. MAVProxy tries parameter FTP whatever the capability bits say
(AUTOPILOT_VERSION does not declare MAV_PROTOCOL_CAPABILITY_FTP); silence costs it a second per retry
before it falls back to PARAM_REQUEST_LIST, a NAK makes it fall back at once.

Payload (mavlink.io's FTP page): seq uint16, session uint8, opcode uint8, size uint8, req_opcode uint8,
burst_complete uint8, padding uint8, offset uint32, then data. The NAK: seq = the request's seq + 1, the
same session, opcode 129 (NAK), size 1, req_opcode = the request's opcode, data[0] = the error code:
UnknownCommand (7) for every request, as the spec defines it for an operation the server does not
implement. A NAK is never answered (that would loop between two servers); a payload shorter than the
header is counted and dropped.
"""
from __future__ import annotations

import struct
from collections import Counter

from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.gcs_common import sender

FTP_MESSAGES = frozenset(("FILE_TRANSFER_PROTOCOL",))
OPCODE_ACK = 128
OPCODE_NAK = 129
ERROR_UNKNOWN_COMMAND = 7
HEADER = struct.Struct("<HBBBBBBI")
PAYLOAD_BYTES = 251


def nak_for(msg) -> tuple[object | None, str | None]:
    """(FILE_TRANSFER_PROTOCOL NAK to the sender, None) for a request, or (None, reason) when nothing is
    to be answered ("short_payload", "reply_not_request")."""
    payload = bytes(msg.payload)
    if len(payload) < HEADER.size:
        return None, "short_payload"
    seq, session, opcode, _size, _req, _burst, _pad, _offset = HEADER.unpack_from(payload)
    if opcode in (OPCODE_ACK, OPCODE_NAK):
        return None, "reply_not_request"
    body = HEADER.pack((seq + 1) & 0xFFFF, session, OPCODE_NAK, 1, opcode, 0, 0, 0) + bytes([ERROR_UNKNOWN_COMMAND])
    peer = sender(msg)
    reply = mavlink.MAVLink_file_transfer_protocol_message(
        target_network=0, target_system=peer[0], target_component=peer[1],
        payload=list(body.ljust(PAYLOAD_BYTES, b"\0")))
    return reply, None


class FtpRefuser:
    """The FTP "machine" of the service: `handle(msg, now_us)` -> [NAK] or [] (counted)."""

    def __init__(self) -> None:
        self.counters: Counter = Counter()
        self.refused: Counter = Counter()

    def handle(self, msg, now_us: int) -> list:
        reply, reason = nak_for(msg)
        if reply is None:
            self.refused[reason] += 1
            return []
        self.counters["naks_sent"] += 1
        return [reply]
