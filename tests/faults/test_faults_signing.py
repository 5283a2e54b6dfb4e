"""MAVLink 2 signing: key files, signed traffic over real UDP, and every refusal counted by reason."""
import os
import socket
import time

import pytest
from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.codec import MavEndpoint
from firmware_iface.links_memory import memory_pair
from firmware_iface.mav_framing import parse_header
from firmware_iface.signing import (
    GCS_PROTECTED_MSG_IDS,
    SIGNING_EPOCH_UNIX_NS,
    SignatureVerifier,
    SigningKey,
    SigningKeyError,
    UnsignedPolicy,
    attach_signing,
    create_key_file,
    load_key_file,
    signing_timestamp,
)
from faults_helpers import FakeClock, drain, heartbeat, settle, udp_links

KEY_HEX = "0f1e2d3c4b5a69788796a5b4c3d2e1f0" + "00112233445566778899aabbccddeeff"
OTHER_HEX = "ff" * 31 + "01"
NOW_UNIX_NS = SIGNING_EPOCH_UNIX_NS + 300_000_000 * 1_000_000_000   # about 2024


def key_file(tmp_path, content, mode=0o600, name="link.key"):
    path = tmp_path / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    os.chmod(path, mode)
    return path


def wall_clock(start_ns=NOW_UNIX_NS):
    return FakeClock(start_ns)


# --- key files -------------------------------------------------------------------------------------
@pytest.mark.parametrize("content", [KEY_HEX, KEY_HEX + "\n", KEY_HEX.upper(),
                                     " ".join(KEY_HEX[i:i + 8] for i in range(0, 64, 8)),
                                     bytes.fromhex(KEY_HEX)])
def test_a_key_file_holds_32_bytes_as_hex_text_or_raw(tmp_path, content):
    assert load_key_file(key_file(tmp_path, content)).secret_bytes() == bytes.fromhex(KEY_HEX)


@pytest.mark.parametrize("mode", [0o644, 0o640, 0o604, 0o660, 0o666, 0o602])
def test_a_key_file_others_may_read_or_write_is_refused_with_the_chmod_to_run(tmp_path, mode):
    path = key_file(tmp_path, KEY_HEX, mode)
    with pytest.raises(SigningKeyError) as info:
        load_key_file(path)
    assert f"chmod 600 {path}" in str(info.value) and f"{mode:04o}" in str(info.value)


@pytest.mark.parametrize("mode", [0o600, 0o400])
def test_owner_only_modes_are_accepted(tmp_path, mode):
    assert load_key_file(key_file(tmp_path, KEY_HEX, mode))


@pytest.mark.parametrize("content, named", [
    (KEY_HEX[:-2], "62 bytes"),
    (KEY_HEX + "00", "66 bytes"),
    ("zz" * 32, "64 bytes"),
    (b"", "0 bytes"),
    (bytes(32), "all zero"),
    ("00" * 32, "all zero"),
])
def test_a_key_file_of_the_wrong_shape_is_refused_without_quoting_it(tmp_path, content, named):
    path = key_file(tmp_path, content)
    with pytest.raises(SigningKeyError) as info:
        load_key_file(path)
    assert named in str(info.value) and str(path) in str(info.value)
    assert KEY_HEX[:16] not in str(info.value)


def test_a_missing_key_file_and_a_directory_are_refused_by_name(tmp_path):
    with pytest.raises(SigningKeyError, match="cannot open"):
        load_key_file(tmp_path / "nope.key")
    with pytest.raises(SigningKeyError, match="not a regular file"):
        load_key_file(tmp_path)


def test_the_key_never_shows_in_repr_str_or_pickling(tmp_path):
    key = load_key_file(key_file(tmp_path, KEY_HEX))
    secret = key.secret_bytes()
    for text in (repr(key), str(key), f"{key}", repr([key])):
        assert KEY_HEX not in text.lower() and repr(secret) not in text and secret.hex() not in text
    with pytest.raises(TypeError):
        import pickle
        pickle.dumps(key)
    endpoint = MavEndpoint(memory_pair()[0], 1, 1)
    signing = attach_signing(endpoint, key_file(tmp_path, KEY_HEX, name="b.key"))
    for text in (repr(signing), str(signing.stats()), repr(endpoint.tx_mav.signing), repr(endpoint.frame_filter)):
        assert KEY_HEX not in text.lower() and secret.hex() not in text


def test_create_key_file_writes_an_owner_only_file_that_loads_back_and_never_overwrites(tmp_path):
    path = tmp_path / "new.key"
    key = create_key_file(path)
    assert os.stat(path).st_mode & 0o777 == 0o600
    assert load_key_file(path) == key
    with pytest.raises(SigningKeyError, match="cannot create"):
        create_key_file(path)


