"""The autopilot's lockstep driver (docs/hil-interface.md §10.2): the samples' stamps are its clock.

In sensor mode the boundary marker stamped t_k plays the sample's part: the sensor samples received since
the last boundary are offered first, then the frame runs (its navigation task filters them).
On a sample stamped t_k the executive is ticked at t_k (SimClock), which runs exactly one frame; the
frame's write_outputs sends the answer with time_usec = t_k and it is stored. A duplicate stamp (the
simulator re-sent t_k because the answer was late or lost) is answered by re-sending the stored answer,
never by running the frame twice. A stamp that is not a frame boundary runs nothing and is counted.

Between samples the loop waits on the link, sends HEARTBEAT at 1 Hz of wall time and watches for link
loss on the wall clock (in lockstep the sample clock stops when the stream stops): no valid sample for
FS_TIMEOUT_MS -> FAILSAFE reported (nothing is actuated: the simulator does not step without answers);
the next valid sample leaves it and the frame runs as usual.

Ground station (gcs=GcsBridge): its changes are committed just before each tick; after a frame its events
and telemetry go out, then its link is polled (after the answer, so the simulator does not wait on it),
and it is polled again whenever the loop waits. Its clock (LockstepGcsClock) is the samples' stamps, so
telemetry streams every frame and an upload goes as fast as samples come; the protocols' timeouts run on
the wall clock (GcsService.poll's protocol_us), because the ground station answers in wall time.
"""
from __future__ import annotations

from types import SimpleNamespace

from firmware_iface.platform.clocks import SimClock
from autopilot.app.gcs_link import LockstepGcsClock
from autopilot.app.hil_adapter import BoundaryStamp, HilEdge
from firmware_iface.platform.link_wait import wait_readable_any
from autopilot.executive import Executive, Task
from autopilot.firmware import BUDGET_LATCH_US

# The loop wakes at least this often to send heartbeats and to watch the link (wall clock).
WATCH_STEP_S = 0.05
# After the mission completed, answer re-sent samples for at most this long (or until the simulator
# says it stopped), so that a lost final answer does not leave the simulator without one.
COMPLETE_LINGER_NS = 1_000_000_000


class LockstepEdge(HilEdge):
    """Lockstep HIL driver; `run(stop)` serves the link until stopped, completed or out of time."""

    lockstep = True

    def __init__(self, endpoint, cfg, *, now_ns, perf_ns, **kwargs) -> None:
        super().__init__(endpoint, cfg, now_ns=now_ns, perf_ns=perf_ns, **kwargs)
        self._perf_source = SimpleNamespace(perf_ns=perf_ns)
        self._stored: tuple[int, object] | None = None
        self.previous_executive_stats: list[dict] = []
        self.sim_clock = SimClock()
        self.executive = self._new_executive()
        self.gcs_clock = LockstepGcsClock(now_ns())

    def _new_executive(self) -> Executive:
        self.sim_clock = SimClock()
        latch = Task("latch_inputs", 1, BUDGET_LATCH_US, self.firmware.latch_inputs)
        return Executive(self.base_table(latch), self.sim_clock, self._perf_source,
                         period_ns=self.cfg.frame_period_us * 1000)

    def on_new_stream(self) -> None:
        self.previous_executive_stats.append(self.executive.stats_snapshot())
        self.executive = self._new_executive()
        self._stored = None

    def answer_stamp_us(self, firmware_t_us: int) -> int:
        return firmware_t_us

    def store_answer(self, stamp_us: int, msg) -> None:
        self._stored = (stamp_us, msg)

    def handle_sample(self, nav, rx_ns: int) -> None:
        stored = self._stored
        if stored is not None and stored[0] == nav.t_us:
            self.endpoint.send(stored[1])
            self.counters.duplicates_answered += 1
            return
        gcs = self.gcs
        if gcs is not None:
            gcs.commit()
        if isinstance(nav, BoundaryStamp):
            self.firmware.offer_samples(self.take_sensor_samples())
        else:
            self.firmware.offer_input(nav)
        t_ns = nav.t_us * 1000
        self.sim_clock.set_time_ns(t_ns)
        p0 = self._perf_ns()
        k = self.executive.tick(t_ns)
        p1 = self._perf_ns()
        self.busy_ns["frames"] += p1 - p0
        if k is None:
            self.counters.samples_not_due += 1
        else:
            self.counters.frames_answered += 1
            # The simulator waits on this: from reading the link to the answer sent.
            self.busy_ns["answer_path"] += p1 - self._drain_started_ns
        if gcs is not None:
            now_us = self.gcs_clock.on_sample(nav.t_us, rx_ns)
            if k is not None:
                gcs.after_frame(now_us)
            gcs.poll(now_us, rx_ns // 1000)
            self.busy_ns["gcs"] += self._perf_ns() - p1

    def _gcs_idle(self, now_ns: int) -> None:
        p0 = self._perf_ns()
        gcs = self.gcs
        gcs.poll(self.gcs_clock.idle(now_ns), now_ns // 1000)
        gcs.notify_state()
        self.busy_ns["gcs"] += self._perf_ns() - p0

    def watch_link(self, now_ns: int) -> None:
        """FAILSAFE once no valid sample has arrived for FS_TIMEOUT_MS of wall time (after the first)."""
        if self.last_valid_rx_ns is not None and not self.in_failsafe \
                and now_ns - self.last_valid_rx_ns > self.fs_timeout_ns:
            self._enter_failsafe(now_ns - self.last_valid_rx_ns)

    def run(self, stop, *, duration_s: float | None = None, exit_on_complete: bool = False,
            exit_when_sim_stops: bool = False) -> str:
        """Serve samples until `stop()` is true, the mission completed (with exit_on_complete), the
        simulator said it stopped (with exit_when_sim_stops), or a sample at or after `duration_s` of
        simulation time was answered. Returns the reason."""
        link = self.endpoint.link
        links = [link] if self.gcs is None else [link, self.gcs.link]
        duration_us = None if duration_s is None else int(round(duration_s * 1e6))
        completed_ns = None
        while True:
            if stop():
                return "stop_requested"
            now = self._now_ns()
            self.heartbeat_if_due(now)
            self.watch_link(now)
            if exit_on_complete and self.mission_complete:
                completed_ns = completed_ns or now
                stopped = self.sim_stopped_ns is not None and self.sim_stopped_ns >= completed_ns
                if stopped or now - completed_ns > COMPLETE_LINGER_NS:
                    return "mission_complete"
            if exit_when_sim_stops and self.sim_stopped_ns is not None:
                return "mission_complete" if self.mission_complete else "simulator_stopped"
            if duration_us is not None and self.last_answer_stamp_us is not None \
                    and self.last_answer_stamp_us >= duration_us:
                return "duration"
            p0 = self._perf_ns()
            wait_readable_any(links, WATCH_STEP_S)
            self.busy_ns["wait"] += self._perf_ns() - p0
            self.drain()
            if self.gcs is not None:
                self._gcs_idle(self._now_ns())

    def stats(self) -> dict:
        out = super().stats()
        out["executive"] = self.executive.stats_snapshot()
        out["previous_streams_executive"] = self.previous_executive_stats
        out["sim_clock_rejected"] = self.sim_clock.rejected
        return out
