"""Hostile sequences of mission and parameter messages (hypothesis): nothing raises, every PARAM_SET is
answered, and the mission in force changes only together with an ACCEPTED MISSION_ACK."""
import pytest
import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from autopilot.mission import Mission
from autopilot.params import PARAM_TABLE, ParamSet
from firmware_iface.gcs_mission import MissionProtocol
from firmware_iface.gcs_params import ParamProtocol
from gcs_helpers import FAST, HOME, PAPER, decoded, messages, mission_items, waypoint_item

A = mavlink
FUZZ_EXAMPLES = 300
floats32 = st.one_of(st.floats(width=32, allow_nan=True, allow_infinity=True),
                     st.sampled_from([0.0, -5.0, 30.0, math.nan]))
int32 = st.integers(-(1 << 31), (1 << 31) - 1)
near_lat = st.integers(367_990_000, 368_060_000)
near_lon = st.integers(-1_219_010_000, -1_218_960_000)
GOOD = mission_items([(0.0, 0.0, 5.0), (300.0, 0.0, 30.0), (300.0, 300.0, 40.0)])

item_int = st.builds(
    lambda seq, frame, command, ac, p1, x, y, z, mtype: waypoint_item(
        seq, (0.0, 0.0, 0.0), frame=frame, command=command, autocontinue=ac, param1=p1, x=x, y=y, z=z,
        mission_type=mtype),
    st.integers(0, 8), st.sampled_from([0, 1, 3, 5, 6, 10, 11]), st.sampled_from([16, 16, 16, 17, 22, 0]),
    st.sampled_from([1, 1, 0]), st.sampled_from([0.0, 0.0, 2.0, math.nan]), st.one_of(near_lat, int32),
    st.one_of(near_lon, int32), floats32, st.sampled_from([0, 0, 0, 1, 2]))
legacy_item = st.builds(
    lambda seq, x, y, z: waypoint_item(seq, (0.0, 0.0, 0.0), legacy=True, x=x, y=y, z=z),
    st.integers(0, 8), st.one_of(st.floats(36.799, 36.806), floats32), st.one_of(st.floats(-121.901, -121.896),
                                                                                  floats32), floats32)
good_item = st.sampled_from(GOOD)
mission_msg = st.one_of(
    st.builds(lambda n, t: A.MAVLink_mission_count_message(1, 1, n, t), st.sampled_from([0, 1, 2, 3, 4, 130, 65535]),
              st.sampled_from([0, 0, 0, 1, 255])),
    item_int, legacy_item, good_item, good_item,
    st.builds(lambda t: A.MAVLink_mission_request_list_message(1, 1, t), st.sampled_from([0, 1])),
    st.builds(lambda s: A.MAVLink_mission_request_int_message(1, 1, s, 0), st.integers(0, 65535)),
    st.builds(lambda s: A.MAVLink_mission_request_message(1, 1, s, 0), st.integers(0, 10)),
    st.builds(lambda t: A.MAVLink_mission_ack_message(1, 1, t, 0), st.integers(0, 255)),
    st.just(A.MAVLink_mission_clear_all_message(1, 1, 0)),
    st.builds(lambda s: A.MAVLink_mission_set_current_message(1, 1, s), st.integers(0, 65535)),
)

pytestmark = pytest.mark.slow
senders = st.sampled_from([(255, 190), (255, 190), (255, 190), (254, 1)])


@settings(max_examples=FUZZ_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(mission_msg, senders, st.integers(0, 400_000)), max_size=40))
def test_hostile_mission_traffic_never_raises_or_half_replaces(steps):
    proto = MissionProtocol(HOME, PAPER, system_id=1, component_id=1, config=FAST)
    for _update in replay_mission_traffic(proto, steps):
        pass


def replay_mission_traffic(proto, script):
    """Feed (msg, (sysid, compid), dt_us) steps to `proto`, checking at every step that the mission is only
    ever replaced whole and only with an ACCEPTED ACK; yields each step's update (or None)."""
    now = 0
    for msg, src, dt in script:
        now += dt
        before = proto.mission
        out = proto.handle(decoded(msg, src), now) + proto.tick(now)
        accepted = [m for m in messages(out) if m.get_type() == "MISSION_ACK" and m.type == A.MAV_MISSION_ACCEPTED]
        update = proto.take_update()
        if proto.mission is not before:
            assert update is not None and update.mission is proto.mission
            assert proto.mission is None or isinstance(proto.mission, Mission)
        if update is not None:
            assert accepted, "a mission was handed over without an ACCEPTED ACK"
        yield update


param_names = st.one_of(st.sampled_from([d.name for d in PARAM_TABLE]), st.text(max_size=16),
                        st.sampled_from(["", "guid_h_kp", "WP_RADIUS_M\x00X", "X" * 16]))


@settings(max_examples=FUZZ_EXAMPLES, deadline=None)
@given(st.lists(st.tuples(param_names, floats32, st.integers(0, 255)), max_size=20))
def test_hostile_parameter_sets_are_always_answered_and_the_set_stays_valid(sets):
    proto = ParamProtocol(ParamSet.default())
    for name, value, ptype in sets:
        msg = decoded(A.MAVLink_param_set_message(1, 1, name.encode("utf-8")[:16], value, ptype))
        out = proto.handle(msg, 0)
        values = messages(out)
        if msg.param_id in {d.name for d in PARAM_TABLE}:
            assert len(values) == 1 and values[0].param_id == msg.param_id
            assert values[0].param_value == values[0].param_value or False     # never a NaN echo
        else:
            assert values == []
        ParamSet(values=proto.params.values)           # re-validates every value
    assert proto.counters["sets_accepted"] + sum(proto.refused.values()) == len(sets)


@settings(max_examples=FUZZ_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.integers(0, 5), mission_msg, senders, st.integers(0, 150_000)), max_size=6),
       st.one_of(st.none(), st.tuples(st.integers(0, 3), item_int)))
def test_a_good_upload_with_hostile_traffic_mixed_in_ends_accepted_or_refused_never_half(insertions, swap):
    script = [(A.MAVLink_mission_count_message(1, 1, len(GOOD), 0), (255, 190), 1000)]
    items = list(GOOD)
    if swap is not None:
        items[swap[0]] = swap[1]
    script += [(item, (255, 190), 1000) for item in items]
    for position, msg, src, dt in sorted(insertions, key=lambda x: -x[0]):
        script.insert(position, (msg, src, dt))
    proto = MissionProtocol(HOME, PAPER, system_id=1, component_id=1, config=FAST)
    for update in replay_mission_traffic(proto, script):
        if update is not None and update.mission is not None:   # a mission handed over is exactly the items received
            assert len(update.mission.waypoints) == update.item_count - 1
    assert proto.mission is PAPER or proto.counters["uploads_accepted"] + proto.counters["clears"] >= 1
