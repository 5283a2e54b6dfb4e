"""MAVLink 2 framing and the endpoint's parser: resynchronisation, counting, never raising."""
import random

from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.codec import CRC_EXTRAS, MavEndpoint
from firmware_iface.hil_messages import (
    AutopilotMode,
    autopilot_heartbeat,
    odometry_from_snapshot,
    simulator_heartbeat,
)
from firmware_iface.links_memory import memory_pair
from firmware_iface.mav_framing import Mav2Framer, crc16_mcrf4xx
from link_helpers import FakeSnapshot


def frames_of(*messages, system_id=1, component_id=1):
    packer = MavEndpoint(memory_pair()[0], system_id, component_id)
    return [packer.encode(m) for m in messages]


HEARTBEAT, ODOMETRY = frames_of(autopilot_heartbeat(AutopilotMode.MISSION, armed=True),
                                odometry_from_snapshot(FakeSnapshot(), session=3))


def accounting_holds(framer):
    c = framer.counters
    return c.bytes_in == c.bytes_in_frames + c.bytes_discarded + framer.pending_bytes


def test_crc_matches_the_mavlink_reference_check_value():
    # CRC-16/MCRF4XX of "123456789" is 0x6F91 (the catalogued check value).
    assert crc16_mcrf4xx(b"123456789") == 0x6F91


def test_garbage_between_frames_is_discarded_and_counted_exactly():
    garbage = [b"\x00\x01\x02", b"hello world", bytes(range(0x10, 0x60))]
    stream = garbage[0] + HEARTBEAT + garbage[1] + ODOMETRY + garbage[2] + HEARTBEAT
    framer = Mav2Framer(CRC_EXTRAS)
    assert framer.feed(stream) == [HEARTBEAT, ODOMETRY, HEARTBEAT]
    assert framer.counters.bytes_discarded == sum(len(g) for g in garbage)
    assert framer.counters.frames_ok == 3
    assert accounting_holds(framer)


def test_a_frame_fed_one_byte_at_a_time_comes_out_once_whole():
    framer = Mav2Framer(CRC_EXTRAS)
    out = []
    for i in range(len(ODOMETRY)):
        out += framer.feed(ODOMETRY[i:i + 1])
    assert out == [ODOMETRY]
    assert framer.counters.bytes_discarded == 0 and framer.pending_bytes == 0


def test_a_false_magic_byte_in_garbage_does_not_swallow_the_next_frame():
    # 0xFD followed by a length that claims most of the following real frame.
    false_start = bytes([0xFD, 200, 0, 0, 0, 1, 1, 0, 0, 0])
    framer = Mav2Framer(CRC_EXTRAS)
    assert framer.feed(false_start + HEARTBEAT) == [HEARTBEAT]
    assert framer.counters.abandoned_partial == 1
    assert framer.counters.bytes_discarded == len(false_start)
    assert accounting_holds(framer)


def test_a_frame_that_lost_bytes_on_the_line_costs_only_itself():
    damaged = ODOMETRY[:100] + ODOMETRY[140:]        # 40 bytes dropped by a serial line
    framer = Mav2Framer(CRC_EXTRAS)
    assert framer.feed(damaged + HEARTBEAT + HEARTBEAT) == [HEARTBEAT, HEARTBEAT]
    assert framer.counters.bytes_discarded == len(damaged)


def test_a_corrupted_frame_is_a_bad_crc_and_the_following_frame_survives():
    corrupted = bytearray(ODOMETRY)
    corrupted[50] ^= 0xFF
    framer = Mav2Framer(CRC_EXTRAS)
    assert framer.feed(bytes(corrupted) + HEARTBEAT) == [HEARTBEAT]
    assert framer.counters.bad_crc >= 1
    assert framer.counters.bytes_discarded == len(corrupted)


def test_an_unknown_message_id_is_counted_and_skipped():
    unknown = bytearray(HEARTBEAT)
    unknown[7:10] = (0xFFFFFF).to_bytes(3, "little")
    framer = Mav2Framer(CRC_EXTRAS)
    assert framer.feed(bytes(unknown) + HEARTBEAT) == [HEARTBEAT]
    assert framer.counters.unknown_msg_id == 1
    assert accounting_holds(framer)


def test_unsupported_incompat_flags_are_refused():
    odd = bytearray(HEARTBEAT)
    odd[2] = 0x02
    framer = Mav2Framer(CRC_EXTRAS)
    assert framer.feed(bytes(odd) + HEARTBEAT) == [HEARTBEAT]
    assert framer.counters.bad_incompat_flags == 1


def test_mavlink1_frames_are_not_accepted_and_their_bytes_are_counted():
    v1 = mavlink.MAVLink_heartbeat_message(12, 0, 0, 0, 3, 3).pack(
        mavlink.MAVLink(None, 1, 1), force_mavlink1=True)
    framer = Mav2Framer(CRC_EXTRAS)
    assert framer.feed(v1 + HEARTBEAT) == [HEARTBEAT]
    assert framer.counters.bytes_discarded == len(v1)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.one_of(st.binary(max_size=40), st.sampled_from(["HB", "OD"])), max_size=12),
       st.integers(min_value=1, max_value=64))
