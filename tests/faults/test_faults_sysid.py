"""System-id allow-list on the ground-station link: parse table, refusals counted by sysid."""
import os

import pytest

from firmware_iface.codec import MavEndpoint
from firmware_iface.frame_filters import SysidAllowList, attach_sysid_allowlist
from firmware_iface.links_memory import memory_pair
from firmware_iface.signing import attach_signing
from faults_helpers import drain, heartbeat, settle, udp_links


@pytest.mark.parametrize("text, ids", [
    ("255", {255}),
    ("255,250-254", {250, 251, 252, 253, 254, 255}),
    (" 1 , 3-4 ", {1, 3, 4}),
    ("7-7", {7}),
    ("1-255", set(range(1, 256))),
])
def test_allow_lists_parse_to_their_ids(text, ids):
    assert SysidAllowList.parse(text).allowed == ids


@pytest.mark.parametrize("text, named", [
    ("", "empty"),
    ("0", "0 is not a system id"),
    ("256", "256"),
    ("abc", "'abc'"),
    ("5-3", "'5-3' runs backwards"),
    ("1,,2", "''"),
    ("1-", "''"),
    ("-1", "''"),
    ("1.5", "'1.5'"),
])
def test_a_bad_allow_list_names_the_bad_item(text, named):
    with pytest.raises(ValueError) as info:
        SysidAllowList.parse(text)
    assert named in str(info.value)


def test_to_text_gives_compact_ranges_that_parse_back():
    allow = SysidAllowList.parse("255,1,250-254,3,2")
    assert allow.to_text() == "1-3,250-255"
    assert SysidAllowList.parse(allow.to_text()).allowed == allow.allowed


def frame_from(sysid):
    return MavEndpoint(memory_pair()[0], sysid, 190).encode(heartbeat())


def test_frames_from_other_system_ids_are_refused_and_counted_per_sysid():
    endpoint = MavEndpoint(memory_pair()[0], 1, 1)
    allow = attach_sysid_allowlist(endpoint, "255,250-254")
    stream = b"".join(frame_from(s) for s in (255, 1, 250, 17, 17, 254, 1, 1))
    got = endpoint.feed(stream)
    assert [m.get_srcSystem() for m in got] == [255, 250, 254]
    assert allow.refused_by_sysid == {1: 3, 17: 2} and allow.accepted == 3
    assert endpoint.counters.refused == {"sysid_not_allowed": 5}


def test_no_allow_list_text_means_no_filter():
    endpoint = MavEndpoint(memory_pair()[0], 1, 1)
    assert attach_sysid_allowlist(endpoint, None) is None and attach_sysid_allowlist(endpoint, "") is None
    assert endpoint.frame_filter is None


def test_the_allow_list_works_over_real_udp_beside_signing(tmp_path):
    key = tmp_path / "gcs.key"
    key.write_text("ab" * 32)
    os.chmod(key, 0o600)
    with udp_links() as (bound, connected):
        autopilot = MavEndpoint(bound, 1, 1)
        allow = attach_sysid_allowlist(autopilot, "255")
        signing = attach_signing(autopilot, key, policy="gcs")
        good_gcs = MavEndpoint(connected, 255, 190)
        attach_signing(good_gcs, key)
        for _ in range(5):
            good_gcs.send(heartbeat())
        assert len(drain(autopilot, 5)) == 5
        intruder = MavEndpoint(connected, 42, 190)      # same socket, another sysid, same key even
        attach_signing(intruder, key)
        for _ in range(4):
            intruder.send(heartbeat())
        assert settle(autopilot) == []
    assert allow.refused_by_sysid == {42: 4}
    # The allow-list runs first: the intruder's frames never reach the signature check.
    assert signing.verifier.counters.accepted_signed == 5 and autopilot.counters.refused == {"sysid_not_allowed": 4}
