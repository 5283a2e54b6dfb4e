"""Fuzzing the HIL decoders with valid messages carrying hostile fields (NaN, inf, huge values,
wrong frame ids, bad quaternions), as objects and after crossing the wire as float32. Property: the
decoder never raises, accepts exactly what the contract (docs/hil-interface.md §5, §7) accepts, and
counts one outcome per message."""
import pytest
import math
import struct

from hypothesis import given
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.hil_messages import (
    CONTROL_TOLERANCE,
    DEFAULT_STATE_LIMITS,
    MAX_TIME_USEC,
    ActuatorDecoder,
    StateDecoder,
    decode_heartbeat,
    decode_hil_state_quaternion,
)
from firmware_iface.links_memory import memory_pair
from firmware_iface.codec import MavEndpoint
from fuzz_helpers import FUZZ, count_case

pytestmark = pytest.mark.slow

HOSTILE_FLOATS = [math.nan, math.inf, -math.inf, 0.0, -0.0, 1e-45, 3.4e38, -3.4e38, 1e300, -1e300, 1e6, 15.0,
                  15.000001, 6.0, 6.0000005, 100_000.0, 100_000.01, -20.0, -20.000002, 6000.0, 6000.001, 1.0]
any_float = st.one_of(st.sampled_from(HOSTILE_FLOATS), st.floats(allow_nan=True, allow_infinity=True),
                      st.floats(-200.0, 200.0))
f32 = st.one_of(st.sampled_from([v for v in HOSTILE_FLOATS if abs(v) < 3.5e38 or not math.isfinite(v)]),
                st.floats(width=32, allow_nan=True, allow_infinity=True), st.floats(-200.0, 200.0, width=32))
unit_quaternion = st.tuples(*[st.floats(-1, 1)] * 4).filter(lambda q: sum(c * c for c in q) > 0.01).map(
    lambda q: [c / math.sqrt(sum(x * x for x in q)) for c in q])
quaternion = st.one_of(unit_quaternion, st.lists(any_float, min_size=4, max_size=4),
                       st.just([0.0, 0.0, 0.0, 0.0]), st.just([1.0, 0.0, 0.0, 0.001]))
quaternion32 = st.one_of(unit_quaternion, st.lists(f32, min_size=4, max_size=4))
frame_ids = st.one_of(st.just(mavlink.MAV_FRAME_LOCAL_NED), st.integers(0, 255))
child_ids = st.one_of(st.just(mavlink.MAV_FRAME_BODY_FRD), st.integers(0, 255))
# A plausible sample (inside every bound), then up to three fields replaced by hostile values: the
# decoder meets the borderline cases, not only garbage that fails the first check.
plausible = st.tuples(st.floats(-1e5, 1e5), st.floats(-1e5, 1e5), st.floats(-20.0, 6000.0),
                      *[st.floats(-15.0, 15.0)] * 3, *[st.floats(-6.0, 6.0)] * 3).map(list)


def patched(base, hostile):
    return st.tuples(base, st.lists(st.tuples(st.integers(0, 8), hostile), max_size=3)).map(
        lambda bp: [dict(bp[1]).get(i, v) for i, v in enumerate(bp[0])])


def _f32(values):
    return [struct.unpack("<f", struct.pack("<f", v))[0] if math.isfinite(v) and abs(v) < 3.4e38 else v
            for v in values]


def odometry(values, q, frame_id, child_frame_id, time_usec, quality):
    x, y, z, vx, vy, vz, p, qr, r = values
    return mavlink.MAVLink_odometry_message(
        time_usec, frame_id, child_frame_id, x, y, z, list(q), vx, vy, vz, p, qr, r,
        [math.nan] + [0.0] * 20, [math.nan] + [0.0] * 20, 0, 1, quality)