def test_any_mix_of_garbage_and_frames_yields_every_frame_and_accounts_for_every_byte(pieces, chunk):
    stream, expected = b"", []
    for piece in pieces:
        if piece == "HB":
            stream += HEARTBEAT
            expected.append(HEARTBEAT)
        elif piece == "OD":
            stream += ODOMETRY
            expected.append(ODOMETRY)
        else:
            stream += piece
    framer = Mav2Framer(CRC_EXTRAS)
    out = []
    for i in range(0, len(stream), chunk):
        out += framer.feed(stream[i:i + chunk])
    out += framer.feed(HEARTBEAT)   # flushes any garbage candidate left pending at the end
    assert out[:len(expected)] == expected
    assert accounting_holds(framer)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=600))
def test_endpoint_never_raises_on_random_bytes_and_counts_them(noise):
    sender, receiver = memory_pair()
    endpoint = MavEndpoint(receiver, 1, 1)
    sender.send_bytes(noise)
    endpoint.poll()
    assert endpoint.counters.parser_exceptions == 0
    assert accounting_holds(endpoint.framer)


def test_endpoint_never_raises_on_mutated_valid_frames():
    rng = random.Random(20240607)
    sender, receiver = memory_pair()
    endpoint = MavEndpoint(receiver, 1, 1)
    delivered = 0
    for _ in range(2000):
        frame = bytearray(rng.choice((HEARTBEAT, ODOMETRY)))
        for _ in range(rng.randint(1, 4)):
            frame[rng.randrange(len(frame))] = rng.randrange(256)
        sender.send_bytes(bytes(frame) + HEARTBEAT)
        delivered += sum(1 for m in endpoint.poll() if m.get_type() == "HEARTBEAT")
    assert endpoint.counters.parser_exceptions == 0
    assert delivered >= 2000          # every clean HEARTBEAT behind a mutated frame got through
    assert accounting_holds(endpoint.framer)


def test_frame_filter_seam_refuses_and_counts():
    sender_link, receiver_link = memory_pair()
    sender = MavEndpoint(sender_link, 7, 1)
    only_system_1 = lambda header, frame: None if header.system_id == 1 else "system_id_not_allowed"
    receiver = MavEndpoint(receiver_link, 1, 1, frame_filter=only_system_1)
    sender.send(simulator_heartbeat(lockstep=False, running=True))
    assert receiver.poll() == []
    assert receiver.counters.refused == {"system_id_not_allowed": 1}


def test_signed_frames_are_framed_with_their_signature_and_seen_by_the_filter():
    sender_link, receiver_link = memory_pair()
    sender = MavEndpoint(sender_link, 1, 25)
    sender.tx_mav.signing.secret_key = bytes(32)
    sender.tx_mav.signing.sign_outgoing = True
    seen = []
    receiver = MavEndpoint(receiver_link, 1, 1, frame_filter=lambda h, f: seen.append((h.signed, len(f))))
    message = simulator_heartbeat(lockstep=False, running=True)
    sender.send(message)
    assert [m.get_type() for m in receiver.poll()] == ["HEARTBEAT"]
    assert seen == [(True, 21 + 13)]


def test_frame_tap_sees_frames_both_ways():
    a_link, b_link = memory_pair()
    tapped = []
    a = MavEndpoint(a_link, 1, 1, frame_tap=lambda d, f: tapped.append((d, len(f))))
    b = MavEndpoint(b_link, 1, 25)
    a.send(autopilot_heartbeat(AutopilotMode.STANDBY, armed=False))
    b.send(simulator_heartbeat(lockstep=True, running=False))
    a.poll()
    assert tapped == [("out", 21), ("in", 21)]


def test_sequence_gaps_are_counted_as_lost_frames():
    a_link, b_link = memory_pair()
    sender, receiver = MavEndpoint(a_link, 1, 1), MavEndpoint(b_link, 1, 25)
    frames = [sender.encode(simulator_heartbeat(lockstep=True, running=True)) for _ in range(5)]
    a_link.send_bytes(frames[0] + frames[1] + frames[4])    # frames 2 and 3 lost
    assert len(receiver.poll()) == 3
    assert receiver.counters.seq_lost == 2


def test_pure_python_crc_fallback_agrees_with_the_fast_one(monkeypatch):
    import firmware_iface.mav_framing as framing

    data = ODOMETRY[1:] + HEARTBEAT
    fast = framing.crc16_mcrf4xx(data, 0x1234)
    monkeypatch.setattr(framing, "_mcrf4xx", None)
    assert framing.crc16_mcrf4xx(data, 0x1234) == fast