# --- timestamps ------------------------------------------------------------------------------------
def test_the_signing_timestamp_counts_10_us_ticks_since_2015():
    assert signing_timestamp(SIGNING_EPOCH_UNIX_NS) == 0
    assert signing_timestamp(SIGNING_EPOCH_UNIX_NS + 1_000_000_000) == 100_000
    assert signing_timestamp(0) == 0


def outgoing_timestamps(endpoint, count):
    stamps = []
    for _ in range(count):
        frame = endpoint.encode(heartbeat())
        stamps.append(int.from_bytes(frame[-12:-6], "little"))
    return stamps


def test_outgoing_timestamps_follow_the_clock_and_never_go_back_even_when_it_does(tmp_path):
    clock = wall_clock()
    endpoint = MavEndpoint(memory_pair()[0], 1, 1)
    attach_signing(endpoint, key_file(tmp_path, KEY_HEX), clock_ns=clock)
    first = outgoing_timestamps(endpoint, 3)
    assert first[0] == signing_timestamp(NOW_UNIX_NS) and first == [first[0], first[0] + 1, first[0] + 2]
    clock.advance_ms(1000)
    assert outgoing_timestamps(endpoint, 1)[0] == signing_timestamp(clock.now_ns)
    clock.advance_ms(-60_000)   # the wall clock steps back a minute
    later = outgoing_timestamps(endpoint, 3)
    assert later[0] == signing_timestamp(NOW_UNIX_NS + 1_000_000_000) + 1 and later == sorted(set(later))


def test_frames_carry_the_link_id_and_the_signed_flag(tmp_path):
    endpoint = MavEndpoint(memory_pair()[0], 1, 1)
    attach_signing(endpoint, key_file(tmp_path, KEY_HEX), link_id=7)
    frame = endpoint.encode(heartbeat())
    assert parse_header(frame).signed and frame[-13] == 7
    with pytest.raises(ValueError, match="link id"):
        attach_signing(MavEndpoint(memory_pair()[0], 1, 1), key_file(tmp_path, KEY_HEX, name="c.key"), link_id=256)


def test_without_a_key_the_endpoint_is_untouched_and_sends_unsigned_frames():
    endpoint = MavEndpoint(memory_pair()[0], 1, 1)
    before = endpoint.encode(heartbeat())
    assert attach_signing(endpoint, None) is None and attach_signing(endpoint, "") is None
    assert endpoint.frame_filter is None and not endpoint.tx_mav.signing.sign_outgoing
    after = endpoint.encode(heartbeat())
    # seq and CRC differ
    assert not parse_header(after).signed and len(after) == len(before) and after[5:-2] == before[5:-2]


# --- interoperability with pymavlink's own signer and verifier ---------------------------------------
def test_pymavlink_verifies_our_signatures_and_we_verify_pymavlinks(tmp_path):
    path = key_file(tmp_path, KEY_HEX)
    ours = MavEndpoint(memory_pair()[0], 1, 1)
    attach_signing(ours, path)
    theirs = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    theirs.signing.secret_key = bytes.fromhex(KEY_HEX)
    theirs.signing.sign_outgoing = True
    theirs.signing.timestamp = signing_timestamp(time.time_ns())
    frame = ours.encode(heartbeat())
    decoded = theirs.decode(bytearray(frame))            # raises on a bad signature
    assert decoded.get_type() == "HEARTBEAT" and theirs.signing.goodsig_count == 1
    their_frame = heartbeat().pack(theirs)
    receiver = MavEndpoint(memory_pair()[0], 1, 1)
    signing = attach_signing(receiver, path)
    assert [m.get_type() for m in receiver.feed(their_frame)] == ["HEARTBEAT"]
    assert signing.verifier.counters.accepted_signed == 1


# --- refusals over real UDP --------------------------------------------------------------------------
def signed_udp_pair(tmp_path, sender_key=KEY_HEX, receiver_key=KEY_HEX, policy="strict"):
    """Context: (sender endpoint, receiver endpoint, receiver's LinkSigning) over loopback UDP."""
    class _Pair:
        def __enter__(self):
            self._links = udp_links()
            bound, connected = self._links.__enter__()
            sender = MavEndpoint(connected, 255, 190)
            receiver = MavEndpoint(bound, 1, 1)
            if sender_key:
                attach_signing(sender, key_file(tmp_path, sender_key, name="s.key"))
            signing = attach_signing(receiver, key_file(tmp_path, receiver_key, name="r.key"), policy=policy)
            return sender, receiver, signing

        def __exit__(self, *exc):
            self._links.__exit__(*exc)
    return _Pair()


