"""In-memory links for unit tests: memory_pair() and mem:NAME."""
import threading
import time

import pytest

from firmware_iface.links import open_link
from firmware_iface.links_memory import memory_pair


def test_memory_pair_delivers_each_way():
    a, b = memory_pair()
    a.send_bytes(b"one")
    a.send_bytes(b"two")
    b.send_bytes(b"back")
    assert b.recv_bytes() == b"onetwo"
    assert b.recv_bytes() == b""
    assert a.recv_bytes() == b"back"
    assert (a.counters.packets_out, b.counters.packets_in) == (2, 2)


def test_mem_url_joins_the_first_two_opens_of_a_name():
    first = open_link("mem:bench-test")
    second = open_link("mem:bench-test")
    first.send_bytes(b"hi")
    assert second.recv_bytes() == b"hi"
    assert first.url == second.url == "mem:bench-test"


def test_wait_readable_blocks_until_another_thread_sends():
    a, b = memory_pair()
    threading.Timer(0.05, a.send_bytes, args=(b"late",)).start()
    started = time.monotonic()
    assert b.wait_readable(5.0) is True
    assert time.monotonic() - started < 4.0
    assert b.recv_bytes() == b"late"


def test_sending_to_a_closed_peer_is_counted():
    a, b = memory_pair()
    b.close()
    a.send_bytes(b"lost")
    assert a.counters.send_errors == 1


def test_inbox_capacity_overflow_is_counted_and_dropped():
    a, b = memory_pair(capacity_bytes=10)
    a.send_bytes(b"12345678")
    a.send_bytes(b"too much")
    assert a.counters.send_errors == 1
    assert b.recv_bytes() == b"12345678"


def test_using_a_closed_link_is_a_value_error():
    a, _ = memory_pair()
    a.close()
    with pytest.raises(ValueError, match="closed"):
        a.send_bytes(b"x")


def test_a_forwarding_link_is_the_seam_for_fault_injection():
    from firmware_iface.codec import MavEndpoint
    from firmware_iface.hil_messages import simulator_heartbeat
    from firmware_iface.links import ForwardingLink

    class DropEverySecondSend(ForwardingLink):
        sends = 0

        def send_bytes(self, data):
            self.sends += 1
            if self.sends % 2 == 0:
                return
            super().send_bytes(data)

    a, b = memory_pair()
    sender, receiver = MavEndpoint(DropEverySecondSend(a), 1, 25), MavEndpoint(b, 1, 1)
    for _ in range(6):
        sender.send(simulator_heartbeat(lockstep=True, running=True))
    assert len(receiver.poll()) == 3
    assert receiver.counters.seq_lost == 2      # frames 1 and 3 missing between 0, 2, 4
