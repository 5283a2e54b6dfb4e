"""A ground station built on pymavlink, driving the protocols the way MAVProxy's wp and param modules do
(mavwp.MAVWPLoader for QGC WPL files, mavparm.MAVParmDict for parameters), and a thread that runs a
GcsService on a real UDP link as the autopilot process would (poll + publish each frame, taking changes)."""
from __future__ import annotations

import os
import threading
import time

os.environ["MAVLINK20"] = "1"          # before pymavlink picks its wire version: the GCS link is MAVLink 2
from pymavlink import mavparm, mavutil, mavwp  # noqa: E402

from autopilot.params import ParamSet  # noqa: E402
from firmware_iface.codec import MavEndpoint  # noqa: E402
from firmware_iface.gcs_service import GcsService  # noqa: E402
from firmware_iface.links import open_link  # noqa: E402
from gcs_helpers import COMMAND, HOME, PAPER, TIMING, frame_info, nav_sample  # noqa: E402

mavlink = mavutil.mavlink
TIMEOUT_S = 5.0
FRAME_S = 0.05          # the runner's frame period: 20 Hz of wall time keeps the tests short


def gcs_connection(url: str):
    """A pymavlink connection as MAVProxy opens its --master (system 255, component 190)."""
    mavutil.set_dialect("common")
    return mavutil.mavlink_connection(url, source_system=255, source_component=190, dialect="common")


def bound_port(conn) -> int:
    return conn.port.getsockname()[1]


class ServiceRunner:
    """A GcsService on `url` in a thread: poll every few ms, publish a frame every FRAME_S, take the
    changes the ground station made (as the autopilot does between frames) into `taken`."""

    def __init__(self, url: str, mission=PAPER, params: ParamSet | None = None, **kwargs) -> None:
        self.link = open_link(url)
        self.service = GcsService(MavEndpoint(self.link, 1, 1), params or ParamSet.default(), mission, HOME, **kwargs)
        self.taken: dict[str, list] = {"params": [], "missions": [], "legs": []}
        self.lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="gcs-service", daemon=True)
        self.error: BaseException | None = None

    def __enter__(self) -> ServiceRunner:
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join(TIMEOUT_S)
        self.link.close()
        if self.error is not None:
            raise self.error

    def _run(self) -> None:
        try:
            next_frame = time.monotonic()
            while not self._stop.is_set():
                now_us = time.monotonic_ns() // 1000
                with self.lock:
                    self.service.poll(now_us)
                    if time.monotonic() >= next_frame:
                        next_frame += FRAME_S
                        self._frame(now_us)
                self.link.wait_readable(0.002)
        except BaseException as exc:      # surfaced in __exit__: a test must not pass over a dead service
            self.error = exc

    def _frame(self, now_us: int) -> None:
        service = self.service
        for key, take in (("params", service.take_param_change), ("missions", service.take_mission_change),
                          ("legs", service.take_leg_request)):
            change = take()
            if change is not None:
                self.taken[key].append(change)
        service.publish(now_us, nav_sample(), frame_info(), COMMAND, TIMING)

    def stats(self) -> dict:
        with self.lock:
            return self.service.stats()

    def wait_taken(self, key: str, until=bool, timeout_s: float = TIMEOUT_S) -> list:
        """What the autopilot side took under `key`, once `until(taken)` holds (or the timeout passed).
        Changes accepted between two frames are taken as one (the newest set), so wait on content."""
        deadline = time.monotonic() + timeout_s
        while True:
            with self.lock:
                taken = list(self.taken[key])
            if until(taken) or time.monotonic() > deadline:
                return taken
            time.sleep(0.01)


def wait_for(conn, types, timeout_s: float = TIMEOUT_S, condition=None):
    """The next message of `types` (meeting `condition`) within the timeout, or None."""
    deadline = time.monotonic() + timeout_s
    while True:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return None
        msg = conn.recv_match(type=types, blocking=True, timeout=remaining)
        if msg is not None and (condition is None or condition(msg)):
            return msg


