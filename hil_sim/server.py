"""The simulator process's core (`auv-sim --link URL`): the vehicle side of docs/hil-interface.md.

    server = SimServer(ServerConfig(scenario, lockstep=True), endpoint, stop=flag)
    reason = server.run()            # "mission_complete" | "duration" | "stop_requested"; LockstepTimeout
    server.write_outputs(out_dir)    # truth.csv, sim_stats.json (hil_sim.tlog is written as it goes)

This module owns what both modes share: the plant (100 Hz, RK4) and its 100 Hz truth log, the state
encoders (ODOMETRY + HIL_STATE_QUATERNION, with the optional seeded sensor noise applied to what is
sent), the actuator decoder (refusals counted by reason), the applied command, heartbeats at 1 Hz of wall
time, the autopilot's reported mode, muting (a test option that silences everything the simulator sends
for a while) and the statistics. The loops are in server_lockstep (the handshake of §10.2) and
server_realtime (absolute deadlines, COMMAND_HOLD of §11); the configuration and counters in
server_config.

Stopping on completion: the autopilot sends a HEARTBEAT with custom_mode COMPLETE before the answer of the
frame that captured the last waypoint; with `stop_on_complete` the simulator stops at that boundary, so a
lockstep run's truth log ends exactly where the in-process run's does.
"""
from __future__ import annotations

import dataclasses
import logging
import random
import time
from array import array
from collections import Counter
from pathlib import Path

from firmware_iface.hil_contract import Home
from firmware_iface.hil_messages import (
    ActuatorDecoder,
    AutopilotMode,
    autopilot_mode_of,
    decode_heartbeat,
    hil_state_quaternion_from_snapshot,
    odometry_from_snapshot,
    simulator_heartbeat,
)
from firmware_iface.hil_sensors import boundary_message, sensor_messages
from hil_sim.percentiles import summary
from hil_sim.run_inproc import build_plant
from hil_sim.sensor_models import SensorSuite
from hil_sim.sensors import NavSensors
from hil_sim.server_config import (
    AUTOPILOT_SILENCE_NS,
    HEARTBEAT_PERIOD_NS,
    PLANT_RATE_HZ,
    LockstepTimeout,
    ServerConfig,
    ServerCounters,
)
from hil_sim.truth_log import TruthLog

log = logging.getLogger("auv-sim")

# The end-of-run STANDBY heartbeat, repeated (docs/hil-interface.md §8).
STOP_HEARTBEATS = 3
STOP_HEARTBEAT_GAP_S = 0.02


