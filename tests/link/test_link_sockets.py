"""UDP and TCP links over real loopback sockets: peers, replies, errors counted not raised."""
import time

from firmware_iface.links import open_link
from link_helpers import GENEROUS_TIMEOUT_S, free_udp_port


def recv_within(link, timeout_s=GENEROUS_TIMEOUT_S) -> bytes:
    deadline = time.monotonic() + timeout_s
    data = b""
    while not data and time.monotonic() < deadline:
        link.wait_readable(0.05)
        data = link.recv_bytes()
    return data


def test_udpin_replies_to_the_last_sender():
    with open_link("udpin:127.0.0.1:0") as server:
        url = f"udpout:127.0.0.1:{server.local_address[1]}"
        with open_link(url) as first, open_link(url) as second:
            first.send_bytes(b"from first")
            assert recv_within(server) == b"from first"
            server.send_bytes(b"to first")
            assert recv_within(first) == b"to first"

            second.send_bytes(b"from second")
            assert recv_within(server) == b"from second"
            server.send_bytes(b"to second")
            assert recv_within(second) == b"to second"
            assert recv_within(first, timeout_s=0.2) == b""   # the old peer hears nothing more
            assert server.peer == second.local_address


def test_udpin_send_before_anyone_spoke_is_counted_not_raised():
    with open_link("udpin:127.0.0.1:0") as server:
        server.send_bytes(b"nobody listens")
        assert server.counters.send_errors == 1
        assert "no peer" in server.counters.last_error
        assert server.counters.bytes_out == 0


def test_udpout_to_a_closed_port_counts_connection_refused():
    with open_link(f"udpout:127.0.0.1:{free_udp_port()}") as client:
        for _ in range(5):            # the ICMP refusal of one send surfaces on a later call
            client.send_bytes(b"hello?")
            client.recv_bytes()
            time.sleep(0.01)
        errors = client.counters.send_errors + client.counters.recv_errors
        assert errors >= 1
        assert "refused" in client.counters.last_error.lower()


def test_udp_counters_count_datagrams_and_bytes():
    with open_link("udpin:127.0.0.1:0") as server:
        with open_link(f"udpout:127.0.0.1:{server.local_address[1]}") as client:
            for size in (10, 20, 30):
                client.send_bytes(b"x" * size)
            received = b""
            deadline = time.monotonic() + GENEROUS_TIMEOUT_S
            while len(received) < 60 and time.monotonic() < deadline:
                server.wait_readable(0.05)
                received += server.recv_bytes()
            assert (client.counters.packets_out, client.counters.bytes_out) == (3, 60)
            assert (server.counters.packets_in, server.counters.bytes_in) == (3, 60)


def test_wait_readable_times_out_false_and_wakes_true():
    with open_link("udpin:127.0.0.1:0") as server:
        started = time.monotonic()
        assert server.wait_readable(0.05) is False
        assert time.monotonic() - started >= 0.04
        with open_link(f"udpout:127.0.0.1:{server.local_address[1]}") as client:
            client.send_bytes(b"wake")
            assert server.wait_readable(GENEROUS_TIMEOUT_S) is True
        assert server.fileno() is not None


def test_tcp_client_and_server_exchange_bytes_both_ways():
    with open_link("tcpin:127.0.0.1:0") as server:
        with open_link(f"tcp:127.0.0.1:{server.local_address[1]}") as client:
            client.send_bytes(b"ping")
            assert recv_within(server) == b"ping"
            server.send_bytes(b"pong")
            assert recv_within(client) == b"pong"


def test_tcpin_newest_client_replaces_the_old_one():
    with open_link("tcpin:127.0.0.1:0") as server:
        url = f"tcp:127.0.0.1:{server.local_address[1]}"
        with open_link(url) as old:
            old.send_bytes(b"old")
            assert recv_within(server) == b"old"
            with open_link(url) as new:
                new.send_bytes(b"new")
                assert recv_within(server) == b"new"
                server.send_bytes(b"for the new one")
                assert recv_within(new) == b"for the new one"
                assert server.connections_accepted == 2


def test_tcpin_send_without_client_is_counted_not_raised():
    with open_link("tcpin:127.0.0.1:0") as server:
        server.send_bytes(b"anyone?")
        assert server.counters.send_errors == 1
        assert "no client" in server.counters.last_error


def test_tcp_peer_going_away_is_counted_not_raised():
    with open_link("tcpin:127.0.0.1:0") as server:
        client = open_link(f"tcp:127.0.0.1:{server.local_address[1]}")
        client.send_bytes(b"hi")
        assert recv_within(server) == b"hi"
        client.close()
        deadline = time.monotonic() + GENEROUS_TIMEOUT_S
        while server.connected and time.monotonic() < deadline:
            server.wait_readable(0.05)
            server.recv_bytes()
        assert not server.connected
        server.send_bytes(b"gone")
        assert server.counters.send_errors >= 1
