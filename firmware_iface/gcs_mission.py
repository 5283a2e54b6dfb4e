"""The MAVLink mission microservice as a state machine with no I/O of its own.

    proto = MissionProtocol(home, mission, system_id=1, component_id=1)
    out = proto.handle(msg, now_us)      # a decoded mission message addressed to us -> what to send
    out += proto.tick(now_us)            # timeouts and re-requests
    update = proto.take_update()         # a new validated mission (or None = cleared) for the autopilot

`out` holds pymavlink messages and TextNotes (gcs_common). Times are integer µs of one monotonic clock
(wall time: the ground station's timeouts are wall time).

Upload (MISSION_COUNT -> MISSION_REQUEST_INT per item -> MISSION_ITEM_INT -> ... -> MISSION_ACK):
- COUNT > MAX_ITEMS: MAV_MISSION_NO_SPACE at once. COUNT 0: a clear (below). A COUNT for the fence or
  rally type: MAV_MISSION_UNSUPPORTED. A COUNT from another sender while an upload runs:
  MAV_MISSION_DENIED to it, the running upload continues; from the same sender: the upload restarts
  (its earlier COUNT or our first request was lost).
- Each item is checked on arrival (gcs_mission_items); a bad one ends the upload with its code
  (UNSUPPORTED, UNSUPPORTED_FRAME, INVALID_PARAM1, INVALID_PARAM5_X / 6_Y / 7, INVALID).
- Sequence: the expected item is stored; an item already stored (a retransmission that crossed our
  request) is a counted duplicate, answered by re-sending the current request; an item beyond the
  expected one (never requested) ends the upload with MAV_MISSION_INVALID_SEQUENCE.
- A legacy MISSION_ITEM is accepted in place of MISSION_ITEM_INT; from then on that upload is
  answered with legacy MISSION_REQUESTs (the sender is a legacy client).
- After ITEM_TIMEOUT without the expected item the request is re-sent, up to MAX_RETRIES times; then
  MAV_MISSION_OPERATION_CANCELLED and back to idle. A MISSION_ACK from the uploader mid-upload is its
  cancellation. A CLEAR_ALL from the uploader ends its upload first.
- The last item completes the upload: the whole mission is validated (autopilot.mission: zero-length and
  too steep legs, fewer than 2 waypoints: MAV_MISSION_INVALID), then ACCEPTED and queued for the
  autopilot. If that final ACK is lost the ground station re-sends the last item; we re-send the same
  ACK (within ACK_MEMORY) instead of refusing it.
- Whatever fails, the mission in force is untouched: nothing is swapped until the last item checks.
Download (MISSION_REQUEST_LIST -> MISSION_COUNT; MISSION_REQUEST_INT / legacy MISSION_REQUEST ->
MISSION_ITEM_INT / MISSION_ITEM; the ground station's final MISSION_ACK ends it): served from a snapshot
taken at REQUEST_LIST, so an upload that lands meanwhile cannot mix two missions in one download; a
request past the end gets MAV_MISSION_INVALID_SEQUENCE. Fence and rally lists are empty (count 0).
Clear (MISSION_CLEAR_ALL, or an upload of 0 items or of home alone) -> ACK; refused with
MAV_MISSION_DENIED while `clear_guard()` returns a reason (the service refuses it while armed).
Numbering (gcs_mission_items): item k is Mission.waypoints[k]; an uploaded item 0 in an absolute frame
is home (a QGC WPL file's first line) and the waypoints are then items 1..N of that upload.
Current item (MISSION_SET_CURRENT, MISSION_CURRENT): the item of waypoint k >= 1 is the end of leg k-1,
the waypoint being steered to; item 0, the start of the first leg, means "leg 0"; a DO_CHANGE_SPEED item
stands for the waypoint after it. Accepted requests are queued for the autopilot (`take_waypoint_request`:
the waypoint asked for; `take_leg_request`: the leg ending there) and answered with MISSION_CURRENT;
refused ones with a note and the unchanged MISSION_CURRENT. MISSION_CURRENT and MISSION_ITEM_REACHED carry
item numbers of the mission in force (`observe_progress` takes its legs, `item_reached_message` its
waypoints; a re-flight after COMPLETE maps its legs back before it calls them).
"""
from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

