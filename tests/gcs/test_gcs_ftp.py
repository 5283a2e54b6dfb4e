"""FILE_TRANSFER_PROTOCOL: every request refused at once with a NAK (opcode 129, UnknownCommand)."""
import struct

from gcs_helpers import Bench, decoded
from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.gcs_ftp import ERROR_UNKNOWN_COMMAND, HEADER, OPCODE_NAK, nak_for

OPEN_FILE_RO = 4


def request(seq, session, opcode, size=0, data=b""):
    body = HEADER.pack(seq, session, opcode, size, 0, 0, 0, 0) + data
    return mavlink.MAVLink_file_transfer_protocol_message(0, 1, 1, list(body.ljust(251, b"\0")))


def test_a_request_gets_a_nak_naming_its_opcode_with_the_next_sequence_number():
    reply, reason = nak_for(decoded(request(41, 7, OPEN_FILE_RO, 26, b"@PARAM/param.pck")))
    assert reason is None and (reply.target_system, reply.target_component) == (255, 190)
    seq, session, opcode, size, req_opcode = struct.unpack_from("<HBBBB", bytes(reply.payload))
    assert (seq, session, opcode, size, req_opcode) == (42, 7, OPCODE_NAK, 1, OPEN_FILE_RO)
    assert bytes(reply.payload)[HEADER.size] == ERROR_UNKNOWN_COMMAND


def test_a_reply_is_never_answered_and_the_sequence_number_wraps():
    assert nak_for(decoded(request(1, 0, OPCODE_NAK)))[1] == "reply_not_request"
    reply, _ = nak_for(decoded(request(65535, 0, 1)))
    assert struct.unpack_from("<H", bytes(reply.payload))[0] == 0


def test_the_service_answers_ftp_on_the_link_and_counts_it():
    bench = Bench.make()
    replies = bench.exchange(request(3, 0, OPEN_FILE_RO))
    assert [m.get_type() for m in replies if m.get_type() == "FILE_TRANSFER_PROTOCOL"] == ["FILE_TRANSFER_PROTOCOL"]
    assert bench.service.stats()["ftp"] == {"naks_sent": 1}
