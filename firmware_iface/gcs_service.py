"""The ground-station link as one service the autopilot calls each frame.

    service = GcsService(endpoint, params, mission, home)        # endpoint: MavEndpoint on the --gcs link
    every frame (or more often):
        service.poll(now_us)                                      # drain the link, run the protocols, reply
        new_params = service.take_param_change()                  # ParamSet | None: swap between frames
        update = service.take_mission_change()                    # MissionUpdate | None (mission None = cleared)
        leg = service.take_leg_request()                          # int | None: steer the sequencer to this leg
        wp = service.take_waypoint_request()                      # the same request as a waypoint index
        service.publish(now_us, nav, info, cmd, timing)           # telemetry at the rates of RATE_TABLE
    if the autopilot cannot take a change: set_params(in_force), restore_mission(in_force, reason)
    events: notify_waypoint_reached(info.reached_index), notify_failsafe(on, reason), notify_mode(mode),
            statustext(severity, text)
    state:  armed, mission_started, params, mission, stats()

`now_us` is the clock of the telemetry rates: the wall clock (monotonic µs) in real time; a lockstep
autopilot passes its sample time (so a run 100x faster than real time streams every frame's telemetry,
100x as much per wall second), and then gives `poll` the wall clock as `protocol_us` for the protocols'
timeouts, because the ground station answers in wall time. The service never blocks and never raises for anything
the peer sends: a handler fault is counted (`handler_exceptions`) and the message dropped.

Identity: the endpoint's system and component ids (the autopilot's, 1/1). Mission, parameter and command
messages not addressed to us (target_system / target_component neither 0 nor ours) are ignored and
counted. `accept(msg) -> reason | None` is the seam for a system-id allow-list or a "signed only" rule
(issue 7): a reason refuses the message, counted under that reason. Frame-level signature checks belong
in the endpoint's frame_filter.

Arm state, mission start and the selected mode (`mode_request`: MISSION, HOLD, SURFACE) follow
COMMAND_LONG / SET_MODE (gcs_commands, gcs_modes); the initial values are the caller's (default: armed and
started, which is how the bench flies without a ground station; auv-autopilot boots disarmed). Clearing the
mission is refused while armed. Arming needs a mission, then `arm_check()` if one is given. FTP requests
get a NAK at once (gcs_ftp); EXTENDED_SYS_STATE follows the reported mode.
"""
from __future__ import annotations

import math
from collections import Counter, deque
from collections.abc import Callable

from pymavlink.dialects.v20 import common as mavlink

from autopilot.geo import GeoOrigin, make_origin
from autopilot.mission import Mission
from autopilot.params import ParamSet
from firmware_iface.codec import MavEndpoint
from firmware_iface.gcs_commands import COMMAND_MESSAGES, CommandHandler
from firmware_iface.gcs_ftp import FTP_MESSAGES, FtpRefuser
from firmware_iface.gcs_common import (SEVERITY_CRITICAL, SEVERITY_INFO, SEVERITY_NOTICE, TextNote, addressed_to,
                                       sender, statustext_messages)
from firmware_iface.gcs_mission import MISSION_MESSAGES, MissionConfig, MissionProtocol, MissionUpdate
from firmware_iface.gcs_params import PARAM_MESSAGES, ParamConfig, ParamProtocol
from firmware_iface.gcs_telemetry import (RATE_TABLE, RateScheduler, attitude_message, autopilot_version_message,
                                          estimator_status_message,
                                          extended_sys_state_message, global_position_int_message,
                                          heartbeat_message, home_position_message,
                                          load_permille,
                                          local_position_ned_message, nav_controller_output_message,
                                          sys_status_message, time_boot_ms, timing_messages, vfr_hud_message)
from firmware_iface.hil_commands import AutopilotMode

NOTE_LOG_SIZE = 32
_DEFAULT_MISSION_CONFIG = MissionConfig()    # GcsService's defaults (frozen: one shared instance each)
_DEFAULT_PARAM_CONFIG = ParamConfig()


