"""The ground-station link wired into the autopilot process (docs/ground-station.md §2).

    service = GcsService(MavEndpoint(gcs_link, 1, 1), params, mission, home)
    bridge = GcsBridge(service, params_path=...)
    edge = LockstepEdge(..., gcs=bridge) or RealtimeEdge(..., gcs=bridge)      # the edge binds itself

The HIL edges call, in both modes:
    bridge.poll(now_us, protocol_us)   whenever the link may hold input: between frames only (while the
                                       executive sleeps, after a lockstep answer was sent, while idle)
    bridge.commit()                    just before a frame (lockstep: before each tick; real time: first
                                       thing in the latch task)
    bridge.after_frame(now_us)         after the frame's output (lockstep: after the tick; real time: a
                                       slack task): events and telemetry

Changes are prepared in `poll` and committed in `commit`: what the ground station changed is taken from
the service, the new FrameConfig is built there (trig, sqrt and division belong outside a frame), and
`commit` only swaps it in, so every frame computes on one consistent configuration.
- Parameters: the whole set is swapped; the laws' state and the sequencer's position are kept, and the
  next frame computes with the new constants. FRAME_PERIOD_MS is refused while running (it is the
  executive's period and the HIL frame boundary): the set in force is given back to the service, which
  tells the ground stations (PARAM_VALUE of the old value). An applied set is saved to the parameter file.
- A new mission restarts the sequencer at leg 0 and every law from its initial state (integrators,
  derivative history, the pitch trim theta_I, the speed integrator): the old state belongs to another
  track. A cleared mission (only possible while disarmed) leaves the vehicle disarmed until a mission is
  uploaded and it is armed again. A mission that cannot be built is refused and the one flown is put
  back in force at the service.
- A leg request (set current, mission start at an item) steers the sequencer there (guidance restarts).
  After COMPLETE (or while a re-flight is flown) it re-flies the uploaded mission from the waypoint asked
  for instead (Firmware.restart_from_waypoint: a transit from where the vehicle is, then the mission on);
  the ground station is told in the uploaded mission's numbers (Firmware.leg_offset maps the legs back).
- Arming and modes: the Firmware runs its laws while the service says armed and mission started, there is
  a mission and the selected mode is MISSION or HOLD; otherwise (disarmed, not started, SURFACE) every
  frame commands planes neutral and propeller stopped.
- HOLD (the ground station's pause, e.g. MAVSDK's pause_mission): the simplest honest hold for a vehicle
  that cannot hover: keep the heading and depth it had, at the cruise speed. It is flown by the same laws
  as a mission: a straight track of HOLD_TRACK_M from the position where HOLD was engaged, along the
  heading, at that depth (built here, between frames). Leaving HOLD for MISSION flies the mission again
  from the leg it was on (the guidance restarts on that leg); a track that runs out ends as a mission
  does (COMPLETE: planes neutral, propeller stopped).
Events after each frame: waypoints reached (from the frame's leg and completion, so a frame whose slack
task was shed loses no event), failsafe on/off and mode changes go to the service's notify_*.
"""
from __future__ import annotations

import logging
import os
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path

import math

from autopilot.frame import (FrameConfig, build_frame_config, describe_short_legs, legs_within_capture_radius,
                             mission_warnings)
from autopilot.mission import MAX_OFFSET_M, Mission, MissionError
from firmware_iface.gcs_common import SEVERITY_ERROR, SEVERITY_NOTICE, SEVERITY_WARNING
from firmware_iface.gcs_param_file import format_param_file
from firmware_iface.hil_messages import AutopilotMode
from firmware_iface.persistent_store import StoredState, StoreError

log = logging.getLogger("auv-autopilot")

# The executive's timing goes to the ground station once a second; stats_snapshot allocates.
TIMING_PERIOD_US = 1_000_000
HOLD_TRACK_M = 5_000.0        # the hold's straight track: about 55 min at 1.5 m/s
HOLD_TRACK_MIN_M = 50.0       # a hold closer than this to the edge of the mission area is refused
RUNNING_MODES = (AutopilotMode.MISSION, AutopilotMode.HOLD)