def test_signed_traffic_with_the_right_key_is_accepted_over_udp(tmp_path):
    with signed_udp_pair(tmp_path) as (sender, receiver, signing):
        for _ in range(30):
            sender.send(heartbeat())
        assert len(drain(receiver, 30)) == 30
        assert signing.verifier.counters.accepted_signed == 30 and not receiver.counters.refused


def test_unsigned_frames_are_refused_and_counted_when_signing_is_required(tmp_path):
    with signed_udp_pair(tmp_path, sender_key=None) as (sender, receiver, signing):
        for _ in range(10):
            sender.send(heartbeat())
        assert settle(receiver) == []
        assert receiver.counters.refused == {"signing.unsigned": 10}


def test_frames_signed_with_another_key_are_refused_as_bad_signatures(tmp_path):
    with signed_udp_pair(tmp_path, sender_key=OTHER_HEX) as (sender, receiver, signing):
        for _ in range(10):
            sender.send(heartbeat())
        assert settle(receiver) == []
        assert receiver.counters.refused == {"signing.bad_signature": 10}


def test_a_captured_frame_replayed_on_the_wire_is_refused(tmp_path):
    with signed_udp_pair(tmp_path) as (sender, receiver, signing):
        frames = [sender.encode(heartbeat()) for _ in range(5)]
        port = receiver.link.local_address[1]
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as attacker:
            for frame in frames:
                attacker.sendto(frame, ("127.0.0.1", port))
            assert len(drain(receiver, 5)) == 5
            for frame in frames[1:4] + frames[:1]:          # the same frames again, later
                attacker.sendto(frame, ("127.0.0.1", port))
            assert settle(receiver) == []
        assert receiver.counters.refused == {"signing.replay": 4}


def test_a_tampered_payload_with_a_fixed_crc_is_still_refused(tmp_path):
    from firmware_iface.codec import CRC_EXTRAS
    from firmware_iface.mav_framing import crc16_mcrf4xx

    with signed_udp_pair(tmp_path) as (sender, receiver, signing):
        frame = bytearray(sender.encode(heartbeat()))
        plen = frame[1]
        frame[10] ^= 0x40                                    # change the payload...
        crc = crc16_mcrf4xx(bytes([CRC_EXTRAS[0]]), crc16_mcrf4xx(frame[1:10 + plen]))
        frame[10 + plen:12 + plen] = crc.to_bytes(2, "little")   # ...and forge a valid CRC
        assert receiver.feed(bytes(frame)) == []
        assert receiver.counters.refused == {"signing.bad_signature": 1}


# --- the replay window ----------------------------------------------------------------------------------
def signed_frames(tmp_path, count, clock=None):
    sender = MavEndpoint(memory_pair()[0], 1, 1)
    attach_signing(sender, key_file(tmp_path, KEY_HEX, name="w.key"), clock_ns=clock or wall_clock())
    return [sender.encode(heartbeat()) for _ in range(count)]


def verifier(**kwargs):
    return SignatureVerifier(SigningKey(bytes.fromhex(KEY_HEX)), **kwargs)


def verdicts(check, frames):
    return [check(parse_header(f), f) for f in frames]


def test_reordering_inside_the_window_is_accepted_once_and_only_once(tmp_path):
    f = signed_frames(tmp_path, 6)
    check = verifier(clock_ns=wall_clock())
    assert verdicts(check, [f[0], f[2], f[1], f[3], f[1], f[5], f[4]]) == [None, None, None, None,
                                                                          "signing.replay", None, None]


def test_a_frame_older_than_the_window_is_refused_even_if_never_seen(tmp_path):
    f = signed_frames(tmp_path, 10)
    check = verifier(replay_window=4, clock_ns=wall_clock())
    assert verdicts(check, [f[0]] + f[2:10] + [f[1]]) == [None] * 9 + ["signing.replay"]


def test_a_frame_older_than_the_first_one_seen_of_its_stream_is_refused(tmp_path):
    f = signed_frames(tmp_path, 3)
    assert verdicts(verifier(clock_ns=wall_clock()), [f[2], f[0]]) == [None, "signing.replay"]


def test_a_new_stream_more_than_a_minute_old_is_refused_as_stale(tmp_path):
    frames = signed_frames(tmp_path, 1, clock=wall_clock(NOW_UNIX_NS - 61 * 10**9))
    assert verdicts(verifier(clock_ns=wall_clock()), frames) == ["signing.stale_stream"]
    assert verdicts(verifier(clock_ns=wall_clock(), new_stream_max_age_s=None), frames) == [None]


