"""Shared test doubles and helpers for the link tests (a plant snapshot, connected link pairs)."""
from __future__ import annotations

import contextlib
import socket
import time
from dataclasses import dataclass, replace

from firmware_iface.codec import MavEndpoint
from firmware_iface.hil_contract import (
    AUTOPILOT_COMPONENT_ID,
    AUTOPILOT_SYSTEM_ID,
    SIMULATOR_COMPONENT_ID,
    SIMULATOR_SYSTEM_ID,
)
from firmware_iface.links import open_link
from firmware_iface.links_memory import memory_pair
from hil_sim.null_modem import NullModem

GENEROUS_TIMEOUT_S = 5.0


@dataclass(frozen=True)
class FakeSnapshot:
    """Stands in for hil_sim.plant.PlantSnapshot (duck-typed by the encoders)."""

    t_us: int = 1_500_000
    north_m: float = 301.25
    east_m: float = -12.5
    depth_m: float = 31.0
    roll_rad: float = 0.01
    pitch_rad: float = -0.07
    heading_rad: float = 1.2
    u_m_s: float = 1.6
    v_m_s: float = 0.05
    w_m_s: float = 0.02
    p_rad_s: float = 0.001
    q_rad_s: float = -0.002
    r_rad_s: float = 0.03
    u_water_m_s: float = 1.5
    v_water_m_s: float = 0.04
    w_water_m_s: float = 0.01
    vn_m_s: float = 0.9
    ve_m_s: float = 1.3
    vd_m_s: float = 0.1
    rudder_rad: float = 0.05
    stern_plane_rad: float = -0.02
    propeller_rpm: float = 1200.0

    def with_(self, **changes) -> FakeSnapshot:
        return replace(self, **changes)


def collect(endpoint: MavEndpoint, count: int, timeout_s: float = GENEROUS_TIMEOUT_S) -> list:
    """Poll until `count` messages arrived or the (generous) timeout passed."""
    messages: list = []
    deadline = time.monotonic() + timeout_s
    while len(messages) < count and time.monotonic() < deadline:
        endpoint.link.wait_readable(0.05)
        messages.extend(endpoint.poll())
    return messages


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextlib.contextmanager
def hil_link_pair(kind: str):
    """(simulator endpoint, autopilot endpoint) joined over a real transport of `kind`."""
    cleanup = []
    try:
        if kind == "udp":
            autopilot_link = open_link("udpin:127.0.0.1:0")
            cleanup.append(autopilot_link)
            sim_link = open_link(f"udpout:127.0.0.1:{autopilot_link.local_address[1]}")
            cleanup.append(sim_link)
        elif kind == "tcp":
            autopilot_link = open_link("tcpin:127.0.0.1:0")
            cleanup.append(autopilot_link)
            sim_link = open_link(f"tcp:127.0.0.1:{autopilot_link.local_address[1]}")
            cleanup.append(sim_link)
        elif kind == "pty":
            cable = NullModem().start()
            cleanup.append(cable)
            sim_link = open_link(f"{cable.path_a},115200")
            cleanup.append(sim_link)
            autopilot_link = open_link(f"{cable.path_b},115200")
            cleanup.append(autopilot_link)
        elif kind == "mem":
            sim_link, autopilot_link = memory_pair("hil")
            cleanup.extend((sim_link, autopilot_link))
        else:
            raise ValueError(kind)
        sim = MavEndpoint(sim_link, SIMULATOR_SYSTEM_ID, SIMULATOR_COMPONENT_ID)
        autopilot = MavEndpoint(autopilot_link, AUTOPILOT_SYSTEM_ID, AUTOPILOT_COMPONENT_ID)
        yield sim, autopilot
    finally:
        for item in reversed(cleanup):
            if isinstance(item, NullModem):
                item.stop()
            else:
                item.close()