def as_int_item(item):
    """MISSION_ITEM -> MISSION_ITEM_INT as MAVProxy converts before answering a MISSION_REQUEST_INT."""
    return mavlink.MAVLink_mission_item_int_message(
        item.target_system, item.target_component, item.seq, item.frame, item.command, item.current,
        item.autocontinue, item.param1, item.param2, item.param3, item.param4, int(item.x * 1.0e7),
        int(item.y * 1.0e7), item.z, item.mission_type)


def default_answer(conn, request, item) -> list:
    return [as_int_item(item) if request.get_type() == "MISSION_REQUEST_INT" else item]


def upload(conn, loader: mavwp.MAVWPLoader, answer=default_answer, count: int | None = None,
           timeout_s: float = TIMEOUT_S):
    """MISSION_COUNT, then answer every request from the loader (via `answer`), until a MISSION_ACK.
    Returns (ack type or None on timeout, [(request type, seq), ...])."""
    conn.mav.mission_count_send(conn.target_system, conn.target_component,
                                loader.count() if count is None else count, mavlink.MAV_MISSION_TYPE_MISSION)
    requests = []
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        msg = wait_for(conn, ["MISSION_REQUEST", "MISSION_REQUEST_INT", "MISSION_ACK"], deadline - time.monotonic())
        if msg is None:
            break
        if msg.get_type() == "MISSION_ACK":
            return msg.type, requests
        requests.append((msg.get_type(), msg.seq))
        item = loader.wp(msg.seq)
        if item is None:
            continue
        item.target_system, item.target_component = conn.target_system, conn.target_component
        for reply in answer(conn, msg, item):
            conn.mav.send(reply)
    return None, requests


def download(conn, use_int: bool = True) -> mavwp.MAVWPLoader:
    """MISSION_REQUEST_LIST, every item by request (re-requested on a timeout), then the final ACK."""
    conn.waypoint_request_list_send()
    count = wait_for(conn, "MISSION_COUNT")
    assert count is not None, "no MISSION_COUNT"
    loader = mavwp.MAVWPLoader(target_system=conn.target_system, target_component=conn.target_component)
    for seq in range(count.count):
        for _attempt in range(3):
            if use_int:
                conn.mav.mission_request_int_send(conn.target_system, conn.target_component, seq, 0)
            else:
                conn.waypoint_request_send(seq)
            item = wait_for(conn, ["MISSION_ITEM_INT", "MISSION_ITEM"], 1.0, lambda m, s=seq: m.seq == s)
            if item is not None:
                break
        assert item is not None, f"item {seq} never came"
        if item.get_type() == "MISSION_ITEM_INT":
            item = mavlink.MAVLink_mission_item_message(
                item.target_system, item.target_component, item.seq, item.frame, item.command, item.current,
                item.autocontinue, item.param1, item.param2, item.param3, item.param4, item.x * 1e-7, item.y * 1e-7,
                item.z, item.mission_type)
        loader.add(item)
    conn.mav.mission_ack_send(conn.target_system, conn.target_component, mavlink.MAV_MISSION_ACCEPTED, 0)
    return loader


def fetch_params(conn, timeout_s: float = TIMEOUT_S) -> tuple[mavparm.MAVParmDict, dict]:
    """PARAM_REQUEST_LIST, then missing indices re-requested one by one (MAVProxy's fetch_check);
    returns the values by name and the PARAM_VALUE messages by index."""
    conn.param_fetch_all()
    params = mavparm.MAVParmDict()
    by_index: dict = {}
    count = None
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and (count is None or len(by_index) < count):
        msg = wait_for(conn, "PARAM_VALUE", 1.0)
        if msg is None and count is not None:
            for index in set(range(count)) - set(by_index):
                conn.param_fetch_one(index)
            continue
        if msg is None:
            continue
        count = msg.param_count
        by_index[msg.param_index] = msg
        params[msg.param_id] = msg.param_value
    return params, by_index


def read_param(conn, name: str):
    conn.param_fetch_one(name)
    return wait_for(conn, "PARAM_VALUE", condition=lambda m: m.param_id == name)
