"""A ground station attached to a real two-process HIL run: the run in a thread, the station (pymavlink,
tests/gcs/mav_client.py) in the caller's thread, every message it receives recorded in arrival order."""
from __future__ import annotations

import socket
import threading
import time
from pathlib import Path

from mav_client import bound_port, gcs_connection, mavlink, mavutil, wait_for  # noqa: F401  (MAVLINK20 first)

from hil_sim.run_hil import run_two_process
from hil_sim.run_inproc import AutopilotSetup
from hil_sim.scenario import load_scenario

MAV_MODE_FLAG_SAFETY_ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED


class GcsSession:
    """`with GcsSession(out, ...) as s:` starts a pymavlink station on a free UDP port and the run with
    `--gcs udpout:` to it; on exit waits for the run (its exception, if any, is raised)."""

    def __init__(self, out: Path, scenario: str = "paper", realtime: bool = False, duration_s=None,
                 autopilot_args: tuple = (), param_overrides: tuple = (), sensors=None) -> None:
        self.out = Path(out)
        self.conn = gcs_connection("udpin:127.0.0.1:0")
        # A lockstep run streams a few thousand messages a second: room for a second or two of them.
        self.conn.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
        self.url = f"udpout:127.0.0.1:{bound_port(self.conn)}"
        self.received: list = []
        self._lock = threading.Lock()
        self.conn.message_hooks.append(self._record)
        self.record = None
        self.error: BaseException | None = None
        self._kwargs = dict(link="udp", out_dir=self.out, realtime=realtime, duration_s=duration_s,
                            autopilot_args=tuple(autopilot_args), gcs=self.url)
        self._scenario = scenario
        self._setup = AutopilotSetup(param_overrides=tuple(param_overrides), sensors=sensors)
        self._thread = threading.Thread(target=self._run, name="hil-run", daemon=True)

    def _record(self, _conn, msg) -> None:
        if msg.get_type() != "BAD_DATA":
            with self._lock:
                self.received.append(msg)

    def _run(self) -> None:
        try:
            self.record = run_two_process(load_scenario(self._scenario), self._setup, **self._kwargs)
        except BaseException as exc:        # re-raised in the test's thread
            self.error = exc

    def __enter__(self) -> GcsSession:
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        deadline = time.monotonic() + 60.0
        while self._thread.is_alive() and time.monotonic() < deadline:
            self.conn.recv_match(blocking=True, timeout=0.05)     # keep recording until the run ends
        self._thread.join(1.0)
        self.drain(0.2)
        self.conn.close()
        if self.error is not None and exc[0] is None:
            raise self.error

    @property
    def running(self) -> bool:
        return self._thread.is_alive()

    def drain(self, duration_s: float) -> None:
        """Receive (and record) for `duration_s`."""
        end = time.monotonic() + duration_s
        while time.monotonic() < end:
            self.conn.recv_match(blocking=True, timeout=max(0.0, end - time.monotonic()))

    def messages(self, kind: str) -> list:
        with self._lock:
            return [m for m in self.received if m.get_type() == kind]

    def wait_recorded(self, kind: str, condition=lambda m: True, timeout_s: float = 20.0, after: int = 0):
        """The first recorded `kind` message (from index `after` of the record on) meeting `condition`,
        receiving meanwhile; None after the timeout or once the run has ended without one."""
        deadline = time.monotonic() + timeout_s
        checked = after
        while True:
            with self._lock:
                fresh = self.received[checked:]
            checked += len(fresh)        # look at each message once: the record grows by thousands
            for m in fresh:
                if m.get_type() == kind and condition(m):
                    return m
            if time.monotonic() > deadline or not self.running:
                return None
            self.conn.recv_match(blocking=True, timeout=0.05)

    def mark(self) -> int:
        with self._lock:
            return len(self.received)

    def command(self, command: int, *params: float):
        """COMMAND_LONG to the autopilot; its COMMAND_ACK (or None)."""
        p = list(params) + [0.0] * (7 - len(params))
        start = self.mark()
        self.conn.mav.command_long_send(1, 1, command, 0, *p)
        return self.wait_recorded("COMMAND_ACK", lambda m: m.command == command, timeout_s=5.0, after=start)

    def statustexts(self) -> list[str]:
        """Every STATUSTEXT received, MAVLink 2 chunks joined by id."""
        texts, chunks = [], {}
        for m in self.messages("STATUSTEXT"):
            if m.id:
                if m.id not in chunks:
                    chunks[m.id] = []
                    texts.append(chunks[m.id])
                chunks[m.id].append(m.text)
            else:
                texts.append([m.text])
        return ["".join(parts) for parts in texts]


def read_tlog(path: Path) -> list:
    """Every message of a .tlog, read back by pymavlink."""
    log = mavutil.mavlink_connection(str(path), dialect="common")
    out = []
    while True:
        msg = log.recv_match()
        if msg is None:
            return out
        if msg.get_type() != "BAD_DATA":
            out.append(msg)
