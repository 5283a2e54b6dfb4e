"""The autopilot's real-time driver (docs/hil-interface.md §10.1): 2 Hz frames on its own wall clock.

The executive runs on `DrainingWallClock`: between frames it waits on the link instead of sleeping
blind, so samples are decoded as they arrive and the newest valid one is offered to the Firmware
(older ones are superseded, never queued); the latch task drains once more and latches it, so each frame
computes on one consistent snapshot. The NavInput offered carries the LOCAL receive time (monotonic µs)
as its t_us, because Firmware's stale-input failsafe compares it with the frame's release on the same
clock; the simulator's stamp of the latched sample is kept beside it and goes into the answer's
time_usec (and the frame log).

Task table: latch_inputs (drain + latch), guidance, control, write_outputs, telemetry (slack),
heartbeat (every 2nd frame = 1 Hz, slack), housekeeping (every 2nd frame, offset 1: the garbage collector
runs here, slack). Link loss: Firmware fails safe at the first release at which the latched sample is
older than FS_TIMEOUT_MS (so within the timeout + one frame) and keeps sending neutral / stopped answers
with the last valid stamp; the edge reports each change.

Sensor mode (docs/hil-interface.md §17.4): the simulator sends each sample as it falls due and a boundary
marker every 500 ms of its time (the stream's session and a clock reference; it runs no frame here). Each
drain restamps the decoded samples onto the local clock (autopilot/app/stamp_map.py: offset = the recent
minimum of receive time - stamp) and offers them to the Firmware at once (`offer_samples`); the
`navigation` task at the head of each frame drains once more and runs the filter over what has arrived,
then the estimate at the frame's release is the frame's input. The answer's time_usec is that release on
the simulator's clock (the time of the state the frame flew on, as in §10.1). Link loss: the filter's
AHRS_LOST after NAV_SENS_TOUT_S (1.5 s, the contract's FS_TIMEOUT) takes the failsafe.

Ground station (gcs=GcsBridge): DrainingWallClock waits on both links and polls the ground station as
its input arrives (so a mission upload is not paced at one item per frame); the latch task commits the
prepared changes before latching; a slack task `gcs` sends the frame's events and telemetry at the
service's rates (wall clock). Without a ground station the table is as before.
"""
from __future__ import annotations

import dataclasses

from autopilot.app.hil_adapter import BoundaryStamp, HilEdge
from autopilot.app.stamp_map import StampMap
from firmware_iface.platform.link_wait import wait_readable_any
from autopilot.executive import Executive, Task
from autopilot.firmware import BUDGET_HOUSEKEEPING_US
from autopilot.nav.samples import FixSample

# Drains a link whose sleep-time draining missed the last samples; covers decoding a burst.
BUDGET_DRAIN_LATCH_US = 2_000
BUDGET_HEARTBEAT_US = 2_000
# Events and telemetry of one frame (a few messages; the timing snapshot once a second).
BUDGET_GCS_US = 5_000
STANDBY_WAIT_S = 0.1


