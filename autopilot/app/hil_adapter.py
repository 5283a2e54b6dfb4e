"""The autopilot's edge to the HIL link (docs/hil-interface.md): what both modes share.

    state sample (ODOMETRY) -> StateDecoder -> NavInput -> Firmware.offer_input
    Firmware.write_outputs -> ActuatorCommand -> HIL_ACTUATOR_CONTROLS (time_usec = the sample's stamp)
    HEARTBEAT at 1 Hz of wall time (and at once when the mode changes)

The edge holds no control logic. It owns the Firmware (built around the pure frame law, with the edge's
output and telemetry callbacks) and composes the executive's task table from Firmware's task bodies plus
its own I/O rows, so Firmware itself stays free of I/O. The two drivers are `LockstepEdge`
(autopilot/app/hil_lockstep.py: one frame per sample stamp) and `RealtimeEdge` (hil_realtime.py: 2 Hz on
the wall clock, latching the newest sample).

Sensor mode (contract "Sensor mode"): when a stream starts with a boundary marker instead of a navigation
solution, the Firmware is rebuilt with its navigation filter; ATTITUDE, SCALED_PRESSURE, the DVL's
velocity-only ODOMETRY and GPS_INPUT are decoded into samples (firmware_iface/hil_sensors.py), kept until
the boundary (at most NAV_SAMPLES_MAX, beyond that counted) and offered to the Firmware before the frame
of that boundary runs. Refused sensor messages are counted by reason.

Streams and sessions (contract §9): the first valid sample starts a stream; a sample whose session
number (reset_counter) differs, or whose stamp is 0 after later stamps of the same session (every
session's time starts at 0), starts a new stream: the firmware's input history and laws are reset and the
mission starts again, without a restart of this process. Any other stamp older than the newest one seen
is a late datagram: ignored and counted as stale. Refused samples are counted by the decoder, by reason.

Link loss (contract §11) is reported as FAILSAFE: HEARTBEAT custom_mode 2, one log line, a counter and an
event with the wall time, so a test or an operator can see when it was engaged and left.

Ground station (optional, `gcs=GcsBridge`, autopilot/app/gcs_link.py): the drivers call its poll / commit /
after_frame; `reconfigure`, `steer_to_leg` and `restart_from_waypoint` are how it changes the Firmware between
frames. Disarmed (by the ground station), the mode is STANDBY and the answers say disarmed (the simulator then applies
planes neutral, propeller stopped, which is also what the Firmware commands); with a stream and neither
complete nor in failsafe, the mode is the bridge's (`selected_mode`: STANDBY, MISSION, HOLD, SURFACE).
"""
from __future__ import annotations

import logging
from collections import Counter, deque
from dataclasses import asdict, dataclass, field

from firmware_iface.platform.frame_log import FrameLog
from autopilot.executive import Task
from autopilot.firmware import (BUDGET_CONTROL_US, BUDGET_GUIDANCE_US, BUDGET_NAV_US, BUDGET_TELEMETRY_US,
                                BUDGET_WRITE_US, NAV_SAMPLES_MAX, Firmware)
from autopilot.frame import FrameConfig
from firmware_iface.codec import MavEndpoint
from firmware_iface.hil_contract import DEFAULT_SCALING, HEARTBEAT_PERIOD_US, ActuatorScaling
from firmware_iface.hil_sensors import SensorDecodeCounters, decode_sensor, is_boundary, is_dvl, merge_dvl
from firmware_iface.hil_state import StateSample
from firmware_iface.hil_messages import (
    SIMULATOR_CUSTOM_MODE_LOCKSTEP,
    AutopilotMode,
    StateDecoder,
    actuator_controls_from_command,
    autopilot_heartbeat,
    decode_heartbeat,
    simulator_heartbeat,
)

log = logging.getLogger("auv-autopilot")

EVENT_LOG_SIZE = 64
HEARTBEAT_PERIOD_NS = HEARTBEAT_PERIOD_US * 1000
# What the reference simulator's HEARTBEAT says once it has stopped stepping (MAV_STATE_STANDBY).
SIM_STOPPED_STATUS = simulator_heartbeat(lockstep=True, running=False).system_status
SENSOR_MESSAGES = frozenset({"ATTITUDE", "SCALED_PRESSURE", "GPS_INPUT"})


