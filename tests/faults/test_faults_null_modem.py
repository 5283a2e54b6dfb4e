"""Byte faults on the pty cable: dropped, corrupted and doubled bytes are resynchronised and counted."""
import time
from dataclasses import dataclass

import pytest

from firmware_iface.codec import MavEndpoint
from firmware_iface.fault_injection import ByteStreamFault, FaultSpec, byte_fault
from firmware_iface.hil_messages import odometry_from_snapshot
from firmware_iface.links import open_link
from hil_sim.null_modem import NullModem
from faults_helpers import GENEROUS_TIMEOUT_S, heartbeat

DATA = bytes(range(256)) * 40


def test_no_fault_text_means_no_fault_function():
    assert byte_fault(None) is None and byte_fault("") is None


@pytest.mark.parametrize("key", ["delay-ms=5", "jitter-ms=5", "reorder=0.1"])
def test_timing_faults_are_refused_on_a_byte_stream_by_name(key):
    with pytest.raises(ValueError, match=key.split("=")[0]):
        byte_fault(key)


@pytest.mark.parametrize("text, field, rate", [
    ("loss=0.05,seed=1", "bytes_dropped", 0.05),
    ("corrupt=0.02,seed=2", "bytes_corrupted", 0.02),
    ("dup=0.03,seed=3", "bytes_duplicated", 0.03),
])
def test_each_byte_fault_happens_at_about_its_rate_and_changes_the_length_as_it_should(text, field, rate):
    fault = byte_fault(text)
    out = fault("a->b", DATA)
    c = fault.counters["a->b"]
    assert c.bytes_seen == len(DATA)
    assert abs(getattr(c, field) / len(DATA) - rate) < rate * 0.25
    assert len(out) == len(DATA) - c.bytes_dropped + c.bytes_duplicated
    if field == "bytes_corrupted":
        flipped = [bin(x ^ y).count("1") for x, y in zip(DATA, out) if x != y]
        assert len(flipped) == c.bytes_corrupted and set(flipped) == {1}


def test_byte_faults_are_deterministic_per_seed_and_direction():
    def run(seed, direction):
        return byte_fault(f"loss=0.01,corrupt=0.01,dup=0.01,seed={seed}")(direction, DATA)

    assert run(4, "a->b") == run(4, "a->b")
    assert run(4, "a->b") != run(5, "a->b")
    assert run(4, "a->b") != run(4, "b->a")


def test_a_direction_not_listed_passes_untouched():
    fault = ByteStreamFault(FaultSpec(loss=1.0), directions=("a->b",))
    assert fault("b->a", DATA) == DATA and fault("a->b", DATA) == b""


def test_frames_through_a_noisy_pty_cable_are_resynchronised_and_the_damage_counted():
    fault = byte_fault("loss=0.0005,corrupt=0.0005,dup=0.0005,seed=8")
    with NullModem(fault=fault) as cable:
        with open_link(f"{cable.path_a},115200") as a, open_link(f"{cable.path_b},115200") as b:
            accepted = []
            sender = MavEndpoint(a, 1, 25)
            receiver = MavEndpoint(b, 1, 1, frame_tap=lambda direction, frame: accepted.append(frame))
            sent = []
            got = []
            for i in range(250):     # fewer than 256: no two frames alike (seq wraps)
                frame = sender.encode(heartbeat() if i % 2 else _odometry(i))
                sent.append(frame)
                a.send_bytes(frame)
                if i % 20 == 19:       # let the relay keep up, as a real line would drain
                    got += _drain(receiver, b)
            got += _drain(receiver, b, until_quiet_s=0.3)
    c = fault.counters["a->b"]
    damage = c.bytes_dropped + c.bytes_corrupted + c.bytes_duplicated
    assert c.bytes_seen == sum(len(f) for f in sent) and damage > 0
    # Each damaged byte spoils at most the frame it is in; no damaged frame is ever accepted.
    assert len(sent) - damage <= len(got) < len(sent)
    framer = receiver.stats()["framer"]
    assert framer["bad_crc"] > 0
    assert framer["bytes_in"] == framer["bytes_in_frames"] + framer["bytes_discarded"] + receiver.framer.pending_bytes
    # Every accepted frame is one that was sent, byte for byte, and in the order sent.
    assert accepted == [f for f in sent if f in set(accepted)] and len(accepted) == len(got)


@dataclass(frozen=True)
class _Snap:
    t_us: int
    north_m: float = 1.0
    east_m: float = 2.0
    depth_m: float = 3.0
    roll_rad: float = 0.0
    pitch_rad: float = 0.01
    heading_rad: float = 0.5
    u_water_m_s: float = 1.5
    v_water_m_s: float = 0.0
    w_water_m_s: float = 0.0
    p_rad_s: float = 0.0
    q_rad_s: float = 0.0
    r_rad_s: float = 0.01


def _odometry(i):
    return odometry_from_snapshot(_Snap(t_us=500_000 * i), session=1)


def _drain(receiver, link, until_quiet_s=0.05):
    got = []
    deadline = time.monotonic() + GENEROUS_TIMEOUT_S
    quiet_until = time.monotonic() + until_quiet_s
    while time.monotonic() < min(deadline, quiet_until):
        link.wait_readable(0.01)
        batch = receiver.poll()
        if batch:
            got += batch
            quiet_until = time.monotonic() + until_quiet_s
    return got