class DrainingWallClock:
    """A WallClock whose sleep waits on the link and drains it until `spin_ns` before the target,
    then spins the rest (so the release is as precise as WallClock's)."""

    def __init__(self, wall, link, drain, gcs=None) -> None:
        self._wall = wall
        self._link = link
        self._drain = drain
        self._gcs = gcs
        self._links = [link] if gcs is None else [link, gcs.link]
        self.now_ns = wall.now_ns
        self.perf_ns = wall.perf_ns
        self.spin_ns = wall.spin_ns

    def sleep_until_ns(self, t_ns: int) -> None:
        """Return at or just after monotonic `t_ns`, handling link input meanwhile."""
        now = self.now_ns
        while True:
            remaining = t_ns - now()
            if remaining <= self.spin_ns:
                break
            if self._gcs is None:
                if self._link.wait_readable((remaining - self.spin_ns) / 1e9):
                    self._drain()
            elif wait_readable_any(self._links, (remaining - self.spin_ns) / 1e9):
                self._drain()
                self._gcs.poll(now() // 1000)
        while now() < t_ns:
            pass


class RealtimeEdge(HilEdge):
    """Real-time HIL driver; `run(stop)` waits for the stream, then runs the executive on the wall clock."""

    lockstep = False

    def __init__(self, endpoint, cfg, *, wall, gc_guard=None, **kwargs) -> None:
        super().__init__(endpoint, cfg, now_ns=wall.now_ns, perf_ns=wall.perf_ns, **kwargs)
        self.wall = wall
        self.gc_guard = gc_guard
        self._pending_stamp_us: int | None = None
        self._latched_stamp_us: int | None = None
        self.stamps = StampMap()
        self._last_local_us: dict = {}       # per sample type: the newest local stamp offered
        self.samples_offered = 0
        self.samples_restamp_clamped = 0
        self.clock = DrainingWallClock(wall, endpoint.link, self.drain, self.gcs)
        self.executive = Executive(self._table(), self.clock, self.clock,
                                   period_ns=cfg.frame_period_us * 1000)

    def _table(self) -> tuple[Task, ...]:
        # The navigation row is always there: the stream decides whether the Firmware navigates.
        rows = self.base_table(Task("latch_inputs", 1, BUDGET_DRAIN_LATCH_US, self._drain_and_latch),
                               navigation=self._navigate)
        if self.gcs is not None:
            rows += (Task("gcs", 1, BUDGET_GCS_US, self._gcs_task, slack=True),)
        return rows + (
            Task("heartbeat", 2, BUDGET_HEARTBEAT_US, self._heartbeat_task, slack=True),
            Task("housekeeping", 2, BUDGET_HOUSEKEEPING_US, self._housekeeping, offset_frames=1, slack=True),
        )

    def handle_sample(self, nav, rx_ns: int) -> None:
        if isinstance(nav, BoundaryStamp):   # sensor mode: the stream's marker and a clock reference
            self.counters.boundaries += 1
            self.stamps.observe(nav.t_us, rx_ns // 1000)
            return
        self.firmware.offer_input(dataclasses.replace(nav, t_us=rx_ns // 1000))
        self._pending_stamp_us = nav.t_us

    def on_new_stream(self) -> None:
        self._pending_stamp_us = None
        self._latched_stamp_us = None
        self.stamps.reset()
        self._last_local_us = {}

    def drain(self) -> None:
        """Read the link; in sensor mode offer the decoded samples to the Firmware at once, restamped."""
        super().drain()
        if self._sensor_buffer and self.firmware.navigation:
            self._offer_samples(self.wall.now_ns() // 1000)

    def _offer_samples(self, rx_us: int) -> None:
        stamps = self.stamps
        for s in self._sensor_buffer:
            if type(s) is not FixSample:
                stamps.observe(s.t_us, rx_us)
        if stamps.offset_us is None:     # only fixes so far: kept until a sample sent when due maps the clock
            return
        samples = self.take_sensor_samples()
        last = self._last_local_us
        out = []
        for s in samples:
            kind = type(s)
            t = stamps.to_local_us(s.t_us)
            # The offset may drop by a fraction of a millisecond: never offer a stream's samples backwards.
            if kind is not FixSample and t < last.get(kind, t):
                t = last[kind]
                self.samples_restamp_clamped += 1
            last[kind] = t
            out.append(dataclasses.replace(s, t_us=t))
        self.samples_offered += len(out)
        self.firmware.offer_samples(out)

    def _navigate(self, frame: int, release_ns: int) -> None:
        """Sensor mode: the filter over the samples that have arrived, its estimate at the release."""
        fw = self.firmware
        if not fw.navigation:
            return
        self.drain()
        self.stamps.roll()
        fw.navigation_task(frame, release_ns)

    def _drain_and_latch(self, frame: int, release_ns: int) -> None:
        self.drain()
        if self.gcs is not None:
            self.gcs.commit()
        self.firmware.latch_inputs(frame, release_ns)
        self._latched_stamp_us = self._pending_stamp_us

    def answer_stamp_us(self, firmware_t_us: int) -> int:
        if self.firmware.navigation:         # the estimate's (local) time on the simulator's clock
            return self.stamps.to_simulator_us(firmware_t_us)
        # Before any sample in this stream there is nothing to answer; 0 is a harmless stamp.
        return self._latched_stamp_us if self._latched_stamp_us is not None else 0

    def observe_failsafe(self) -> None:
        fw = self.firmware
        if fw.in_failsafe and not self.in_failsafe:
            silent = self.wall.now_ns() - self.last_valid_rx_ns if self.last_valid_rx_ns is not None else 0
            self._enter_failsafe(silent)
        elif not fw.in_failsafe and self.in_failsafe:
            self._leave_failsafe()

    def _gcs_task(self, frame: int, release_ns: int) -> None:
        now_us = self.wall.now_ns() // 1000
        self.gcs.poll(now_us)       # the protocols' timeouts run even when neither link has input
        self.gcs.after_frame(now_us)

    def _heartbeat_task(self, frame: int, release_ns: int) -> None:
        self.send_heartbeat()

    def _housekeeping(self, frame: int, release_ns: int) -> None:
        if self.gc_guard is not None:
            self.gc_guard.collect(frame, release_ns)

    def run(self, stop, *, duration_s: float | None = None, exit_on_complete: bool = False,
            exit_when_sim_stops: bool = False) -> str:
        """Wait (STANDBY, heartbeats) for the first valid sample, then run frames on the wall clock until
        `stop()`, completion (with exit_on_complete), the simulator's stop (with exit_when_sim_stops) or
        `duration_s` seconds after the first frame."""
        link = self.endpoint.link
        links = [link] if self.gcs is None else [link, self.gcs.link]
        while self.last_valid_rx_ns is None:
            if stop():
                return "stop_requested"
            self.heartbeat_if_due(self.wall.now_ns())
            if wait_readable_any(links, STANDBY_WAIT_S):
                self.drain()
            if self.gcs is not None:
                self.gcs.poll(self.wall.now_ns() // 1000)
                self.gcs.notify_state()
        start = self.wall.now_ns()
        until = None if duration_s is None else start + int(round(duration_s * 1e9))
        self.executive.start(start)

        def should_stop() -> bool:
            return stop() or (exit_on_complete and self.mission_complete) \
                or (exit_when_sim_stops and self.sim_stopped_ns is not None)

        if self.gc_guard is not None:
            self.gc_guard.enter_loop()
        try:
            self.executive.run(until_ns=until, should_stop=should_stop)
        finally:
            if self.gc_guard is not None:
                self.gc_guard.exit_loop()
        if stop():
            return "stop_requested"
        if self.mission_complete:
            return "mission_complete"
        return "simulator_stopped" if self.sim_stopped_ns is not None else "duration"

    def stats(self) -> dict:
        out = super().stats()
        out["executive"] = self.executive.stats_snapshot()
        if out["navigation"] is not None:
            out["navigation"]["realtime"] = {
                "samples_offered": self.samples_offered, "restamp_clamped": self.samples_restamp_clamped,
                "clock_offset_us": self.stamps.offset_us, "offset_observations": self.stamps.observations}
        if self.gc_guard is not None:
            out["gc"] = self.gc_guard.stats()
        return out