def hold_track(nav) -> list | None:
    """[(north, east, depth) where HOLD starts, the point HOLD_TRACK_M ahead along the heading] (shortened to
    stay within MAX_OFFSET_M of home), or None when the position is unknown or too close to that edge."""
    values = (nav.north_m, nav.east_m, nav.depth_m, nav.heading_rad)
    if not all(math.isfinite(v) for v in values):
        return None
    north, east, depth, heading = values
    depth = min(max(depth, 0.0), MAX_OFFSET_M)
    c, s = math.cos(heading), math.sin(heading)
    length = HOLD_TRACK_M
    for along, pos in ((c, north), (s, east)):   # shorten so the end stays inside [-MAX_OFFSET_M, MAX_OFFSET_M]
        if along > 1e-9:
            length = min(length, (MAX_OFFSET_M - pos) / along)
        elif along < -1e-9:
            length = min(length, (-MAX_OFFSET_M - pos) / along)
    if length < HOLD_TRACK_MIN_M:
        return None
    return [(north, east, depth), (north + length * c, east + length * s, depth)]


@dataclass
class _Staged:
    """What the next commit swaps in."""

    cfg: FrameConfig | None = None
    restart: bool = False
    leg: int | None = None
    waypoint: int | None = None     # the waypoint a request asked for (a re-flight starts there)
    refly: bool = False             # re-fly from `waypoint` whatever the sequencer's state (leaving HOLD)