class SimServer:
    """The simulator: plant, truth log, wire I/O and statistics. `run()` runs the configured loop.

    endpoint: a MavEndpoint over the HIL link (the caller opens and closes it).
    stop: a callable, True when the process was asked to stop (checked at least every 200 ms).
    now_ns / perf_ns: the monotonic wall clock and the execution-time counter (injected).
    """

    def __init__(self, config: ServerConfig, endpoint, *, stop=lambda: False,
                 now_ns=time.monotonic_ns, perf_ns=time.perf_counter_ns) -> None:
        self.config = config
        self.endpoint = endpoint
        self.link = endpoint.link
        self.stop = stop
        self.now_ns = now_ns
        self.perf_ns = perf_ns
        scenario = config.scenario
        self.vehicle, self.plant = build_plant(scenario)
        self.home = Home(lat_deg=scenario.home_lat_deg, lon_deg=scenario.home_lon_deg)
        self.max_steps = config.max_steps
        self.truth = TruthLog(self.max_steps + 1)
        self.snap = self.plant.snapshot()
        self.truth.append(self.snap)
        noise = config.noise
        self.sensors = NavSensors(noise) if noise is not None and not noise.is_off else None
        self.session = config.session if config.session is not None else random.randrange(256)

        self.actuators = ActuatorDecoder(config.scaling)
        self.counters = ServerCounters()
        self.steps_per_sample = int(round(PLANT_RATE_HZ / config.state_rate_hz))
        self.autopilot_complete = False
        self.autopilot_mode: int | None = None
        self.autopilot_last_heartbeat_ns: int | None = None
        self.last_answer_ns: int | None = None
        self.in_safe_action = False
        self.events: list[dict] = []
        self.stop_reason = ""
        self.error = ""
        self.loop_start_ns: int | None = None
        self.loop_end_ns: int | None = None
        self.pacing: dict = {}
        self._next_heartbeat_ns: int | None = None
        self._muted = False
        self.last_send_wall_ns: int | None = None      # wall time of the last message sent (any kind)
        self.mute_served = False
        self.busy_ns = Counter()
        self.extra: dict = {}
        self.round_trip_ns = array("q")          # lockstep: first send -> matching answer, per frame
        self.step_late_ns = array("q")           # real time: step start - its deadline
        self.latency_ns = array("q")             # real time: answer arrival - wall time its sample was sent
        self.schedule_t0_ns = 0                  # real time: the wall time of simulated time 0
        self.suite = None
        self._sensor_out: list = []          # sensor messages of the current window, in sample order
        if config.sensors is not None:
            self.suite = SensorSuite(config.sensors, seed=config.sensor_seed,
                                     seabed_depth_m=scenario.seabed_depth_m)
            if config.withhold_fixes_s is not None:
                self.suite.withhold_fixes(*config.withhold_fixes_s)
            self._sense(self.snap)

    # ---- the loops ---------------------------------------------------------------------------------
    def run(self) -> str:
        """Run the configured loop; returns the stop reason. LockstepTimeout when the autopilot is silent."""
        from hil_sim.server_lockstep import run_lockstep
        from hil_sim.server_realtime import run_realtime

        self.loop_start_ns = self.now_ns()
        try:
            self.stop_reason = run_lockstep(self) if self.config.lockstep else run_realtime(self)
        except LockstepTimeout as exc:
            self.stop_reason = "lockstep_timeout"
            self.error = str(exc)
            raise
        except BaseException as exc:
            self.stop_reason = "error"
            self.error = repr(exc)
            raise
        finally:
            self.loop_end_ns = self.now_ns()
            if not self._muted:
                self._announce_stop()
        return self.stop_reason

    def _announce_stop(self) -> None:
        """STANDBY heartbeats that tell the autopilot the simulator stopped stepping: STOP_HEARTBEATS of them,
        STOP_HEARTBEAT_GAP_S apart, so that one lost datagram (a lossy link) does not leave the autopilot
        to take the end of the run for a lost stream."""
        for i in range(STOP_HEARTBEATS):
            if i:
                time.sleep(STOP_HEARTBEAT_GAP_S)
            self.send_heartbeat(running=False)

    # ---- plant -------------------------------------------------------------------------------------
    def step(self) -> None:
        """One plant step and its truth-log row."""
        p0 = self.perf_ns()
        self.plant.step()
        self.snap = self.plant.snapshot()
        self.truth.append(self.snap)
        self.busy_ns["plant_and_truth_log"] += self.perf_ns() - p0
        if self.suite is not None:
            self._sense(self.snap)

    def _sense(self, snap) -> None:
        """Sensor mode: the samples due at this step, encoded and kept until the window's boundary."""
        p0 = self.perf_ns()
        for sample in self.suite.samples_at(snap):
            self._sensor_out.extend(sensor_messages(sample, self.home))
        self.busy_ns["sensors"] += self.perf_ns() - p0

    def apply(self, sample) -> None:
        """Apply a valid answer (disarmed = planes neutral, propeller stopped); leaves a safe action."""
        cmd = sample.applied
        self.plant.command(cmd.rudder_rad, cmd.stern_plane_rad, cmd.propeller_rpm)
        self.counters.answers_applied += 1
        if sample.lockstep != self.config.lockstep:
            self.counters.mode_mismatch_answers += 1
        if sample.mission_complete:
            self.autopilot_complete = True
        self.last_answer_ns = self.now_ns()
        if self.in_safe_action:
            self.in_safe_action = False
            self.counters.hold_recoveries += 1
            self.event("command_hold_recovered")
            log.warning("valid actuator commands again at t = %.2f s: applied", self.plant.t_us / 1e6)

    def safe_action(self) -> None:
        """COMMAND_HOLD expired: planes neutral, propeller stopped, until a valid answer arrives."""
        self.in_safe_action = True
        self.counters.hold_expiries += 1
        self.plant.command(0.0, 0.0, 0.0)
        self.event("command_hold_expired")
        log.warning("no valid actuator command for %.1f s at t = %.2f s: planes neutral, propeller stopped",
                    self.config.command_hold_us / 1e6, self.plant.t_us / 1e6)

    # ---- wire --------------------------------------------------------------------------------------
    def state_messages(self, snap) -> tuple:
        """ODOMETRY (+ HIL_STATE_QUATERNION) for a snapshot, with the sensor noise applied once.
        Sensor mode: the window's sensor messages, then the boundary marker (HIL_STATE_QUATERNION too,
        for loggers: the autopilot does not fly on it)."""
        p0 = self.perf_ns()
        if self.suite is not None:
            msgs = tuple(self._sensor_out) + (boundary_message(snap.t_us, self.session),)
            self._sensor_out = []
            if self.config.send_hil_state:
                msgs += (hil_state_quaternion_from_snapshot(snap, self.home),)
            self.busy_ns["encode"] += self.perf_ns() - p0
            return msgs
        sensed = self._sensed(snap)
        msgs = (odometry_from_snapshot(sensed, self.session),)
        if self.config.send_hil_state:
            msgs += (hil_state_quaternion_from_snapshot(sensed, self.home),)
        self.busy_ns["encode"] += self.perf_ns() - p0
        return msgs

    def _sensed(self, snap):
        if self.sensors is None:
            return snap
        nav = self.sensors.measure(snap)
        return dataclasses.replace(
            snap, north_m=nav.north_m, east_m=nav.east_m, depth_m=nav.depth_m, roll_rad=nav.roll_rad,
            pitch_rad=nav.pitch_rad, heading_rad=nav.heading_rad, u_water_m_s=nav.u_m_s, v_water_m_s=nav.v_m_s,
            w_water_m_s=nav.w_m_s, p_rad_s=nav.p_rad_s, q_rad_s=nav.q_rad_s, r_rad_s=nav.r_rad_s)

    def send_samples(self) -> None:
        """Real-time sensor mode: the sensor messages due at this step, now (nothing when none is due)."""
        if not self._sensor_out:
            return
        msgs, self._sensor_out = self._sensor_out, []
        p0 = self.perf_ns()
        for msg in msgs:
            self.endpoint.send(msg)
        self.counters.sample_sends += 1
        self.busy_ns["send"] += self.perf_ns() - p0

    def drop_samples(self) -> None:
        """Real-time sensor mode, muted: the samples due now are lost (counted)."""
        self.counters.samples_muted += len(self._sensor_out)
        self._sensor_out = []

    def resend_messages(self, msgs) -> tuple:
        """What a lockstep re-send repeats: everything (navigation solution), or only the boundary in
        sensor mode (the samples are not sent twice)."""
        if self.suite is None:
            return msgs
        return tuple(m for m in msgs if m.get_type() == "ODOMETRY" and m.quality == 0)

    def send(self, msgs) -> None:
        """Send messages (re-packed with new sequence numbers, same values)."""
        p0 = self.perf_ns()
        for msg in msgs:
            self.endpoint.send(msg)
        self.last_send_wall_ns = self.now_ns()
        self.counters.states_sent += 1
        self.busy_ns["send"] += self.perf_ns() - p0

    def poll(self) -> list:
        """Valid actuator samples received now, in order; heartbeats and others handled and counted."""
        p0 = self.perf_ns()
        samples = []
        for msg in self.endpoint.poll():
            kind = msg.get_type()
            if kind == "HIL_ACTUATOR_CONTROLS":
                sample = self.actuators.decode(msg)
                if sample is not None:
                    samples.append(sample)
            elif kind == "HEARTBEAT":
                self._on_heartbeat(msg)
            else:
                self.counters.other_messages[kind] += 1
        self.busy_ns["poll_decode"] += self.perf_ns() - p0
        return samples

    def _on_heartbeat(self, msg) -> None:
        beat, _reason = decode_heartbeat(msg)
        if beat is None or beat.role != "autopilot":
            self.counters.other_messages["HEARTBEAT(other)"] += 1
            return
        now = self.now_ns()
        last = self.autopilot_last_heartbeat_ns
        if last is None or now - last > AUTOPILOT_SILENCE_NS:
            self.counters.autopilot_appearances += 1
            if last is not None:
                self.event("autopilot_reappeared")
                log.warning("autopilot heartbeat again after %.1f s of silence", (now - last) / 1e9)
        self.autopilot_last_heartbeat_ns = now
        self.counters.autopilot_heartbeats += 1
        mode = autopilot_mode_of(beat.custom_mode)
        if mode != self.autopilot_mode:
            self.event("autopilot_mode", mode=_mode_name(mode))
        self.autopilot_mode = mode
        if mode == AutopilotMode.COMPLETE:
            self.autopilot_complete = True

    def send_heartbeat(self, running: bool = True) -> None:
        self.endpoint.send(simulator_heartbeat(lockstep=self.config.lockstep, running=running))
        self.last_send_wall_ns = self.now_ns()
        self.counters.heartbeats_sent += 1

    def heartbeat_if_due(self, now_ns: int) -> None:
        """HEARTBEAT at 1 Hz of wall time; a late one does not cause a burst."""
        nxt = self._next_heartbeat_ns
        if nxt is None or now_ns >= nxt:
            self.send_heartbeat()
            nxt = (now_ns if nxt is None else nxt) + HEARTBEAT_PERIOD_NS
            self._next_heartbeat_ns = nxt if nxt > now_ns else now_ns + HEARTBEAT_PERIOD_NS

    # ---- muting (a test option: the simulator's stream stops for a while) ------------------------
    def mute_due(self, t_us: int) -> bool:
        """Lockstep: True once, at the first boundary at or after mute_at_s."""
        at = self.config.mute_at_s
        return at is not None and not self.mute_served and t_us >= at * 1e6

    def muted_at(self, t_us: int) -> bool:
        """Real time: True while the simulated time is inside the mute window (edges logged)."""
        at = self.config.mute_at_s
        muted = at is not None and at * 1e6 <= t_us < (at + self.config.mute_for_s) * 1e6
        if muted != self._muted:
            self._muted = muted
            self.mute_served = True
            self.event("mute_start" if muted else "mute_end")
            log.warning("stream %s at t = %.2f s (test option --mute-at-s)", "muted" if muted else "restored",
                        t_us / 1e6)
        return muted

    def set_muted(self, muted: bool) -> None:
        """Lockstep: mark the silent interval (edges logged)."""
        self._muted = muted
        self.mute_served = True
        # the autopilot's link timeout runs from the last message it heard, sent before this boundary's plant steps
        self.event("mute_start" if muted else "mute_end", last_send_wall_ns=self.last_send_wall_ns)
        log.warning("stream %s at t = %.2f s (test option --mute-at-s)", "muted" if muted else "restored",
                    self.plant.t_us / 1e6)

    def event(self, name: str, **details) -> None:
        self.events.append({"event": name, "wall_ns": self.now_ns(), "sim_t_us": self.plant.t_us, **details})

    # ---- reporting ---------------------------------------------------------------------------------
    def stats(self) -> dict:
        """sim_stats.json: steps, timing, counters, link counts (the endpoint's), events."""
        loop_s = ((self.loop_end_ns or self.now_ns()) - (self.loop_start_ns or self.now_ns())) / 1e9
        sim_s = self.plant.t_us / 1e6
        endpoint = self.endpoint.stats()
        counters = dataclasses.asdict(self.counters)
        counters["other_messages"] = dict(self.counters.other_messages)
        return {
            "mode": "lockstep" if self.config.lockstep else "realtime",
            "link": self.link.url,
            "scenario": self.config.scenario.name,
            "session": self.session,
            "stop_reason": self.stop_reason,
            "error": self.error,
            "steps": self.plant.step_index,
            "sim_time_s": sim_s,
            "loop_wall_s": round(loop_s, 6),
            "realtime_factor": round(sim_s / loop_s, 2) if loop_s > 0 else None,
            "state_rate_hz": self.config.state_rate_hz if not self.config.lockstep else None,
            "hil_state_quaternion": self.config.send_hil_state,
            "counters": counters,
            "actuator_accepted": self.actuators.counters.accepted,
            "actuator_refused": dict(self.actuators.counters.rejected),
            "messages_out": endpoint["msgs_out"],
            "messages_in": endpoint["msgs_in"],
            "bad_crc": endpoint["bad_crc"],
            "seq_lost": endpoint["seq_lost"],
            "endpoint": endpoint,
            "round_trip_us": summary(self.round_trip_ns, per_unit=1000),
            "step_jitter_us": summary(self.step_late_ns, per_unit=1000),
            "control_latency_us": summary(self.latency_ns, per_unit=1000),
            "pacing": self.pacing,
            "command_hold_ms": self.config.command_hold_us / 1000,
            "autopilot_mode_last": _mode_name(self.autopilot_mode),
            "autopilot_complete": self.autopilot_complete,
            "busy_s": {name: round(ns / 1e9, 6) for name, ns in self.busy_ns.items()},
            "plant_clamps": self.plant.clamp_counts,
            "noise": dataclasses.asdict(self.config.noise) if self.config.noise is not None else None,
            "sensors": None if self.suite is None else {
                "suite": self.config.sensors.name, "seed": self.config.sensor_seed, "samples": dict(self.suite.counts),
                "fixes_withheld": self.suite.fixes_withheld,
                "draws": {"heading_bias_rad": self.suite.heading_bias_rad, "dvl_scale": self.suite.dvl_scale}},
            "events": self.events,
            **self.extra,
        }

    def write_outputs(self, out_dir: Path) -> dict:
        """truth.csv and sim_stats.json into `out_dir` (created); returns the stats."""
        import json

        out_dir.mkdir(parents=True, exist_ok=True)
        self.truth.write_csv(out_dir / "truth.csv")
        stats = self.stats()
        (out_dir / "sim_stats.json").write_text(json.dumps(stats, indent=2) + "\n")
        return stats


def _mode_name(mode: int | None) -> str | None:
    if mode is None:
        return None
    try:
        return AutopilotMode(mode).name
    except ValueError:
        return f"unknown({mode})"


