"""Hostile state samples are refused and counted at the edge; the firmware holds the last valid
sample for at most FS_TIMEOUT_MS, then fails safe, and recovers when valid samples return."""
import math

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.firmware import Firmware
from autopilot.frame import build_frame_config
from autopilot.mission import Mission
from autopilot.params import ParamSet
from autopilot.records import NEUTRAL_STOP
from firmware_iface.codec import MavEndpoint
from firmware_iface.hil_messages import StateDecoder, odometry_from_snapshot
from firmware_iface.links_memory import memory_pair

FRAME_US = 500_000
NAN, INF = math.nan, math.inf


class Snap:
    """A plausible vehicle state on leg AB (duck-typed plant snapshot)."""

    def __init__(self, t_us):
        self.t_us = t_us
        self.north_m, self.east_m, self.depth_m = 10.0, 25.0, 2.0
        self.roll_rad, self.pitch_rad, self.heading_rad = 0.0, -0.05, 0.1
        self.u_water_m_s, self.v_water_m_s, self.w_water_m_s = 1.5, 0.0, 0.0
        self.p_rad_s, self.q_rad_s, self.r_rad_s = 0.0, 0.0, 0.0


def odometry(t_us, **fields):
    msg = odometry_from_snapshot(Snap(t_us), session=4)
    for name, value in fields.items():
        if name in ("q0", "q1", "q2", "q3"):
            q = list(msg.q)
            q[int(name[1])] = value
            msg.q = q
        else:
            setattr(msg, name, value)
    return msg


HOSTILE = [
    ({"x": NAN}, "non_finite.x"),
    ({"z": INF}, "non_finite.z"),
    ({"vx": -INF}, "non_finite.vx"),
    ({"yawspeed": NAN}, "non_finite.yawspeed"),
    ({"q0": NAN}, "non_finite.q[0]"),
    ({"q0": 0.0, "q1": 0.0, "q2": 0.0, "q3": 0.0}, "quaternion_norm"),
    ({"q0": 2.0}, "quaternion_norm"),
    ({"x": 3.0e38}, "range.x"),
    ({"y": -1.0e6}, "range.y"),
    ({"z": 7000.0}, "range.z"),
    ({"z": -50.0}, "range.z"),
    ({"vy": 16.0}, "range.vy"),
    ({"rollspeed": 7.0}, "range.rollspeed"),
    ({"frame_id": mavlink.MAV_FRAME_BODY_FRD}, "frame_id"),
    ({"child_frame_id": mavlink.MAV_FRAME_LOCAL_NED}, "child_frame_id"),
    ({"quality": -1}, "quality_failed"),
    ({"time_usec": (1 << 53) + 1}, "range.time_usec"),
]


def over_the_wire(msg):
    """The message as the autopilot receives it: encoded by one endpoint, parsed by another."""
    a, b = memory_pair()
    MavEndpoint(a, 1, 25).send(msg)
    (received,) = MavEndpoint(b, 1, 1).poll()
    return received


@pytest.mark.parametrize("fields, reason", HOSTILE)
def test_a_hostile_state_sample_is_refused_with_its_reason_after_crossing_the_wire(fields, reason):
    decoder = StateDecoder()
    assert decoder.decode(over_the_wire(odometry(1_000_000, **fields))) is None
    assert decoder.counters.rejected == {reason: 1} and decoder.counters.accepted == 0


def test_the_same_sample_without_the_hostile_field_is_accepted():
    decoder = StateDecoder()
    assert decoder.decode(over_the_wire(odometry(1_000_000))) is not None
    assert decoder.counters.accepted == 1 and not decoder.counters.rejected


def make_firmware():
    mission = Mission.from_points([(0, 0, 5), (300, 0, 30), (300, 300, 40), (600, 300, 40)])
    params = ParamSet.default()
    return Firmware(build_frame_config(mission, params, "nps_auv_u1p5")), params["FS_TIMEOUT_MS"] * 1000


def run_frame(firmware, release_us):
    release_ns = release_us * 1000
    firmware.latch_inputs(0, release_ns)
    firmware.guidance_control(0, release_ns)
    firmware.write_outputs(0, release_ns)


def test_a_run_of_refused_samples_holds_the_last_valid_one_for_fs_timeout_then_fails_safe():
    firmware, fs_timeout_us = make_firmware()
    decoder = StateDecoder()
    t_us = 0
    for _ in range(6):                                  # three seconds of good samples
        sample = decoder.decode(over_the_wire(odometry(t_us)))
        firmware.offer_input(sample.nav)
        run_frame(firmware, t_us)
        t_us += FRAME_US
    last_valid_us = t_us - FRAME_US
    assert not firmware.in_failsafe and firmware.output != NEUTRAL_STOP
    timeline = []
    for i in range(12):                                 # six seconds of nothing but hostile samples
        fields, _ = HOSTILE[i % len(HOSTILE)]
        assert decoder.decode(over_the_wire(odometry(t_us, **fields))) is None   # never offered
        run_frame(firmware, t_us)
        used_us = firmware.last_info.t_us if firmware.last_info is not None else None
        timeline.append((t_us - last_valid_us, firmware.in_failsafe, firmware.output, used_us))
        t_us += FRAME_US
    for age_us, in_failsafe, output, used_us in timeline:
        if age_us <= fs_timeout_us:
            # The laws keep running on the last valid sample, never on a refused one.
            assert not in_failsafe and used_us == last_valid_us and output != NEUTRAL_STOP
        else:
            assert in_failsafe and output == NEUTRAL_STOP
    assert firmware.failsafe_entries == 1
    assert sum(1 for age_us, *_ in timeline if age_us <= fs_timeout_us) == fs_timeout_us // FRAME_US
    assert decoder.counters.rejected_total == 12 and decoder.counters.accepted == 6
    sample = decoder.decode(over_the_wire(odometry(t_us)))  # valid samples return
    firmware.offer_input(sample.nav)
    run_frame(firmware, t_us)
    assert not firmware.in_failsafe and firmware.failsafe_exits == 1 and firmware.output != NEUTRAL_STOP