def contract_accepts_odometry(m) -> str | None:
    """The refusal table of docs/hil-interface.md §5, written out independently of the decoder."""
    lim = DEFAULT_STATE_LIMITS
    if m.frame_id != 1:
        return "frame_id"
    if m.child_frame_id != 12:
        return "child_frame_id"
    if m.quality == -1:
        return "quality_failed"
    if m.time_usec > MAX_TIME_USEC:
        return "range.time_usec"
    fields = [m.x, m.y, m.z, *m.q, m.vx, m.vy, m.vz, m.rollspeed, m.pitchspeed, m.yawspeed]
    if not all(math.isfinite(v) for v in fields):
        return "non_finite"
    if abs(math.sqrt(sum(c * c for c in m.q)) - 1.0) > lim.quaternion_norm_tolerance:
        return "quaternion_norm"
    if max(abs(m.x), abs(m.y)) > lim.max_horizontal_m or not lim.min_depth_m <= m.z <= lim.max_depth_m:
        return "range"
    if max(abs(m.vx), abs(m.vy), abs(m.vz)) > lim.max_speed_m_s:
        return "range"
    if max(abs(m.rollspeed), abs(m.pitchspeed), abs(m.yawspeed)) > lim.max_rate_rad_s:
        return "range"
    return None


def check_state_decode(msg, name):
    decoder = StateDecoder()
    sample = decoder.decode(msg)
    expected = contract_accepts_odometry(msg)
    assert decoder.counters.accepted + decoder.counters.rejected_total == 1
    if expected is None:
        assert sample is not None, decoder.counters.rejected
        nav = sample.nav
        values = [nav.north_m, nav.east_m, nav.depth_m, nav.roll_rad, nav.pitch_rad, nav.heading_rad,
                  nav.u_m_s, nav.v_m_s, nav.w_m_s, nav.p_rad_s, nav.q_rad_s, nav.r_rad_s]
        assert all(math.isfinite(v) for v in values)
        assert -math.pi <= nav.roll_rad <= math.pi and -math.pi / 2 <= nav.pitch_rad <= math.pi / 2
        assert -math.pi <= nav.heading_rad <= math.pi and nav.t_us == msg.time_usec
        count_case(f"{name} (accepted)")
    else:
        assert sample is None
        (reason,) = decoder.counters.rejected
        assert reason.startswith(expected), (reason, expected)


@FUZZ
@given(values=patched(plausible, any_float), q=quaternion, frame_id=frame_ids,
       child_frame_id=child_ids, time_usec=st.one_of(st.integers(0, (1 << 64) - 1), st.just(MAX_TIME_USEC + 1)),
       quality=st.one_of(st.just(100), st.integers(-128, 127)))
def test_odometry_objects_with_hostile_fields_are_refused_exactly_as_the_contract_says(
        values, q, frame_id, child_frame_id, time_usec, quality):
    count_case("StateDecoder: ODOMETRY objects, hostile fields")
    check_state_decode(odometry(values, q, frame_id, child_frame_id, time_usec, quality),
                       "StateDecoder: ODOMETRY objects, hostile fields")


_WIRE = memory_pair()
_TX, _RX = MavEndpoint(_WIRE[0], 1, 25), MavEndpoint(_WIRE[1], 1, 1)


def over_the_wire(msg):
    _TX.send(msg)
    (received,) = _RX.poll()
    return received


@FUZZ
@given(values=patched(plausible.map(_f32), f32), q=quaternion32, frame_id=frame_ids,
       child_frame_id=child_ids, time_usec=st.one_of(st.integers(0, MAX_TIME_USEC), st.integers(0, (1 << 64) - 1)),
       quality=st.one_of(st.just(100), st.integers(-128, 127)))
def test_odometry_frames_with_hostile_float32_fields_decode_as_the_contract_says(
        values, q, frame_id, child_frame_id, time_usec, quality):
    count_case("StateDecoder: ODOMETRY over the wire, hostile float32 fields")
    check_state_decode(over_the_wire(odometry(values, q, frame_id, child_frame_id, time_usec, quality)),
                       "StateDecoder: ODOMETRY over the wire, hostile float32 fields")


@FUZZ
@given(controls=st.one_of(st.lists(f32, min_size=16, max_size=16),
                          st.lists(st.floats(-1.0, 1.0, width=32), min_size=16, max_size=16)),
       mode=st.one_of(st.sampled_from([32, 160]), st.integers(0, 255)), flags=st.integers(0, (1 << 64) - 1),
       time_usec=st.one_of(st.integers(0, MAX_TIME_USEC), st.integers(0, (1 << 64) - 1)))