@dataclass(frozen=True)
class BoundaryStamp:
    """Sensor mode's frame boundary, in the place of a NavInput: only its time stamp."""

    t_us: int


@dataclass
class EdgeCounters:
    """What the edge did with the stream (the decoder counts refusals by reason on its own)."""

    samples_valid: int = 0
    samples_stale: int = 0
    frames_answered: int = 0
    duplicates_answered: int = 0
    samples_not_due: int = 0
    boundaries: int = 0          # sensor mode, real time: boundary markers (stream and clock, no frame)
    streams: int = 0
    new_streams: int = 0
    answers_sent: int = 0
    heartbeats_sent: int = 0
    hil_state_messages: int = 0
    mode_mismatch: int = 0
    peer_heartbeats: Counter = field(default_factory=Counter)
    other_messages: Counter = field(default_factory=Counter)


class HilEdge:
    """Shared part of the two HIL drivers; see the module docstring. Subclasses set `lockstep` and
    implement `handle_sample`, `answer_stamp_us` and `run`."""

    lockstep: bool = True

    def __init__(self, endpoint: MavEndpoint, cfg: FrameConfig, *, now_ns, perf_ns,
                 scaling: ActuatorScaling = DEFAULT_SCALING, gcs=None) -> None:
        self.endpoint = endpoint
        self.cfg = cfg
        self.params_initial = cfg.params
        self.scaling = scaling
        self._now_ns = now_ns
        self._perf_ns = perf_ns
        self.firmware = Firmware(cfg, on_output=self._on_output)
        self.decoder = StateDecoder()
        self.counters = EdgeCounters()
        self.frame_log = FrameLog()
        self.fs_timeout_ns = int(cfg.params["FS_TIMEOUT_MS"]) * 1_000_000
        self.session: int | None = None
        self.last_stamp_us: int | None = None
        self.last_valid_rx_ns: int | None = None
        self.last_answer_stamp_us: int | None = None
        self.mission_complete = False
        self.mission_complete_t_us: int | None = None
        self.in_failsafe = False
        self.failsafe_entries = 0
        self.failsafe_exits = 0
        self.sim_stopped_ns: int | None = None
        self.events: deque = deque(maxlen=EVENT_LOG_SIZE)
        self._next_heartbeat_ns: int | None = None
        self._control_ns = 0
        self._guidance_ns = 0
        self._drain_started_ns = 0
        self._mismatch_logged = False
        self.busy_ns = Counter()
        self.sensor_decode = SensorDecodeCounters()
        self._sensor_buffer: list = []
        self.sensor_samples_dropped = 0
        self.gcs = gcs
        if gcs is not None:
            gcs.bind(self)

    # ---- changes between frames (the ground-station wiring) ------------------------------------------
    def reconfigure(self, cfg: FrameConfig, restart: bool) -> None:
        """Swap the FrameConfig (Firmware.reconfigure); restart: a new mission, flown from its start."""
        self.cfg = cfg
        self.firmware.reconfigure(cfg, restart=restart)
        self.fs_timeout_ns = int(cfg.params["FS_TIMEOUT_MS"]) * 1_000_000
        if restart:
            self._mission_restarted("new_mission")
        else:
            self._event("params_applied")

    def steer_to_leg(self, leg_index: int) -> None:
        """Firmware.steer_to_leg (ValueError for a leg the mission does not have)."""
        self.firmware.steer_to_leg(leg_index)
        self._mission_restarted("leg_set", leg=leg_index)

    def restart_from_waypoint(self, waypoint_index: int) -> None:
        """Firmware.restart_from_waypoint (a re-flight, e.g. after COMPLETE; ValueError with the reason)."""
        self.firmware.restart_from_waypoint(waypoint_index)
        self.cfg = self.firmware.cfg
        self._mission_restarted("mission_refly", waypoint=waypoint_index)

    def _mission_restarted(self, event: str, **details) -> None:
        self.mission_complete = False
        self.mission_complete_t_us = None
        self._event(event, **details)

    # ---- the task table (Firmware's bodies + the edge's I/O rows) -----------------------------------
    def base_table(self, latch: Task, navigation=None) -> tuple[Task, ...]:
        """[navigation] -> latch (given) -> guidance -> control (both timed) -> write_outputs -> telemetry
        (slack). navigation: the navigation row's body; by default the Firmware's own when it navigates.
        The rows call the Firmware in force when they run (a new stream may rebuild it)."""
        fw = self.firmware
        if navigation is None and fw.navigation:
            navigation = fw.navigation_task
        nav = (Task("navigation", 1, BUDGET_NAV_US, navigation),) if navigation is not None else ()
        return nav + (
            latch,
            Task("guidance", 1, BUDGET_GUIDANCE_US, self._timed_guidance),
            Task("control", 1, BUDGET_CONTROL_US, self._timed_control),
            Task("write_outputs", 1, BUDGET_WRITE_US, self._write_outputs),
            Task("telemetry", 1, BUDGET_TELEMETRY_US, self._telemetry, slack=True),
        )

    def _write_outputs(self, frame: int, release_ns: int) -> None:
        self.firmware.write_outputs(frame, release_ns)

    def _timed_guidance(self, frame: int, release_ns: int) -> None:
        p0 = self._perf_ns()
        self.firmware.guidance(frame, release_ns)
        self._guidance_ns = self._perf_ns() - p0

    def _timed_control(self, frame: int, release_ns: int) -> None:
        p0 = self._perf_ns()
        self.firmware.control(frame, release_ns)
        self._control_ns = self._guidance_ns + self._perf_ns() - p0
        self.busy_ns["laws"] += self._control_ns

    def _telemetry(self, frame: int, release_ns: int) -> None:
        info = self.firmware.last_info
        if info is not None:
            self.frame_log.append(info, self.firmware.output, self._control_ns / 1000.0,
                                  t_us=self.last_answer_stamp_us, nav=self.firmware.latched,
                                  estimate=self.firmware.nav_estimate)

    # ---- output --------------------------------------------------------------------------------------
    def answer_stamp_us(self, firmware_t_us: int) -> int:
        """The simulator's stamp of the sample the frame used (subclasses map it)."""
        raise NotImplementedError

    def _on_output(self, cmd, firmware_t_us: int) -> None:
        """Firmware's write_outputs: report mode changes, then encode and send the frame's answer."""
        self.observe_failsafe()
        stamp = self.answer_stamp_us(firmware_t_us)
        info = self.firmware.last_info
        if info is not None and info.mission_complete and not self.mission_complete:
            self.mission_complete = True
            self.mission_complete_t_us = stamp
            self._event("mission_complete")
            log.info("mission complete at sample t = %.2f s", stamp / 1e6)
            # Before the answer, so that a simulator told to stop on completion learns it at t_k.
            self.send_heartbeat()
        p0 = self._perf_ns()
        msg = actuator_controls_from_command(cmd, stamp, armed=self.firmware.armed and not self.mission_complete,
                                             lockstep=self.lockstep, mission_complete=self.mission_complete,
                                             scaling=self.scaling)
        self.endpoint.send(msg)
        self.busy_ns["encode_send"] += self._perf_ns() - p0
        self.counters.answers_sent += 1
        self.last_answer_stamp_us = stamp
        self.store_answer(stamp, msg)

    def store_answer(self, stamp_us: int, msg) -> None:
        """Keep the frame's answer (lockstep re-sends it for a duplicate sample)."""

    def mode(self) -> AutopilotMode:
        if self.last_valid_rx_ns is None:
            return AutopilotMode.STANDBY
        if self.mission_complete:
            return AutopilotMode.COMPLETE
        if self.in_failsafe:
            return AutopilotMode.FAILSAFE
        if self.gcs is not None:
            return self.gcs.selected_mode()
        if not self.firmware.armed:
            return AutopilotMode.STANDBY
        return AutopilotMode.MISSION

    def send_heartbeat(self) -> None:
        mode = self.mode()
        armed = self.firmware.armed and mode in (AutopilotMode.MISSION, AutopilotMode.FAILSAFE, AutopilotMode.HOLD)
        self.endpoint.send(autopilot_heartbeat(mode, armed=armed))
        self.counters.heartbeats_sent += 1

    def heartbeat_if_due(self, now_ns: int) -> None:
        """HEARTBEAT at 1 Hz of wall time (a late one does not cause a burst)."""
        if self._next_heartbeat_ns is None or now_ns >= self._next_heartbeat_ns:
            self.send_heartbeat()
            nxt = (now_ns if self._next_heartbeat_ns is None else self._next_heartbeat_ns) + HEARTBEAT_PERIOD_NS
            self._next_heartbeat_ns = nxt if nxt > now_ns else now_ns + HEARTBEAT_PERIOD_NS

    # ---- input ---------------------------------------------------------------------------------------
    def drain(self) -> None:
        """Read and handle everything the link holds now; never raises for what the peer sends."""
        p0 = self._drain_started_ns = self._perf_ns()
        for msg in self.endpoint.poll():
            kind = msg.get_type()
            if kind in SENSOR_MESSAGES or (kind == "ODOMETRY" and is_dvl(msg)):
                self._on_sensor_message(msg, kind)
            elif kind == "ODOMETRY" and is_boundary(msg):
                self._on_sample(StateSample(nav=BoundaryStamp(int(msg.time_usec)), session=int(msg.reset_counter)))
            elif kind == "ODOMETRY":
                sample = self.decoder.decode(msg)
                if sample is not None:
                    self._on_sample(sample)
            elif kind == "HEARTBEAT":
                self._on_heartbeat(msg)
            elif kind == "HIL_STATE_QUATERNION":
                self.counters.hil_state_messages += 1
            else:
                self.counters.other_messages[kind] += 1
        self.busy_ns["drain"] += self._perf_ns() - p0

    def _on_sensor_message(self, msg, kind: str) -> None:
        sample, reason = decode_sensor(msg)
        self.sensor_decode.count(kind, reason)
        if sample is None:
            return
        if len(self._sensor_buffer) >= NAV_SAMPLES_MAX:
            self.sensor_samples_dropped += 1
            return
        self._sensor_buffer.append(sample)

    def take_sensor_samples(self) -> list:
        """The sensor samples received since the last call, DVL tracks of one ping joined."""
        samples = merge_dvl(self._sensor_buffer)
        self._sensor_buffer = []
        return samples

    def _is_new_stream(self, sample) -> bool:
        if self.session is None or sample.session != self.session:
            return True
        return sample.nav.t_us == 0 and (self.last_stamp_us or 0) > 0

    def _on_sample(self, sample) -> None:
        t_us = sample.nav.t_us
        if self._is_new_stream(sample):
            self._start_stream(sample)
        elif t_us < self.last_stamp_us:
            self.counters.samples_stale += 1
            return
        now = self._now_ns()
        self.last_valid_rx_ns = now
        self.last_stamp_us = t_us
        self.counters.samples_valid += 1
        if self.lockstep and self.in_failsafe:
            self._leave_failsafe()
        self.handle_sample(sample.nav, now)

    def _start_stream(self, sample) -> None:
        navigation = isinstance(sample.nav, BoundaryStamp)
        if navigation != self.firmware.navigation:
            armed = self.firmware.armed
            self.firmware = Firmware(self.cfg, on_output=self._on_output, navigation=navigation)
            self.firmware.armed = armed
            self.on_new_stream()
            log.info("sensor stream: the navigation filter %s", "runs" if navigation else "is off")
        first = self.session is None
        self.session = sample.session
        self.last_stamp_us = None
        self.counters.streams += 1
        if first:
            self._event("stream_started", session=sample.session)
            log.info("state stream started (session %d, t = %.2f s)", sample.session, sample.nav.t_us / 1e6)
            return
        self.counters.new_streams += 1
        self.firmware.reset_session()
        if self.gcs is not None:
            self.gcs.mission_restarted()
        self.mission_complete = False
        self.mission_complete_t_us = None
        self.last_answer_stamp_us = None
        self.on_new_stream()
        self._event("new_stream", session=sample.session)
        log.warning("new simulator stream (session %d, t = %.2f s): mission restarted", sample.session,
                    sample.nav.t_us / 1e6)

    def on_new_stream(self) -> None:
        """Subclass hook: forget what belonged to the previous stream."""

    def handle_sample(self, nav, rx_ns: int) -> None:
        raise NotImplementedError

    def _on_heartbeat(self, msg) -> None:
        beat, _reason = decode_heartbeat(msg)
        if beat is None:
            self.counters.other_messages["HEARTBEAT(malformed)"] += 1
            return
        self.counters.peer_heartbeats[beat.role] += 1
        if beat.role != "simulator":
            return
        if beat.system_status == SIM_STOPPED_STATUS:
            self.sim_stopped_ns = self._now_ns()
        sim_lockstep = bool(beat.custom_mode & SIMULATOR_CUSTOM_MODE_LOCKSTEP)
        if sim_lockstep != self.lockstep:
            self.counters.mode_mismatch += 1
            if not self._mismatch_logged:
                self._mismatch_logged = True
                log.error("mode mismatch: the simulator runs %s but this autopilot %s",
                          "in lockstep" if sim_lockstep else "in real time",
                          "in lockstep" if self.lockstep else "in real time")

    # ---- link loss -----------------------------------------------------------------------------------
    def observe_failsafe(self) -> None:
        """Called at each frame's output; the real-time driver follows Firmware's stale-input failsafe."""

    def _enter_failsafe(self, silent_ns: int) -> None:
        self.in_failsafe = True
        self.failsafe_entries += 1
        self._event("failsafe_enter", silent_ms=round(silent_ns / 1e6, 1))
        log.warning("FAILSAFE: no valid state sample for %.2f s (timeout %.2f s): planes neutral, propeller "
                    "stopped", silent_ns / 1e9, self.fs_timeout_ns / 1e9)
        self.send_heartbeat()

    def _leave_failsafe(self) -> None:
        self.in_failsafe = False
        self.failsafe_exits += 1
        self._event("failsafe_exit")
        log.warning("failsafe left: valid state samples again, mission resumed")
        self.send_heartbeat()

    def _event(self, name: str, **details) -> None:
        self.events.append({"event": name, "wall_ns": self._now_ns(), "sample_t_us": self.last_stamp_us, **details})

    # ---- reporting -----------------------------------------------------------------------------------
    def stats(self) -> dict:
        """Everything autopilot_stats.json holds about the edge (the driver adds its own keys)."""
        counters = asdict(self.counters)
        counters["peer_heartbeats"] = dict(self.counters.peer_heartbeats)
        counters["other_messages"] = dict(self.counters.other_messages)
        fw = self.firmware
        return {
            "mode": "lockstep" if self.lockstep else "realtime",
            "link": self.endpoint.link.url,
            "session": self.session,
            "counters": counters,
            "state_accepted": self.decoder.counters.accepted,
            "state_refused": dict(self.decoder.counters.rejected),
            "state_refused_total": self.decoder.counters.rejected_total,
            "failsafe": {"entries": self.failsafe_entries, "exits": self.failsafe_exits, "active": self.in_failsafe,
                         "timeout_ms": self.fs_timeout_ns // 1_000_000,
                         "firmware_entries": fw.failsafe_entries, "firmware_exits": fw.failsafe_exits},
            "events": list(self.events),
            "mission_complete": self.mission_complete,
            "mission_complete_t_us": self.mission_complete_t_us,
            "frames_run": fw.frames_run,
            "frames_logged": len(self.frame_log),
            "busy_s": {name: round(ns / 1e9, 6) for name, ns in self.busy_ns.items()},
            "endpoint": self.endpoint.stats(),
            "params": self.cfg.params.as_dict(),
            "params_initial": self.params_initial.as_dict(),
            "armed": fw.armed,
            "disarmed_frames": fw.disarmed_frames,
            "gcs": self.gcs.stats() if self.gcs is not None else None,
            "navigation": _navigation_stats(self) if fw.navigation else None,
        }


def _navigation_stats(edge: HilEdge) -> dict:
    """The sensor side of autopilot_stats.json: decoded and refused sensor messages, the filter's counts."""
    fw = edge.firmware
    st = fw.nav_state
    return {"sensor_decoded": dict(edge.sensor_decode.decoded), "sensor_refused": dict(edge.sensor_decode.refused),
            "sensor_samples_dropped": edge.sensor_samples_dropped + fw.samples_dropped,
            "nav_failsafe_frames": fw.nav_failsafe_frames, "fixes_accepted": st.fixes_accepted,
            "fixes_rejected": st.fixes_rejected, "fixes_late": st.fixes_late, "bottom_rejected": st.bottom_rejected,
            "depth_rejected": st.depth_rejected}