class LockstepGcsClock:
    """The ground station's clock in lockstep: the samples' stamps while they come (telemetry follows the
    frames), advancing with the wall clock while they do not (before the stream, the simulator stalled
    or gone), never going back. µs."""

    def __init__(self, wall_ns: int) -> None:
        self.now_us = 0
        self._anchor_us = 0
        self._anchor_wall_ns = wall_ns

    def on_sample(self, t_us: int, wall_ns: int) -> int:
        self.now_us = max(self.now_us, t_us)
        self._anchor_us, self._anchor_wall_ns = self.now_us, wall_ns
        return self.now_us

    def idle(self, wall_ns: int) -> int:
        self.now_us = max(self.now_us, self._anchor_us + (wall_ns - self._anchor_wall_ns) // 1000)
        return self.now_us


class GcsBridge:
    """A GcsService applied to one HIL edge's Firmware; see the module docstring."""

    def __init__(self, service, *, params_path: Path | None = None, store=None) -> None:
        self.service = service
        self.store = store          # PersistentStore or None: the accepted mission and parameters, kept
        self.params_path = Path(params_path) if params_path is not None else None
        self.edge = None
        self.counters: Counter = Counter()
        self._staged = _Staged()
        self._has_mission = service.mission is not None
        self._reached_upto = 0
        self._timing_due_us: int | None = None
        self._holding = False
        self._mission_cfg: FrameConfig | None = None     # the mission's configuration while HOLD flies its track
        self._resume_leg = 0
        self._hold_refly: tuple | None = None     # (uploaded mission, waypoint) when HOLD paused a re-flight

    @property
    def link(self):
        return self.service.endpoint.link

    def bind(self, edge) -> None:
        """Called by the edge once its Firmware exists."""
        self.edge = edge
        edge.firmware.armed = self._should_be_armed()

    # ---- between frames ----------------------------------------------------------------------------
    def poll(self, now_us: int, protocol_us: int | None = None) -> None:
        """Serve the ground station and prepare what it changed (never inside a frame)."""
        svc = self.service
        svc.poll(now_us, protocol_us)
        params = svc.take_param_change()
        if params is not None:
            self._prepare_params(params)
        update = svc.take_mission_change()
        if update is not None:
            self._prepare_mission(update)
        wp = svc.take_waypoint_request()
        if wp is not None:
            if self._holding and self._hold_refly is not None:
                self._hold_refly = (self._hold_refly[0], wp)
            elif self._holding:
                self._resume_leg = max(wp - 1, 0)
            else:
                self._staged.leg, self._staged.waypoint = max(wp - 1, 0), wp
        self._follow_hold()

    def commit(self) -> None:
        """Swap the prepared configuration in and follow the arm state (just before a frame)."""
        edge = self.edge
        staged = self._staged
        if staged.cfg is not None or staged.leg is not None:
            self._staged = _Staged()
            if staged.cfg is not None:
                edge.reconfigure(staged.cfg, restart=staged.restart)
                if staged.restart:
                    self._reached_upto = 0
                self.counters["configs_committed"] += 1
            if staged.leg is not None and self._has_mission:
                fw = edge.firmware
                if staged.waypoint is not None and (staged.refly or fw.state.seq.mission_complete
                                                    or fw.leg_offset != 0):
                    self._refly(staged.waypoint)
                else:
                    self._steer(staged.leg)
        armed = self._should_be_armed()
        if armed != edge.firmware.armed:
            edge.firmware.armed = armed
            self.counters["armed" if armed else "disarmed"] += 1
            log.info("%s by the ground station", "armed: control resumes" if armed else
                     "disarmed: planes neutral, propeller stopped")

    def mission_restarted(self) -> None:
        """The edge restarted the mission (a new simulator stream): waypoints are announced again."""
        self._reached_upto = 0

    # ---- after a frame -----------------------------------------------------------------------------
    def after_frame(self, now_us: int) -> None:
        """Events and telemetry of the frame just run."""
        edge = self.edge
        fw = edge.firmware
        info = fw.last_info
        svc = self.service
        if info is not None and not self._holding:
            upto = info.leg_index + (1 if info.mission_complete else 0)
            while self._reached_upto < upto:
                self._reached_upto += 1
                svc.notify_waypoint_reached(self._reached_upto + fw.leg_offset)
            if fw.leg_offset:          # a re-flight: the ground station speaks the uploaded mission's legs
                info = replace(info, leg_index=info.leg_index + fw.leg_offset)
        self.notify_state()
        timing = None
        if self._timing_due_us is None or now_us >= self._timing_due_us:
            timing = edge.executive.stats_snapshot()
            self._timing_due_us = now_us + TIMING_PERIOD_US
        estimate, depth_sigma_m = (fw.nav_estimate, math.nan) if fw.navigation else (None, math.nan)
        if estimate is not None:    # the depth filter's variance is normalised by the sensor's (docs/navigation.md)
            pn = fw.cfg.ar.to_float(fw.nav_state.pn_depth)
            depth_sigma_m = math.sqrt(max(0.0, pn)) * float(fw.cfg.params["NAV_DEP_SIG_M"])
        svc.publish(now_us, fw.latched, info, fw.output, timing, estimate=estimate, depth_sigma_m=depth_sigma_m)

    def notify_state(self) -> None:
        """Failsafe and mode to the service (it reports changes only)."""
        edge = self.edge
        self.service.notify_failsafe(edge.in_failsafe, "no valid state sample from the vehicle")
        self.service.notify_mode(edge.mode())

    # ---- reporting ---------------------------------------------------------------------------------
    def stats(self) -> dict:
        return {"url": self.link.url, "armed": self.edge.firmware.armed if self.edge else None,
                "params_file": str(self.params_path) if self.params_path else None,
                "holding": self._holding, "bridge": dict(self.counters), "service": self.service.stats()}

    # ---- internals ---------------------------------------------------------------------------------
    def _base_cfg(self) -> FrameConfig:
        return self._staged.cfg if self._staged.cfg is not None else self.edge.cfg

    def _should_be_armed(self) -> bool:
        """Whether the laws run (Firmware.armed): armed, started, a mission, MISSION or HOLD selected."""
        svc = self.service
        return svc.armed and svc.mission_started and self._has_mission and svc.mode_request in RUNNING_MODES

    def selected_mode(self) -> AutopilotMode:
        """The mode to report while the vehicle has a valid stream and is not complete or in failsafe."""
        svc = self.service
        if not (svc.armed and svc.mission_started and self._has_mission):
            return AutopilotMode.STANDBY
        return svc.mode_request

    @property
    def holding(self) -> bool:
        return self._holding

    def _follow_hold(self) -> None:
        """Enter HOLD (build its track from the last latched sample) or leave it (back to the mission)."""
        want = self.service.mode_request == AutopilotMode.HOLD
        if want == self._holding or self.edge is None:
            return
        if not want:
            self._holding = False
            cfg, self._mission_cfg = self._mission_cfg, None
            self._staged = _Staged(cfg=cfg, restart=True, leg=self._resume_leg)
            if self._hold_refly is not None:      # a re-flight was paused: re-fly the uploaded mission from there
                (mission, wp), self._hold_refly = self._hold_refly, None
                cfg = build_frame_config(mission, cfg.params, cfg.gains, arith=cfg.arith)
                self._staged = _Staged(cfg=cfg, restart=True, leg=max(wp - 1, 0), waypoint=wp, refly=True)
            self.counters["holds_left"] += 1
            return
        nav = self.edge.firmware.latched
        if nav is None or not self._has_mission:
            return                              # engaged once a sample has been latched (and armed)
        base = self._base_cfg()
        points = hold_track(nav)
        try:
            if points is None:
                raise MissionError("the position is unknown or within "
                                   f"{HOLD_TRACK_MIN_M:.0f} m of the edge of the mission area")
            cfg = build_frame_config(Mission.from_points(points), base.params, base.gains, arith=base.arith)
        except (MissionError, ValueError, TypeError, ArithmeticError) as exc:
            self.counters["holds_refused"] += 1
            self.service.statustext(SEVERITY_ERROR, f"hold not possible: {exc}; surfacing")
            self.service.commands.mode_request = AutopilotMode.SURFACE
            return
        info = self.edge.firmware.last_info
        self._resume_leg = self._staged.leg if self._staged.leg is not None else (
            info.leg_index if info is not None else 0)
        fw = self.edge.firmware
        self._hold_refly = None
        if fw.leg_offset and self._staged.cfg is None:
            self._hold_refly = (fw.uploaded_mission, self._resume_leg + fw.leg_offset + 1)
        self._mission_cfg = base
        self._holding = True
        self._staged = _Staged(cfg=cfg, restart=True, leg=None)
        self.counters["holds_entered"] += 1
        self.service.statustext(SEVERITY_NOTICE, f"HOLD: heading {math.degrees(nav.heading_rad) % 360:.0f} deg, "
                                                 f"depth {points[0][2]:.1f} m at the cruise speed")

    def _prepare_params(self, params) -> None:
        base = self._base_cfg()
        if params["FRAME_PERIOD_MS"] != base.params["FRAME_PERIOD_MS"]:
            self._refuse_params(base.params, "FRAME_PERIOD_MS cannot change while running (it is the frame "
                                             "boundary of the HIL link): restart with --param or --params")
            return
        try:
            cfg = build_frame_config(base.mission, params, base.gains, arith=base.arith)
        except (ValueError, TypeError, ArithmeticError) as exc:
            self._refuse_params(base.params, str(exc))
            return
        if self._holding and self._mission_cfg is not None:
            try:
                self._mission_cfg = build_frame_config(self._mission_cfg.mission, params, base.gains,
                                                       arith=base.arith)
            except (ValueError, TypeError, ArithmeticError) as exc:
                self._refuse_params(base.params, str(exc))
                return
        self._staged.cfg = cfg
        self.counters["param_sets_prepared"] += 1
        if params["WP_RADIUS_M"] != base.params["WP_RADIUS_M"]:
            self._warn_short_legs(cfg)
        self._save(params)
        self._persist(self.service.mission, params)

    def _refuse_params(self, in_force, reason: str) -> None:
        self.counters["param_sets_refused"] += 1
        log.warning("parameter change not applied: %s", reason)
        self.service.statustext(SEVERITY_ERROR, f"parameters not applied: {reason}")
        self.service.set_params(in_force)

    def _prepare_mission(self, update) -> None:
        if update.mission is None:
            self._has_mission = False
            self._staged.leg = None
            self.counters["missions_cleared"] += 1
            self._persist(None, self._base_cfg().params)
            return
        base = self._base_cfg()
        try:
            cfg = build_frame_config(update.mission, base.params, base.gains, arith=base.arith)
        except (ValueError, TypeError, ArithmeticError) as exc:
            self.counters["missions_refused"] += 1
            flown = self._mission_cfg if self._holding and self._mission_cfg is not None else base
            self.service.restore_mission(flown.mission if self._has_mission else None, str(exc))
            return
        if self._holding:
            self._mission_cfg, self._resume_leg = cfg, 0      # flown from its start when HOLD is left
            self._hold_refly = None
        else:
            self._staged = _Staged(cfg=cfg, restart=True, leg=None)
        self._has_mission = True
        self.counters["missions_prepared"] += 1
        self._persist(update.mission, base.params)
        self.service.statustext(SEVERITY_NOTICE, f"new mission of {len(update.mission.waypoints)} waypoints: "
                                                 "sequencer restarts at its first leg")
        self._warn_short_legs(cfg)

    def _warn_short_legs(self, cfg: FrameConfig) -> None:
        """A leg inside the acceptance sphere is flown as a skip: accepted (it is a valid mission), but said."""
        short = legs_within_capture_radius(cfg.mission, cfg.params)
        if short:
            self.counters["short_leg_warnings"] += 1
            text = describe_short_legs(short, cfg.params["WP_RADIUS_M"])
            log.warning(text)
            self.service.statustext(SEVERITY_WARNING, text)
        for text in mission_warnings(cfg.mission, cfg.params):   # feasibility (autopilot/mission_checks.py)
            log.warning("mission: %s", text)
            self.service.statustext(SEVERITY_WARNING, text)

    def _steer(self, leg: int) -> None:
        try:
            self.edge.steer_to_leg(leg)
        except ValueError as exc:
            self.counters["legs_refused"] += 1
            self.service.statustext(SEVERITY_ERROR, f"set current not applied: {exc}")
            return
        self._reached_upto = leg
        self.counters["legs_steered"] += 1

    def _refly(self, waypoint: int) -> None:
        try:
            self.edge.restart_from_waypoint(waypoint)
        except ValueError as exc:
            self.counters["reflights_refused"] += 1
            self.service.statustext(SEVERITY_ERROR, f"mission start not applied: {exc}")
            return
        self._reached_upto = 0
        self.counters["reflights"] += 1
        self.service.statustext(SEVERITY_NOTICE, f"re-flying the mission from waypoint {waypoint}: transit from "
                                                 "here, then the mission on")

    def _persist(self, mission, params) -> None:
        """The mission in force and the parameters into the store (atomic; an error is told, not raised)."""
        if self.store is None:
            return
        try:
            self.store.save(StoredState(home=self.service.home, mission=mission, params=params))
        except StoreError as exc:
            self.counters["store_errors"] += 1
            log.error("store: %s", exc)
            self.service.statustext(SEVERITY_ERROR, f"not stored: {exc}")
            return
        self.counters["store_saves"] += 1

    def _save(self, params) -> None:
        path = self.params_path
        if path is None:
            return
        tmp = path.with_name(path.name + ".tmp")
        try:
            tmp.write_text(format_param_file(params))
            os.replace(tmp, path)       # a reader (or a crash) never sees a half-written file
        except OSError as exc:
            self.counters["param_save_errors"] += 1
            self.service.statustext(SEVERITY_ERROR, f"parameters not saved to {path}: {exc.strerror or exc}")
            return
        self.counters["param_files_saved"] += 1