def test_streams_are_kept_apart_by_system_component_and_link_id(tmp_path):
    path = key_file(tmp_path, KEY_HEX)
    frames = []
    for sysid, compid, link_id in ((1, 1, 0), (2, 1, 0), (1, 2, 0), (1, 1, 1)):
        endpoint = MavEndpoint(memory_pair()[0], sysid, compid)
        attach_signing(endpoint, path, link_id=link_id, clock_ns=wall_clock())
        frames.append(endpoint.encode(heartbeat()))   # all four carry the same timestamp
    check = verifier(clock_ns=wall_clock())
    assert verdicts(check, frames) == [None] * 4
    assert check.stats()["streams"] == 4


# --- which messages may arrive unsigned ------------------------------------------------------------
def unsigned_frame(msg):
    return MavEndpoint(memory_pair()[0], 255, 190).encode(msg)


MISSION_COUNT = mavlink.MAVLink_mission_count_message(1, 1, 3, 0)
PARAM_SET = mavlink.MAVLink_param_set_message(1, 1, b"WP_RADIUS_M", 20.0, mavlink.MAV_PARAM_TYPE_REAL32)
COMMAND_LONG = mavlink.MAVLink_command_long_message(1, 1, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
RADIO_STATUS = mavlink.MAVLink_radio_status_message(200, 190, 100, 50, 40, 0, 0)
SYSTEM_TIME = mavlink.MAVLink_system_time_message(0, 0)


@pytest.mark.parametrize("policy, msg, accepted", [
    ("strict", heartbeat(), False),
    ("strict", MISSION_COUNT, False),
    ("heartbeat", heartbeat(), True),
    ("heartbeat", RADIO_STATUS, True),
    ("heartbeat", SYSTEM_TIME, False),
    ("heartbeat", PARAM_SET, False),
    ("gcs", heartbeat(), True),
    ("gcs", SYSTEM_TIME, True),
    ("gcs", MISSION_COUNT, False),
    ("gcs", PARAM_SET, False),
    ("gcs", COMMAND_LONG, False),
])
def test_the_unsigned_policy_decides_per_message_id(policy, msg, accepted):
    check = verifier(policy=UnsignedPolicy.parse(policy), clock_ns=wall_clock())
    frame = unsigned_frame(msg)
    assert check(parse_header(frame), frame) == (None if accepted else "signing.unsigned")
    assert check.policy.unsigned_acceptable(msg.id) is accepted


def test_the_gcs_policy_protects_every_mission_parameter_and_command_message():
    for msg_id, cls in mavlink.mavlink_map.items():
        name = cls.msgname
        if name.startswith(("MISSION_", "PARAM_", "COMMAND_")) or name in ("SET_MODE", "SETUP_SIGNING"):
            assert msg_id in GCS_PROTECTED_MSG_IDS, name
    assert mavlink.MAVLINK_MSG_ID_HEARTBEAT not in GCS_PROTECTED_MSG_IDS


def test_a_wrongly_signed_heartbeat_is_refused_even_where_unsigned_heartbeats_pass(tmp_path):
    bad = bytearray(signed_frames(tmp_path, 1)[0])
    bad[-1] ^= 0xFF
    check = verifier(policy=UnsignedPolicy.heartbeat_and_radio_status(), clock_ns=wall_clock())
    assert check(parse_header(bytes(bad)), bytes(bad)) == "signing.bad_signature"


def test_a_bad_policy_name_is_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match="'lenient'"):
        attach_signing(MavEndpoint(memory_pair()[0], 1, 1), key_file(tmp_path, KEY_HEX), policy="lenient")


def test_on_a_duplicating_reordering_link_only_the_duplicates_are_refused(tmp_path):
    from firmware_iface.fault_injection import REORDER_HOLD_MAX_NS, wrap_link
    a, b = memory_pair()
    clock = FakeClock()
    sender = MavEndpoint(wrap_link(a, "dup=0.1,reorder=0.1,seed=5", clock_ns=clock), 1, 1)
    receiver = MavEndpoint(b, 255, 190)
    path = key_file(tmp_path, KEY_HEX)
    attach_signing(sender, path)
    signing = attach_signing(receiver, path)
    for _ in range(300):
        sender.send(heartbeat())
    clock.now_ns += REORDER_HOLD_MAX_NS
    sender.link.recv_bytes()                       # releases the last held packet
    got = receiver.poll()
    faults = sender.link.faults["tx"]
    assert faults.duplicated > 10 and faults.reordered > 10
    assert len(got) == 300 and signing.verifier.counters.accepted_signed == 300
    assert receiver.counters.refused == {"signing.replay": faults.duplicated}
