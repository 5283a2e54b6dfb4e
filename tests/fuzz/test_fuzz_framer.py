"""Fuzzing the MAVLink framer and endpoint: random bytes, and valid frames mutated every way a
wire or an attacker can. Properties: nothing escapes, no internal exception is even caught, and
the counters account for every byte and every frame."""
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.codec import CRC_EXTRAS
from firmware_iface.hil_messages import (
    AutopilotMode,
    actuator_controls_from_command,
    autopilot_heartbeat,
    simulator_heartbeat,
)
from firmware_iface.mav_framing import Mav2Framer
from autopilot.records import ActuatorCommand
from fuzz_helpers import (
    FUZZ,
    count_case,
    endpoint,
    endpoint_accounts_for_every_frame,
    framer_accounts_for_every_byte,
    v1_frame,
    v2_frame,
)

pytestmark = pytest.mark.slow

MESSAGES = [
    autopilot_heartbeat(AutopilotMode.MISSION, armed=True),
    simulator_heartbeat(lockstep=True, running=True),
    actuator_controls_from_command(ActuatorCommand(0.1, -0.05, 900.0), 1_500_000, armed=True, lockstep=True),
    mavlink.MAVLink_odometry_message(123, 1, 12, 1.0, 2.0, 3.0, [1, 0, 0, 0], 1.5, 0, 0, 0, 0, 0.01,
                                     [float("nan")] + [0.0] * 20, [float("nan")] + [0.0] * 20, 3, 1, 100),
    mavlink.MAVLink_statustext_message(mavlink.MAV_SEVERITY_INFO, b"fuzzing the framer", 0, 0),
    mavlink.MAVLink_param_set_message(1, 1, b"WP_RADIUS_M", 20.0, mavlink.MAV_PARAM_TYPE_REAL32),
    mavlink.MAVLink_mission_count_message(1, 1, 4, 0),
    mavlink.MAVLink_system_time_message(1_700_000_000_000_000, 1234),
    mavlink.MAVLink_command_long_message(1, 1, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0),
]
_PACKER = endpoint(1, 25)
FRAMES = []
for _i in range(3):
    FRAMES += [_PACKER.encode(m) for m in MESSAGES]
KNOWN_IDS = sorted(CRC_EXTRAS)
UNKNOWN_IDS = [i for i in (1, 2, 3, 13, 99, 200, 9999, 60000, 0xFFFFFF) if i not in CRC_EXTRAS]

frames_st = st.lists(st.sampled_from(FRAMES), min_size=1, max_size=12)
garbage_st = st.binary(max_size=40)
no_magic_garbage_st = garbage_st.map(lambda b: bytes(x for x in b if x not in (0xFD,)))


def feed_in_chunks(target, data: bytes, cuts: list[int]) -> list:
    """Feed `data` cut at `cuts`; returns everything the target's feed returned, in order."""
    out, start = [], 0
    for cut in sorted(set(c % (len(data) + 1) for c in cuts)) + [len(data)]:
        out += target.feed(data[start:cut])
        start = cut
    return out


@FUZZ
@given(data=st.binary(max_size=2048), cuts=st.lists(st.integers(0, 4096), max_size=8))
def test_random_bytes_never_raise_and_every_byte_is_accounted_for(data, cuts):
    count_case("framer: random bytes, random chunking")
    ep = endpoint()
    feed_in_chunks(ep, data, cuts)
    assert ep.counters.parser_exceptions == 0
    assert framer_accounts_for_every_byte(ep.framer)
    assert endpoint_accounts_for_every_frame(ep)


@FUZZ
@given(frames=frames_st, garbage=st.lists(no_magic_garbage_st, min_size=13, max_size=13),
       cuts=st.lists(st.integers(0, 8192), max_size=10))
def test_garbage_between_valid_frames_is_discarded_exactly_and_every_frame_comes_through(frames, garbage, cuts):
    count_case("framer: valid frames with garbage between, chunked")
    stream = b"".join(g + f for g, f in zip(garbage, frames)) + garbage[len(frames)]
    framer = Mav2Framer(CRC_EXTRAS)
    assert feed_in_chunks(framer, stream, cuts) == frames
    assert framer.counters.bytes_discarded + framer.pending_bytes == sum(map(len, garbage[:len(frames) + 1]))
    assert framer_accounts_for_every_byte(framer)


@FUZZ
@given(frames=frames_st, garbage=st.lists(garbage_st, min_size=13, max_size=13))
def test_garbage_with_false_magic_bytes_never_swallows_a_valid_frame(frames, garbage):
    count_case("framer: valid frames with 0xFD-laden garbage between")
    stream = b"".join(g + f for g, f in zip(garbage, frames))
    got = Mav2Framer(CRC_EXTRAS).feed(stream)
    # A CRC-valid frame hidden in the garbage may come out too; every genuine one must, in order.
    it = iter(got)
    assert all(any(g == f for g in it) for f in frames)


@FUZZ
@given(frames=frames_st, cuts_a=st.lists(st.integers(0, 8192), max_size=10),
       cuts_b=st.lists(st.integers(0, 8192), max_size=10), junk=garbage_st)
