"""Serial links over a REAL pty pair (hil_sim.null_modem) and pyserial's loop://."""
import time

from firmware_iface.codec import MavEndpoint
from firmware_iface.hil_messages import odometry_from_snapshot, simulator_heartbeat
from firmware_iface.links import open_link
from hil_sim.null_modem import NullModem
from link_helpers import GENEROUS_TIMEOUT_S, FakeSnapshot, collect


def read_exactly(link, count, timeout_s=GENEROUS_TIMEOUT_S) -> bytes:
    data = b""
    deadline = time.monotonic() + timeout_s
    while len(data) < count and time.monotonic() < deadline:
        link.wait_readable(0.05)
        data += link.recv_bytes()
    return data


def test_null_modem_carries_every_byte_value_both_ways_unchanged():
    every_byte = bytes(range(256)) * 4       # includes CR, LF, ^C, ^S, ^Q: the tty must be raw
    with NullModem() as cable:
        with open_link(f"{cable.path_a},115200") as a, open_link(f"{cable.path_b},115200") as b:
            a.send_bytes(every_byte)
            assert read_exactly(b, len(every_byte)) == every_byte
            b.send_bytes(every_byte[::-1])
            assert read_exactly(a, len(every_byte)) == every_byte[::-1]
        assert cable.counters.bytes_a_to_b == cable.counters.bytes_b_to_a == len(every_byte)
        assert cable.counters.bytes_dropped == 0


def test_a_side_may_close_and_reopen_its_device():
    with NullModem() as cable:
        with open_link(f"{cable.path_b},115200") as b:
            with open_link(f"{cable.path_a},115200") as a:
                a.send_bytes(b"first life")
                assert read_exactly(b, 10) == b"first life"
            with open_link(f"{cable.path_a},115200") as a:      # the "restarted process"
                a.send_bytes(b"second life")
                assert read_exactly(b, 11) == b"second life"
                b.send_bytes(b"welcome back")
                assert read_exactly(a, 12) == b"welcome back"
        assert cable.error is None


def test_null_modem_stops_cleanly_and_is_idempotent():
    cable = NullModem().start()
    assert cable.running
    cable.stop()
    assert not cable.running
    cable.stop()


def test_corrupted_byte_on_the_line_is_a_counted_bad_crc_and_the_next_frame_gets_through():
    corrupted = []

    def flip_one_byte_of_the_odometry_frame(direction, data):
        if direction == "a->b" and len(data) == 245 and not corrupted:
            corrupted.append(True)
            data = bytearray(data)
            data[20] ^= 0x55          # inside the ODOMETRY payload
            return bytes(data)
        return data

    with NullModem(fault=flip_one_byte_of_the_odometry_frame) as cable:
        with open_link(f"{cable.path_a},115200") as a, open_link(f"{cable.path_b},115200") as b:
            sender, receiver = MavEndpoint(a, 1, 25), MavEndpoint(b, 1, 1)
            sender.send(simulator_heartbeat(lockstep=False, running=True))
            assert len(collect(receiver, 1)) == 1
            sender.send(odometry_from_snapshot(FakeSnapshot(), session=1))
            time.sleep(0.05)   # let the frames cross the relay as separate chunks
            sender.send(simulator_heartbeat(lockstep=False, running=True))
            messages = collect(receiver, 1)
            assert corrupted
            assert [m.get_type() for m in messages] == ["HEARTBEAT"]
            stats = receiver.stats()
            assert stats["bad_crc"] >= 1
            assert stats["bytes_discarded"] == 245    # exactly the corrupted ODOMETRY frame
            assert stats["seq_lost"] == 1             # and the receiver knows one frame is missing


def test_loop_url_link_has_no_fd_but_still_waits_for_data():
    with open_link("loop://") as link:
        assert link.fileno() is None
        assert link.wait_readable(0.02) is False
        link.send_bytes(b"echo")
        assert link.wait_readable(GENEROUS_TIMEOUT_S) is True
        assert link.recv_bytes() == b"echo"
        assert (link.counters.bytes_out, link.counters.bytes_in) == (4, 4)


def test_bytes_sent_before_the_far_side_opens_are_not_echoed_back():
    # A cooked tty would echo them (and turn CR into LF): the sender would read its own frames.
    with NullModem() as cable:
        with open_link(f"{cable.path_a},115200") as a:
            a.send_bytes(b"early bird\r\n" * 10)
            assert read_exactly(a, 1, timeout_s=0.3) == b""
            with open_link(f"{cable.path_b},115200") as b:
                b.send_bytes(b"now open")
                assert read_exactly(a, 8) == b"now open"


def test_a_vanished_cable_is_counted_and_does_not_make_the_reader_spin():
    cable = NullModem().start()
    link = open_link(f"{cable.path_a},115200")
    try:
        cable.stop()                              # the far side of the line disappears
        spins = 0
        deadline = time.monotonic() + 0.3
        while time.monotonic() < deadline:
            link.wait_readable(0.05)
            assert link.recv_bytes() == b""
            spins += 1
        assert link.counters.recv_errors >= 1
        assert spins < 100                       # a wait sleeps after a failed read
    finally:
        link.close()
