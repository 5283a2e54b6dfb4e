"""Shared pieces of the fault, signing and allow-list tests: a fake clock, frames, UDP pairs."""
from __future__ import annotations

import contextlib
import time

from firmware_iface.codec import MavEndpoint
from firmware_iface.hil_messages import AutopilotMode, autopilot_heartbeat
from firmware_iface.links import open_link
from firmware_iface.links_memory import memory_pair

GENEROUS_TIMEOUT_S = 5.0


class FakeClock:
    """An injectable ns clock that moves only when told to."""

    def __init__(self, start_ns: int = 1_000_000_000) -> None:
        self.now_ns = start_ns

    def __call__(self) -> int:
        return self.now_ns

    def advance_ms(self, ms: float) -> None:
        self.now_ns += int(ms * 1_000_000)


def packets(count: int, size: int = 24) -> list[bytes]:
    """`count` distinct packets (the index in the first bytes), none starting with a MAVLink magic."""
    return [(b"P" + i.to_bytes(4, "big")).ljust(size, b".") for i in range(count)]


def heartbeat():
    return autopilot_heartbeat(AutopilotMode.MISSION, armed=True)


def drain(endpoint: MavEndpoint, want: int, timeout_s: float = GENEROUS_TIMEOUT_S) -> list:
    """Poll until `want` messages or the generous timeout; returns what came."""
    got: list = []
    deadline = time.monotonic() + timeout_s
    while len(got) < want and time.monotonic() < deadline:
        endpoint.link.wait_readable(0.02)
        got.extend(endpoint.poll())
    return got


def settle(endpoint: MavEndpoint, quiet_s: float = 0.15) -> list:
    """Poll until the link has been quiet for `quiet_s`; returns what came."""
    got: list = []
    deadline = time.monotonic() + GENEROUS_TIMEOUT_S
    quiet_until = time.monotonic() + quiet_s
    while time.monotonic() < min(deadline, quiet_until):
        endpoint.link.wait_readable(0.02)
        batch = endpoint.poll()
        if batch:
            got.extend(batch)
            quiet_until = time.monotonic() + quiet_s
    return got


@contextlib.contextmanager
def udp_links():
    """(bound link, connected link) over real loopback UDP; the connected side speaks first."""
    bound = open_link("udpin:127.0.0.1:0")
    connected = open_link(f"udpout:127.0.0.1:{bound.local_address[1]}")
    try:
        yield bound, connected
    finally:
        connected.close()
        bound.close()


def mem_links():
    return memory_pair("faults")