def test_how_the_bytes_are_chunked_never_changes_which_frames_come_out(frames, cuts_a, cuts_b, junk):
    count_case("framer: chunking invariance")
    stream = junk + b"".join(frames) + junk
    a, b = Mav2Framer(CRC_EXTRAS), Mav2Framer(CRC_EXTRAS)
    assert feed_in_chunks(a, stream, cuts_a) == feed_in_chunks(b, stream, cuts_b)


MUTATIONS = ("truncate", "flip", "length", "crc", "unknown_id", "mavlink1", "insert", "delete", "flags")


def mutate(frame: bytes, kind: str, where: int, value: int) -> bytes:
    f = bytearray(frame)
    if not f:                       # truncated to nothing by an earlier mutation
        return bytes([value % 256]) if kind == "insert" else b""
    i = where % len(f)
    if kind == "truncate":
        return bytes(f[:i])
    if kind == "flip":
        f[i] ^= 1 << (value % 8)
    elif kind == "length" and len(f) > 1:
        f[1] = value % 256
    elif kind == "crc":
        n = 10 + f[1]
        if n < len(f):
            f[n] ^= (value % 255) + 1
    elif kind == "unknown_id" and len(f) >= 10:
        msg_id = UNKNOWN_IDS[value % len(UNKNOWN_IDS)]
        f[7:10] = bytes([msg_id & 0xFF, (msg_id >> 8) & 0xFF, msg_id >> 16])
    elif kind == "mavlink1":
        return v1_frame(0, bytes(f[10:19]), seq=value)
    elif kind == "insert":
        f.insert(i, value % 256)
    elif kind == "delete":
        del f[i]
    elif kind == "flags" and len(f) > 2:
        f[2] = value % 256
    return bytes(f)


@FUZZ
@given(frames=frames_st, ops=st.lists(st.tuples(st.integers(0, 11), st.sampled_from(MUTATIONS),
                                                 st.integers(0, 400), st.integers(0, 1 << 24)), max_size=6),
       cuts=st.lists(st.integers(0, 8192), max_size=6))
def test_mutated_frames_are_refused_and_counted_and_the_untouched_ones_come_through(frames, ops, cuts):
    count_case("endpoint: frames truncated/flipped/wrong length/CRC/id/flags, MAVLink 1")
    frames = list(frames)
    touched = set()
    for index, kind, where, value in ops:
        if index < len(frames):
            frames[index] = mutate(frames[index], kind, where, value)
            touched.add(index)
    ep = endpoint()
    accepted = []
    ep.frame_tap = lambda direction, frame: accepted.append(frame)
    feed_in_chunks(ep, b"".join(frames), cuts)
    assert ep.counters.parser_exceptions == 0
    assert framer_accounts_for_every_byte(ep.framer) and endpoint_accounts_for_every_frame(ep)
    untouched = [f for i, f in enumerate(frames) if i not in touched]
    it = iter(accepted)
    assert all(any(a == f for a in it) for f in untouched)
    # A mutation can only ever yield a frame that still passes its CRC: never more than we fed.
    assert len(accepted) <= len(frames) + sum(1 for _, kind, _, _ in ops if kind == "insert")


@FUZZ
@given(msg_id=st.sampled_from(KNOWN_IDS), payload=st.binary(min_size=0, max_size=255),
       sysid=st.integers(0, 255), compid=st.integers(0, 255), seq=st.integers(0, 255))
def test_crc_valid_frames_with_any_payload_decode_or_are_counted_never_raise(msg_id, payload, sysid, compid, seq):
    count_case("endpoint: CRC-valid frames, any known id, any payload")
    ep = endpoint()
    messages = ep.feed(v2_frame(msg_id, payload, seq=seq, sysid=sysid, compid=compid))
    assert ep.framer.counters.frames_ok == 1
    assert ep.counters.parser_exceptions == 0, ep.counters.last_error
    assert endpoint_accounts_for_every_frame(ep)
    assert len(messages) == sum(ep.counters.msgs_in.values())


@FUZZ
@given(msg_id=st.sampled_from(KNOWN_IDS), payload=st.binary(max_size=64), signature=st.binary(min_size=13, max_size=13),
       policy=st.sampled_from(["strict", "heartbeat", "gcs"]), signed=st.booleans())
def test_signed_or_unsigned_frames_with_any_signature_are_verified_or_refused_never_raise(
        msg_id, payload, signature, policy, signed):
    count_case("endpoint+signing: any frame, any signature block")
    from firmware_iface.signing import SignatureVerifier, SigningKey, UnsignedPolicy
    ep = endpoint()
    verifier = SignatureVerifier(SigningKey(bytes.fromhex("5a" * 32)), UnsignedPolicy.parse(policy))
    ep.frame_filter = verifier
    got = ep.feed(v2_frame(msg_id, payload, signed=signed, signature=signature))
    assert ep.counters.parser_exceptions == 0 and endpoint_accounts_for_every_frame(ep)
    counters = verifier.counters
    assert counters.accepted_signed == 0          # nobody can forge a 48-bit signature by chance here
    assert counters.accepted_unsigned + counters.refused_total == ep.framer.counters.frames_ok
    assume(ep.framer.counters.frames_ok == 1)
    assert len(got) <= counters.accepted_unsigned