def _as_origin(home) -> GeoOrigin:
    """GeoOrigin from a GeoOrigin, or from anything with lat_deg/lon_deg/alt_m (hil_contract.Home)."""
    if isinstance(home, GeoOrigin):
        return home
    return make_origin(home.lat_deg, home.lon_deg, home.alt_m)


class GcsService:
    """Mission, parameter and command protocols plus telemetry on one ground-station endpoint."""

    def __init__(self, endpoint: MavEndpoint, params: ParamSet, mission: Mission | None, home, *,
                 armed: bool = True, mission_started: bool = True, mode: AutopilotMode = AutopilotMode.STANDBY,
                 mission_config: MissionConfig = _DEFAULT_MISSION_CONFIG,
                 param_config: ParamConfig = _DEFAULT_PARAM_CONFIG,
                 rates=RATE_TABLE, arm_check: Callable[[], str | None] | None = None,
                 accept: Callable[[object], str | None] | None = None) -> None:
        self.endpoint = endpoint
        self.home = _as_origin(home)
        self.system_id = endpoint.system_id
        self.component_id = endpoint.component_id
        self.accept = accept
        self._user_arm_check = arm_check
        self.missions = MissionProtocol(self.home, mission, system_id=self.system_id,
                                        component_id=self.component_id, config=mission_config,
                                        clear_guard=self._clear_guard, run_state=self._run_state)
        self.parameters = ParamProtocol(params, param_config)
        self.commands = CommandHandler(self.missions, armed=armed, mission_started=mission_started,
                                       arm_check=self._arm_check, message_source=self._requested_message)
        self.ftp = FtpRefuser()
        self._flying: Mission | None = mission        # the mission the autopilot has taken
        self._mode = AutopilotMode(mode)
        self._failsafe = False
        self._house = RateScheduler([r for r in rates if not r.per_frame])
        self._frame = RateScheduler([r for r in rates if r.per_frame])
        self._boot_us: int | None = None
        self._now_us = 0
        self._timing: dict | None = None
        self._estimate: tuple = (None, math.nan)
        self._fixes_rejected_reported: int | None = None
        self._chunk_id = 0
        self.counters: Counter = Counter()
        self.refused: Counter = Counter()         # link-level refusals (addressing, accept hook)
        self.ignored: Counter = Counter()         # message types the service does not serve
        self.telemetry_errors: Counter = Counter()
        self.gcs_heartbeats: Counter = Counter()  # per (system, component)
        self.last_gcs_heartbeat_us: int | None = None
        self.last_error = ""
        self.notes: deque = deque(maxlen=NOTE_LOG_SIZE)

    # ---- state the autopilot reads ---------------------------------------------------------------
    @property
    def armed(self) -> bool:
        return self.commands.armed

    @property
    def mission_started(self) -> bool:
        return self.commands.mission_started

    @property
    def mode_request(self) -> AutopilotMode:
        """The mode the ground station selected: MISSION, HOLD or SURFACE (gcs_commands)."""
        return self.commands.mode_request

    @property
    def mode(self) -> AutopilotMode:
        """The mode last reported by the autopilot (notify_mode)."""
        return self._mode

    @property
    def params(self) -> ParamSet:
        return self.parameters.params

    @property
    def mission(self) -> Mission | None:
        """The mission in force (the last one accepted, possibly not yet taken by the autopilot)."""
        return self.missions.mission

    def take_param_change(self) -> ParamSet | None:
        """The new ParamSet accepted from the ground station since the last call, or None."""
        return self.parameters.take_change()

    def take_mission_change(self) -> MissionUpdate | None:
        """The new mission (or a clear, mission None) accepted since the last call, or None."""
        update = self.missions.take_update()
        if update is not None:
            self._flying = update.mission
        return update

    def take_leg_request(self) -> int | None:
        """A leg index the ground station asked to steer to (set current / mission start), or None."""
        return self.missions.take_leg_request()

    def take_waypoint_request(self) -> int | None:
        """The same request as the waypoint index asked for (the leg ending there is take_leg_request's)."""
        return self.missions.take_waypoint_request()

    def set_params(self, params: ParamSet) -> None:
        """The autopilot's own parameter set replaces the service's (and ground stations are told)."""
        self._emit(self.parameters.set_params(params))

    def restore_mission(self, mission: Mission | None, reason: str) -> None:
        """The autopilot could not take the mission handed over: `mission` (the one it still flies) is in
        force again, for downloads too, and the operator is told why (a STATUSTEXT)."""
        self.missions.restore(mission)
        self._flying = mission
        self._emit([TextNote(SEVERITY_CRITICAL, f"mission not taken: {reason}; previous mission kept")])

    # ---- per frame -------------------------------------------------------------------------------
    def poll(self, now_us: int, protocol_us: int | None = None) -> int:
        """Drain the ground-station link, run the protocols, send replies and due housekeeping
        messages (HEARTBEAT, SYS_STATUS, MISSION_CURRENT, HOME_POSITION). Returns messages handled.

        protocol_us: the clock of the protocols' timeouts (re-requests, abandoned transfers), when it is
        not `now_us`: a lockstep autopilot passes its sample time as now_us (telemetry follows the frames)
        and the wall clock here, because the ground station at the other end answers in wall time."""
        self._clock(now_us)
        proto_us = now_us if protocol_us is None else protocol_us
        messages = self.endpoint.poll()
        for msg in messages:
            self._dispatch(msg, proto_us)
        self._emit(self.missions.tick(proto_us))
        self._emit(self.parameters.tick(proto_us))
        self._housekeeping(now_us)
        return len(messages)

    def publish(self, now_us: int, nav, info, cmd, timing: dict | None = None, *, estimate=None,
                depth_sigma_m: float = math.nan) -> None:
        """Telemetry of one frame at the table's rates. nav: NavInput or None (no stream yet); info:
        FrameInfo or None (failsafe frame); cmd: ActuatorCommand or None; timing: the executive's
        stats_snapshot() or None; estimate: the navigation filter's NavEstimate (None without a filter)
        and depth_sigma_m its depth one-sigma, for ESTIMATOR_STATUS. Messages that need a missing record
        are skipped, not sent stale."""
        self._clock(now_us)
        if timing is not None:
            self._timing = timing
        self._estimate = (estimate, depth_sigma_m)
        if info is not None and self._mode != AutopilotMode.HOLD:   # in HOLD the frames fly the hold track
            self._emit(self.missions.observe_progress(info.leg_index, info.mission_complete))
        t_ms = time_boot_ms(now_us, self._boot_us)
        for name in self._frame.due(now_us):
            try:
                msgs = self._frame_message(name, t_ms, nav, info, cmd)
            except Exception as exc:  # a telemetry fault must not stop the autopilot's frame
                self.telemetry_errors[name] += 1
                self.last_error = f"telemetry {name}: {exc!r}"
                continue
            self._emit(msgs)
        self._housekeeping(now_us)

    # ---- events from the autopilot ---------------------------------------------------------------
    def notify_waypoint_reached(self, waypoint_index: int) -> None:
        """Mission.waypoints[waypoint_index] was captured: pass FrameInfo.reached_index every frame
        (its -1, nothing captured, is ignored)."""
        if waypoint_index < 0:
            return
        item = self.missions.item_of_waypoint(waypoint_index)
        self._emit([self.missions.item_reached_message(waypoint_index),
                    TextNote(SEVERITY_INFO, f"reached waypoint {waypoint_index} (item {item})")])

    def notify_failsafe(self, on: bool, reason: str = "") -> None:
        """Failsafe engaged (on) or left; a STATUSTEXT and a HEARTBEAT at once, only on a change."""
        if bool(on) == self._failsafe:
            return
        self._failsafe = bool(on)
        text = f"FAILSAFE: {reason or 'engaged'}" if on else "failsafe cleared"
        self._emit([TextNote(SEVERITY_CRITICAL if on else SEVERITY_NOTICE, text)])
        self._send_heartbeat()

    def notify_mode(self, mode: AutopilotMode) -> None:
        """The autopilot's mode (HEARTBEAT custom_mode); a STATUSTEXT and a HEARTBEAT on a change."""
        mode = AutopilotMode(mode)
        if mode == self._mode:
            return
        self._mode = mode
        self._emit([TextNote(SEVERITY_NOTICE, f"mode {mode.name}")])
        self._send_heartbeat()
        self._emit([extended_sys_state_message(mode)])

    def statustext(self, severity: int, text: str) -> None:
        """Send an operator message (e.g. an input the autopilot refused elsewhere)."""
        self._emit([TextNote(severity, text)])

    # ---- reporting -------------------------------------------------------------------------------
    def stats(self) -> dict:
        """Counters of every protocol and every refusal, as plain JSON-able values."""
        refused = {"frames": dict(self.endpoint.counters.refused), "link": dict(self.refused),
                   "mission": dict(self.missions.refused),
                   "params": dict(self.parameters.refused), "commands": dict(self.commands.refused),
                   "ftp": dict(self.ftp.refused)}
        return {
            "armed": self.armed, "mission_started": self.mission_started, "mode": self._mode.name,
            "failsafe": self._failsafe, "mission_items": self.missions.item_count,
            "counters": dict(self.counters), "mission": dict(self.missions.counters),
            "params": dict(self.parameters.counters), "commands": dict(self.commands.counters),
            "ftp": dict(self.ftp.counters), "mode_request": self.mode_request.name,
            "refused": refused, "refused_total": self.refused_total(), "ignored": dict(self.ignored),
            "telemetry_errors": dict(self.telemetry_errors), "last_error": self.last_error,
            "gcs_heartbeats": {f"{s}/{c}": n for (s, c), n in self.gcs_heartbeats.items()},
            "notes": [{"t_us": t, "severity": n.severity, "text": n.text} for t, n in self.notes],
            "endpoint": self.endpoint.stats(),
        }

    def refused_total(self) -> int:
        """Every input refused: frames by the endpoint's frame_filter (signing, sysid allow-list), messages
        by the addressing check or the accept hook, and inputs by a protocol."""
        return (sum(self.endpoint.counters.refused.values()) + sum(self.refused.values())
                + sum(self.missions.refused.values())
                + sum(self.parameters.refused.values()) + sum(self.commands.refused.values()))

    # ---- internals -------------------------------------------------------------------------------
    def _clock(self, now_us: int) -> None:
        if self._boot_us is None:
            self._boot_us = now_us
        self._now_us = now_us

    def _run_state(self) -> int:
        if not self.commands.mission_started:
            return mavlink.MISSION_STATE_NOT_STARTED
        if self.commands.armed and not self._failsafe and self.commands.mode_request == AutopilotMode.MISSION:
            return mavlink.MISSION_STATE_ACTIVE
        return mavlink.MISSION_STATE_PAUSED

    def _dispatch(self, msg, now_us: int) -> None:
        kind = msg.get_type()
        if sender(msg) == (self.system_id, self.component_id):
            self.refused["own_echo"] += 1
            return
        if kind == "HEARTBEAT":
            self.gcs_heartbeats[sender(msg)] += 1
            self.last_gcs_heartbeat_us = now_us
            return
        if kind in MISSION_MESSAGES:
            machine = self.missions
        elif kind in PARAM_MESSAGES:
            machine = self.parameters
        elif kind in COMMAND_MESSAGES:
            machine = self.commands
        elif kind in FTP_MESSAGES:
            machine = self.ftp
        else:
            self.ignored[kind] += 1
            return
        if not addressed_to(msg, self.system_id, self.component_id):
            self.refused["not_for_us"] += 1
            return
        try:
            reason = self.accept(msg) if self.accept is not None else None
            if reason is not None:
                self.refused[reason] += 1
                return
            out = machine.handle(msg, now_us)
        except Exception as exc:  # nothing a peer sends may take the autopilot down: count and drop
            self.counters["handler_exceptions"] += 1
            self.last_error = f"{kind}: {exc!r}"
            return
        self.counters[f"handled:{kind}"] += 1
        self._emit(out)

    def _emit(self, items: list) -> None:
        for item in items:
            if isinstance(item, TextNote):
                self.notes.append((self._now_us, item))
                self._chunk_id = self._chunk_id % 0xFFFF + 1
                for msg in statustext_messages(item.severity, item.text, self._chunk_id):
                    self.endpoint.send(msg)
            else:
                self.endpoint.send(item)

    def _send_heartbeat(self) -> None:
        self.endpoint.send(heartbeat_message(self._mode, armed=self.armed))

    def _housekeeping(self, now_us: int) -> None:
        for name in self._house.due(now_us):
            if name == "HEARTBEAT":
                self._send_heartbeat()
            elif name == "SYS_STATUS":
                self._emit([self._sys_status()])
            elif name == "MISSION_CURRENT":
                self._emit([self.missions.mission_current_message()])
            elif name == "HOME_POSITION":
                self._emit([home_position_message(self.home, now_us)])
            elif name == "EXTENDED_SYS_STATE":
                self._emit([extended_sys_state_message(self._mode)])
            else:
                self.telemetry_errors[f"unknown row {name}"] += 1

    def _sys_status(self):
        link = self.endpoint.stats()
        received = sum(link["msgs_in"].values())
        lost = link["seq_lost"]
        drop = 10_000.0 * lost / (received + lost) if received + lost else 0.0
        return sys_status_message(healthy=not self._failsafe, load_permille=load_permille(self._timing),
                                  drop_rate_cpercent=drop, errors_comm=link["bad_crc"] + link["bad_frames"],
                                  refused_inputs=self.refused_total())

    def _frame_message(self, name: str, t_ms: int, nav, info, cmd) -> list:
        if name == "EXECUTIVE_TIMING":
            return timing_messages(t_ms, self._timing) if self._timing is not None else []
        if name == "ESTIMATOR_STATUS":
            return self._estimator_status()
        if nav is None:
            return []
        if name == "ATTITUDE":
            return [attitude_message(t_ms, nav)]
        if name == "GLOBAL_POSITION_INT":
            return [global_position_int_message(t_ms, nav, self.home)]
        if name == "LOCAL_POSITION_NED":
            return [local_position_ned_message(t_ms, nav)]
        if name == "VFR_HUD":
            return [vfr_hud_message(nav, cmd, self.home, float(self.params["SPD_RPM_MAX"]))]
        if name == "NAV_CONTROLLER_OUTPUT":
            return [] if info is None else [nav_controller_output_message(nav, info, self._target(info))]
        raise KeyError(f"no builder for telemetry row {name!r}")

    def _estimator_status(self) -> list:
        estimate, depth_sigma_m = self._estimate
        if estimate is None:
            return []
        last = self._fixes_rejected_reported
        self._fixes_rejected_reported = estimate.fixes_rejected
        glitch = last is not None and estimate.fixes_rejected > last
        return [estimator_status_message(self._now_us - self._boot_us, estimate, depth_sigma_m, glitch)]

    def _target(self, info):
        mission = self._flying
        if mission is None:
            return None
        index = min(info.leg_index + 1, len(mission.waypoints) - 1)
        return mission.waypoints[index]

    def _requested_message(self, msg_id: int):
        if msg_id == mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            return autopilot_version_message()
        if msg_id == mavlink.MAVLINK_MSG_ID_HOME_POSITION:
            return home_position_message(self.home, self._now_us)
        return None

    def _clear_guard(self) -> str | None:
        return "vehicle armed, disarm first" if self.commands.armed else None

    def _arm_check(self) -> str | None:
        if self.missions.mission is None:
            return "no mission"
        return self._user_arm_check() if self._user_arm_check is not None else None