def test_actuator_frames_with_hostile_channels_are_refused_or_applied_within_full_scale(controls, mode, flags,
                                                                                       time_usec):
    count_case("ActuatorDecoder: HIL_ACTUATOR_CONTROLS over the wire")
    msg = over_the_wire(mavlink.MAVLink_hil_actuator_controls_message(time_usec, controls, mode, flags))
    decoder = ActuatorDecoder()
    sample = decoder.decode(msg)
    assert decoder.counters.accepted + decoder.counters.rejected_total == 1
    first3 = msg.controls[:3]
    acceptable = (mode & 32 and time_usec <= MAX_TIME_USEC
                  and all(math.isfinite(c) and abs(c) <= 1.0 + CONTROL_TOLERANCE for c in first3))
    assert (sample is not None) == bool(acceptable), decoder.counters.rejected
    if sample is not None:
        count_case("ActuatorDecoder: HIL_ACTUATOR_CONTROLS over the wire (accepted)")
        cmd, s = sample.applied, decoder.scaling
        assert abs(cmd.rudder_rad) <= s.rudder_max_rad and abs(cmd.stern_plane_rad) <= s.stern_plane_max_rad
        assert abs(cmd.propeller_rpm) <= s.propeller_max_rpm


@FUZZ
@given(q=quaternion32, rates=st.lists(f32, min_size=3, max_size=3), ints=st.tuples(
    st.integers(-(1 << 31), (1 << 31) - 1), st.integers(-(1 << 31), (1 << 31) - 1),
    st.integers(-(1 << 31), (1 << 31) - 1),
    st.integers(-(1 << 15), (1 << 15) - 1), st.integers(-(1 << 15), (1 << 15) - 1),
    st.integers(-(1 << 15), (1 << 15) - 1),
    st.integers(0, 65535)))
def test_hil_state_quaternion_frames_decode_to_finite_values_or_are_refused(q, rates, ints):
    count_case("decode_hil_state_quaternion: over the wire")
    lat, lon, alt, vx, vy, vz, tas = ints
    msg = over_the_wire(mavlink.MAVLink_hil_state_quaternion_message(
        1, q, *rates, lat, lon, alt, vx, vy, vz, tas, tas, 0, 0, 0))
    state, reason = decode_hil_state_quaternion(msg)
    assert (state is None) != (reason is None)
    if state is not None:
        assert all(math.isfinite(getattr(state, f)) for f in state.__dataclass_fields__)


@FUZZ
@given(fields=st.tuples(st.integers(0, 255), st.integers(0, 255), st.integers(0, 255), st.integers(0, (1 << 32) - 1),
                        st.integers(0, 255), st.integers(0, 255)))
def test_heartbeats_with_any_field_values_decode_to_a_role(fields):
    count_case("decode_heartbeat: any field values")
    peer, reason = decode_heartbeat(over_the_wire(mavlink.MAVLink_heartbeat_message(*fields)))
    assert reason is None and peer.role in ("autopilot", "simulator", "other")


class _Bogus:
    """An object that claims to be a message but has the wrong shapes inside."""

    def __init__(self, kind, filler):
        self._kind, self._filler = kind, filler

    def get_type(self):
        return self._kind

    def __getattr__(self, name):
        return self._filler


@FUZZ
@given(kind=st.sampled_from(["ODOMETRY", "HIL_ACTUATOR_CONTROLS", "HEARTBEAT", "HIL_STATE_QUATERNION", "OTHER"]),
       filler=st.one_of(st.none(), st.text(max_size=3), st.integers(), st.lists(st.integers(), max_size=2),
                        st.just(math.nan), st.binary(max_size=3)))
def test_malformed_message_objects_are_counted_refusals_never_exceptions(kind, filler):
    count_case("HIL decoders: malformed message objects")
    bogus = _Bogus(kind, filler)
    state, actuators = StateDecoder(), ActuatorDecoder()
    assert state.decode(bogus) is None
    actuators.decode(bogus)
    decode_heartbeat(bogus)
    decode_hil_state_quaternion(bogus)
    assert state.counters.accepted + state.counters.rejected_total == 1
    assert actuators.counters.accepted + actuators.counters.rejected_total == 1


def test_the_float32_wire_really_carries_the_hostile_values():
    # Guard for the wire fuzz: NaN and inf survive float32 packing, so the decoder sees them.
    assert math.isnan(struct.unpack("<f", struct.pack("<f", math.nan))[0])
    msg = over_the_wire(odometry([math.inf] + [0.0] * 8, [1, 0, 0, 0], 1, 12, 0, 100))
    assert math.isinf(msg.x)