from autopilot.geo import GeoOrigin
from autopilot.mission import MAX_WAYPOINTS, Mission
from firmware_iface.gcs_common import (SEVERITY_ERROR, SEVERITY_INFO, SEVERITY_NOTICE, SEVERITY_WARNING, TextNote,
                                       enum_name, sender)
from firmware_iface.gcs_mission_items import (check_home_item, is_home_item, item_message, items_of_mission,
                                              mission_from_points, waypoint_from_item, waypoint_item_seqs, wire_item)

MAX_ITEMS = MAX_WAYPOINTS + 1          # an uploaded home (item 0 in an absolute frame) + the waypoints
TYPE_MISSION = mavlink.MAV_MISSION_TYPE_MISSION
TYPE_ALL = mavlink.MAV_MISSION_TYPE_ALL
UNKNOWN_TOTAL = 0xFFFF                  # MISSION_CURRENT.total when there is no mission

ACCEPTED = mavlink.MAV_MISSION_ACCEPTED
DENIED = mavlink.MAV_MISSION_DENIED
ERROR = mavlink.MAV_MISSION_ERROR
NO_SPACE = mavlink.MAV_MISSION_NO_SPACE
UNSUPPORTED = mavlink.MAV_MISSION_UNSUPPORTED
INVALID = mavlink.MAV_MISSION_INVALID
INVALID_SEQUENCE = mavlink.MAV_MISSION_INVALID_SEQUENCE
CANCELLED = mavlink.MAV_MISSION_OPERATION_CANCELLED


@dataclass(frozen=True, slots=True)
class MissionConfig:
    """Timing of the protocol (µs). The defaults follow mavlink.io's mission page and common clients:
    a 1.5 s item timeout and 5 retries (QGC and MAVProxy retry on the same order)."""

    item_timeout_us: int = 1_500_000
    max_retries: int = 5
    download_timeout_us: int = 5_000_000
    ack_memory_us: int = 5_000_000

    def __post_init__(self) -> None:
        for name in ("item_timeout_us", "download_timeout_us", "ack_memory_us"):
            value = getattr(self, name)
            if not isinstance(value, int) or value <= 0:
                raise ValueError(f"MissionConfig.{name} must be a positive integer of µs, got {value!r}")
        if not isinstance(self.max_retries, int) or self.max_retries < 0:
            raise ValueError(f"MissionConfig.max_retries must be an integer >= 0, got {self.max_retries!r}")


@dataclass(frozen=True, slots=True)
class MissionUpdate:
    """A mission change for the autopilot to swap in between frames. `mission` None: cleared."""

    mission: Mission | None
    item_count: int
    source: tuple


@dataclass
class _Upload:
    peer: tuple
    count: int
    next_seq: int
    points: list
    deadline_us: int
    retries: int = 0
    legacy: bool = False
    has_home: bool = False


@dataclass
class _Download:
    peer: tuple
    items: tuple
    deadline_us: int


class MissionProtocol:
    """See the module docstring. `clear_guard()` returns a reason to refuse a clear, or None;
    `run_state()` the MISSION_STATE of a mission not complete (NOT_STARTED, ACTIVE, PAUSED)."""

    def __init__(self, home: GeoOrigin, mission: Mission | None, *, system_id: int, component_id: int,
                 config: MissionConfig = MissionConfig(), clear_guard: Callable[[], str | None] | None = None,
                 run_state: Callable[[], int] | None = None) -> None:
        self.home = home
        self.config = config
        self.system_id = system_id
        self.component_id = component_id
        self.clear_guard = clear_guard
        self._mission = mission
        self._items = items_of_mission(mission, home)
        self._wp_items = waypoint_item_seqs(self._items)
        self._upload: _Upload | None = None
        self._download: _Download | None = None
        self._last_upload: tuple | None = None      # (peer, count, code, finished_us)
        self._update: MissionUpdate | None = None
        self._wp_request: int | None = None
        self._current_item = self._item_of_waypoint(1) if mission is not None else 0
        self._complete = False
        self.run_state = run_state if run_state is not None else (lambda: mavlink.MISSION_STATE_NOT_STARTED)
        self.counters: Counter = Counter()
        self.refused: Counter = Counter()

    # ---- what the autopilot reads ------------------------------------------------------------------
    @property
    def mission(self) -> Mission | None:
        """The mission in force as the ground station sees it (the last accepted one)."""
        return self._mission

    @property
    def item_count(self) -> int:
        """Items of the mission in force (its waypoints: home is not an item)."""
        return len(self._items)

    @property
    def uploading(self) -> bool:
        return self._upload is not None

    def take_update(self) -> MissionUpdate | None:
        """The pending mission change (at most one: a later one replaces an earlier), then None."""
        update, self._update = self._update, None
        return update

    def restore(self, mission: Mission | None) -> None:
        """Put `mission` back in force without handing it to the autopilot (it still flies it): the
        autopilot refused the update it took."""
        self._mission = mission
        self._items = items_of_mission(mission, self.home)
        self._wp_items = waypoint_item_seqs(self._items)
        self._update = None
        self._wp_request = None
        self._current_item = self._item_of_waypoint(1) if mission is not None else 0
        self._complete = False
        self.counters["restored"] += 1

    def take_leg_request(self) -> int | None:
        """The leg index a MISSION_SET_CURRENT / DO_SET_MISSION_CURRENT / MISSION_START asked for (the leg
        that ends at the waypoint asked for; leg 0 for waypoint 0), then None."""
        wp = self.take_waypoint_request()
        return None if wp is None else max(wp - 1, 0)

    def take_waypoint_request(self) -> int | None:
        """The same request as the waypoint index asked for (Mission.waypoints[k]), then None."""
        wp, self._wp_request = self._wp_request, None
        return wp

    @property
    def complete(self) -> bool:
        """Whether the autopilot's last observed frame had the mission complete."""
        return self._complete

    # ---- current item ------------------------------------------------------------------------------
    def request_current(self, seq: int) -> str | None:
        """Ask to steer to item `seq`; None when accepted (queued), else the reason it is refused."""
        if self._mission is None:
            return "no mission"
        if isinstance(seq, bool) or not isinstance(seq, int) or not 0 <= seq < len(self._items):
            return f"item {seq!r} is not an item of the mission (0..{len(self._items) - 1})"
        wp = next((k for k, s in enumerate(self._wp_items) if s >= seq), None)
        if wp is None:
            return f"item {seq} is not followed by a waypoint (the last waypoint is item {self._wp_items[-1]})"
        self._wp_request = wp
        self._current_item = self._item_of_waypoint(max(wp, 1))
        self._complete = False
        self.counters["set_current_accepted"] += 1
        return None

    def observe_progress(self, leg_index: int, mission_complete: bool) -> list:
        """Follow the autopilot's frame (FrameInfo.leg_index in the mission in force's legs, mission_complete);
        MISSION_CURRENT when the current item changes. Ignored while a change for the autopilot is still
        pending. Leg -1 (a re-flight's transit to waypoint 0) steers to item 0."""
        if self._mission is None or self._update is not None or self._wp_request is not None:
            return []
        item = self._item_of_waypoint(leg_index + 1)
        if (item, mission_complete) == (self._current_item, self._complete):
            return []
        self._current_item, self._complete = item, mission_complete
        return [self.mission_current_message()]

    def mission_current_message(self):
        """MISSION_CURRENT: seq = item steered to, total = item count (UINT16_MAX without a mission),
        mission_state, mission_mode."""
        if self._mission is None:
            state, seq, total = mavlink.MISSION_STATE_NO_MISSION, 0, UNKNOWN_TOTAL
        else:
            state = mavlink.MISSION_STATE_COMPLETE if self._complete else self.run_state()
            seq, total = self._current_item, len(self._items)
        mode = 1 if state == mavlink.MISSION_STATE_ACTIVE else 2
        return mavlink.MAVLink_mission_current_message(seq=seq, total=total, mission_state=state, mission_mode=mode)

    def item_of_waypoint(self, waypoint_index: int) -> int:
        """The item number of Mission.waypoints[waypoint_index] (clamped to the mission's waypoints)."""
        return self._item_of_waypoint(waypoint_index)

    def item_reached_message(self, waypoint_index: int):
        """MISSION_ITEM_REACHED for Mission.waypoints[waypoint_index] (its item number)."""
        return mavlink.MAVLink_mission_item_reached_message(seq=self._item_of_waypoint(waypoint_index))

    def _item_of_waypoint(self, waypoint_index: int) -> int:
        if not self._wp_items:
            return 0
        return self._wp_items[min(max(waypoint_index, 0), len(self._wp_items) - 1)]

    # ---- inbound -----------------------------------------------------------------------------------
    def handle(self, msg, now_us: int) -> list:
        """Run one decoded mission message addressed to us; returns what to send."""
        handler = _HANDLERS.get(msg.get_type())
        if handler is None:
            return []
        return handler(self, msg, now_us)

    def tick(self, now_us: int) -> list:
        """Timeouts: re-request an item, give up an upload, forget an abandoned download."""
        out: list = []
        up = self._upload
        if up is not None and now_us >= up.deadline_us:
            if up.retries >= self.config.max_retries:
                self.counters["upload_timeouts"] += 1
                out += self._fail(up, CANCELLED, f"mission upload timed out waiting for item {up.next_seq} of "
                                                 f"{up.count}", now_us)
            else:
                up.retries += 1
                up.deadline_us = now_us + self.config.item_timeout_us
                self.counters["re_requests"] += 1
                out.append(self._request(up))
        down = self._download
        if down is not None and now_us >= down.deadline_us:
            self.counters["downloads_abandoned"] += 1
            self._download = None
        return out

    # ---- upload ------------------------------------------------------------------------------------
    def _on_count(self, msg, now_us: int) -> list:
        peer, mtype = sender(msg), getattr(msg, "mission_type", TYPE_MISSION)
        if mtype != TYPE_MISSION:
            return self._refuse(peer, UNSUPPORTED, mtype, f"mission type {enum_name('MAV_MISSION_TYPE', mtype)}"
                                                          " not supported (no fence or rally points)")
        if self._upload is not None and self._upload.peer != peer:
            return self._refuse(peer, DENIED, mtype, f"mission upload refused: another upload (from system "
                                                     f"{self._upload.peer[0]}) is in progress")
        if self._upload is not None:
            self.counters["upload_restarts"] += 1
            self._upload = None
        count = int(msg.count)
        if count > MAX_ITEMS:
            return self._refuse(peer, NO_SPACE, mtype, f"mission upload refused: {count} items, the limit is "
                                                       f"{MAX_ITEMS} (home + {MAX_WAYPOINTS} waypoints)")
        if count == 0:
            return self._clear(peer, mtype)
        self.counters["uploads_started"] += 1
        self._upload = _Upload(peer=peer, count=count, next_seq=0, points=[],
                               deadline_us=now_us + self.config.item_timeout_us)
        return [self._request(self._upload)]

    def _on_item(self, msg, now_us: int) -> list:
        peer, mtype = sender(msg), getattr(msg, "mission_type", TYPE_MISSION)
        up = self._upload
        if up is None or up.peer != peer:
            return self._stray_item(msg, peer, mtype, now_us)
        if mtype != TYPE_MISSION:
            return self._fail(up, UNSUPPORTED, f"item {msg.seq} has mission type {mtype}, not a mission item",
                              now_us)
        seq = int(msg.seq)
        if seq < up.next_seq:
            self.counters["duplicate_items"] += 1
            return [self._request(up)]
        if seq != up.next_seq or seq >= up.count:
            return self._fail(up, INVALID_SEQUENCE, f"item {seq} arrived out of sequence (expected {up.next_seq}"
                                                    f" of {up.count})", now_us)
        if msg.get_type() == "MISSION_ITEM":
            up.legacy = True
            self.counters["legacy_items"] += 1
        self.counters["items_received"] += 1
        item = wire_item(msg)
        out: list = []
        if is_home_item(item):
            up.has_home = True
            fault, note = check_home_item(item, self.home)
            if note is not None:
                out.append(TextNote(SEVERITY_NOTICE, note))
        else:
            point, fault = waypoint_from_item(item, self.home)
            if fault is None:
                up.points.append(point)
        if fault is not None:
            return out + self._fail(up, fault.code, fault.text, now_us)
        up.next_seq += 1
        up.retries = 0
        up.deadline_us = now_us + self.config.item_timeout_us
        if up.next_seq < up.count:
            return out + [self._request(up)]
        return out + self._finish(up, now_us)

    def _finish(self, up: _Upload, now_us: int) -> list:
        if not up.points:       # home alone: a clear
            self._upload = None
            out = self._clear(up.peer, TYPE_MISSION)
            self._last_upload = (up.peer, up.count, out[0].type, now_us)
            return out
        mission, fault = mission_from_points(up.points, first_seq=1 if up.has_home else 0)
        if fault is not None:
            return self._fail(up, fault.code, fault.text, now_us)
        self._upload = None
        self._last_upload = (up.peer, up.count, ACCEPTED, now_us)
        self._install(mission, up.peer)
        self.counters["uploads_accepted"] += 1
        self.counters["uploads_with_home" if up.has_home else "uploads_without_home"] += 1
        how = "item 0 taken as home, items 1.." if up.has_home else "items 0.."
        return [self._ack(up.peer, ACCEPTED),
                TextNote(SEVERITY_INFO, f"mission accepted: {len(mission.waypoints)} waypoints ({how}"
                                        f"{up.count - 1})")]

    def _stray_item(self, msg, peer: tuple, mtype: int, now_us: int) -> list:
        last = self._last_upload
        if (last is not None and last[0] == peer and int(msg.seq) == last[1] - 1 and self._upload is None
                and now_us - last[3] <= self.config.ack_memory_us):
            self.counters["re_acks"] += 1
            return [self._ack(peer, last[2])]
        if self._upload is not None:
            return self._refuse(peer, DENIED, mtype, f"mission item refused: an upload from system "
                                                     f"{self._upload.peer[0]} is in progress")
        return self._refuse(peer, ERROR, mtype, f"mission item {msg.seq} refused: no upload in progress")

    def _fail(self, up: _Upload, code: int, text: str, now_us: int) -> list:
        """End the upload with an error ACK; the mission in force stays."""
        self._upload = None
        self._last_upload = (up.peer, up.count, code, now_us)
        self.counters["uploads_failed"] += 1
        self.refused[enum_name("MAV_MISSION_RESULT", code)] += 1
        return [self._ack(up.peer, code), TextNote(SEVERITY_ERROR, f"mission upload refused: {text}; "
                                                                   "previous mission kept")]

    def _request(self, up: _Upload):
        target = dict(target_system=up.peer[0], target_component=up.peer[1], seq=up.next_seq,
                      mission_type=TYPE_MISSION)
        if up.legacy:
            return mavlink.MAVLink_mission_request_message(**target)
        return mavlink.MAVLink_mission_request_int_message(**target)

    # ---- download ----------------------------------------------------------------------------------
    def _on_request_list(self, msg, now_us: int) -> list:
        peer, mtype = sender(msg), getattr(msg, "mission_type", TYPE_MISSION)
        if mtype != TYPE_MISSION:
            return [mavlink.MAVLink_mission_count_message(target_system=peer[0], target_component=peer[1], count=0,
                                                          mission_type=mtype)]
        self.counters["downloads_started"] += 1
        self._download = _Download(peer=peer, items=self._items, deadline_us=now_us + self.config.download_timeout_us)
        return [mavlink.MAVLink_mission_count_message(target_system=peer[0], target_component=peer[1],
                                                      count=len(self._items), mission_type=TYPE_MISSION)]

    def _on_request(self, msg, now_us: int) -> list:
        peer, mtype = sender(msg), getattr(msg, "mission_type", TYPE_MISSION)
        down = self._download
        items = down.items if down is not None and down.peer == peer else self._items
        seq = int(msg.seq)
        if mtype != TYPE_MISSION or seq >= len(items):
            count = len(items) if mtype == TYPE_MISSION else 0
            return self._refuse(peer, INVALID_SEQUENCE, mtype, f"mission item {seq} requested, the vehicle has "
                                                               f"{count} items")
        if down is not None and down.peer == peer:
            down.deadline_us = now_us + self.config.download_timeout_us
        self.counters["items_sent"] += 1
        return [item_message(items[seq], peer, as_int=msg.get_type() == "MISSION_REQUEST_INT")]

    def _on_ack(self, msg, now_us: int) -> list:
        peer = sender(msg)
        up = self._upload
        if up is not None and up.peer == peer:
            self._upload = None
            self.counters["uploads_cancelled_by_gcs"] += 1
            return [TextNote(SEVERITY_WARNING, f"mission upload cancelled by the ground station "
                                               f"({enum_name('MAV_MISSION_RESULT', msg.type)}) at item "
                                               f"{up.next_seq} of {up.count}; previous mission kept")]
        down = self._download
        if down is not None and down.peer == peer:
            self._download = None
            self.counters["downloads_completed" if msg.type == ACCEPTED else "downloads_failed_at_gcs"] += 1
            return []
        self.counters["stray_acks"] += 1
        return []

    # ---- clear, current, partial lists ----------------------------------------------------------
    def _on_clear_all(self, msg, now_us: int) -> list:
        peer, mtype = sender(msg), getattr(msg, "mission_type", TYPE_MISSION)
        if mtype not in (TYPE_MISSION, TYPE_ALL):
            return [self._ack(peer, ACCEPTED, mtype)]      # no fence or rally points are stored
        if self._upload is not None:
            if self._upload.peer != peer:
                return self._refuse(peer, DENIED, mtype, "mission clear refused: an upload is in progress")
            self._upload = None
            self.counters["upload_restarts"] += 1
        return self._clear(peer, mtype)

    def _clear(self, peer: tuple, mtype: int) -> list:
        reason = self.clear_guard() if self.clear_guard is not None else None
        if reason is not None:
            return self._refuse(peer, DENIED, mtype, f"mission clear refused: {reason}; mission kept")
        self._install(None, peer)
        self.counters["clears"] += 1
        return [self._ack(peer, ACCEPTED, mtype), TextNote(SEVERITY_INFO, "mission cleared")]

    def _on_set_current(self, msg, now_us: int) -> list:
        reason = self.request_current(int(msg.seq))
        if reason is not None:
            self.refused["set_current"] += 1
            return [TextNote(SEVERITY_ERROR, f"set current refused: {reason}"), self.mission_current_message()]
        return [self.mission_current_message()]

    def _on_partial(self, msg, now_us: int) -> list:
        return self._refuse(sender(msg), UNSUPPORTED, getattr(msg, "mission_type", TYPE_MISSION),
                            f"{msg.get_type()} not supported: upload or download the whole mission")

    # ---- helpers -----------------------------------------------------------------------------------
    def _install(self, mission: Mission | None, peer: tuple) -> None:
        self._mission = mission
        self._items = items_of_mission(mission, self.home)
        self._wp_items = waypoint_item_seqs(self._items)
        self._update = MissionUpdate(mission=mission, item_count=len(self._items), source=peer)
        self._wp_request = None
        self._current_item = self._item_of_waypoint(1) if mission is not None else 0
        self._complete = False

    def _ack(self, peer: tuple, code: int, mtype: int = TYPE_MISSION):
        return mavlink.MAVLink_mission_ack_message(target_system=peer[0], target_component=peer[1], type=code,
                                                   mission_type=mtype)

    def _refuse(self, peer: tuple, code: int, mtype: int, text: str) -> list:
        self.refused[enum_name("MAV_MISSION_RESULT", code)] += 1
        return [self._ack(peer, code, mtype), TextNote(SEVERITY_ERROR, text)]


_HANDLERS = {
    "MISSION_COUNT": MissionProtocol._on_count,
    "MISSION_ITEM_INT": MissionProtocol._on_item,
    "MISSION_ITEM": MissionProtocol._on_item,
    "MISSION_REQUEST_LIST": MissionProtocol._on_request_list,
    "MISSION_REQUEST_INT": MissionProtocol._on_request,
    "MISSION_REQUEST": MissionProtocol._on_request,
    "MISSION_ACK": MissionProtocol._on_ack,
    "MISSION_CLEAR_ALL": MissionProtocol._on_clear_all,
    "MISSION_SET_CURRENT": MissionProtocol._on_set_current,
    "MISSION_REQUEST_PARTIAL_LIST": MissionProtocol._on_partial,
    "MISSION_WRITE_PARTIAL_LIST": MissionProtocol._on_partial,
}
MISSION_MESSAGES = frozenset(_HANDLERS)
