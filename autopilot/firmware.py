"""The autopilot's frame work cut into the executive's task table.

The laws are pure (autopilot.frame); this module owns their state between frames, the one-sample input
latch and the output slot, and hands the executive its static table:

    latch_inputs -> guidance -> control -> write_outputs -> telemetry (slack) -> housekeeping (slack)

The input driver (the HIL adapter or the in-process bench) calls `offer_input` whenever a sample arrives;
`latch_inputs` takes the newest one as the frame's consistent snapshot. `write_outputs` publishes the frame's
command through the output callback. A frame the executive skips runs none of these, so the output slot, and
the actuators behind it, hold their last value.

Failsafe: when the latched sample is older than FS_TIMEOUT_MS at the frame's release, or there is none,
the frame does not run the laws and commands the failsafe output (planes neutral, propeller stopped); the
laws' state is kept, and control resumes from it with the next fresh sample. Entries and exits are counted.

Navigation (Firmware(..., navigation=True); docs/navigation.md): the driver offers sensor samples with
`offer_samples` instead of a NavInput, and a `navigation` task at the head of the table runs the filter over
the frame's batch in arrival order and offers its estimate at the frame's release time as the frame's input.
While the filter is not initialised, or a health flag in NAV_FS_MASK is raised, no input is offered and the
frame takes the failsafe above (counted in nav_failsafe_frames). The filter's state survives a
reconfiguration, a new mission included: where the vehicle is does not depend on the mission.

Arming (set by the ground-station wiring, autopilot/app/gcs_link.py; True by default, which is how the
bench flies without a ground station): a disarmed frame does not run the laws either and commands the
same neutral / stopped output; the laws' state is kept, and the first armed frame resumes from it.
Between frames the wiring may swap the FrameConfig as a whole (`reconfigure`) or steer the sequencer to a
leg (`steer_to_leg`); neither is ever called from inside a frame.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from autopilot.executive import Task
from autopilot.frame import FrameConfig, build_frame_config, frame_control, frame_guidance, initial_frame_state
from autopilot.mission import Mission, MissionError, Waypoint
from autopilot.guidance import initial_guidance_state
from autopilot.nav.estimate import nav_output
from autopilot.nav.filter import initial_nav_state, make_nav_params, nav_command, nav_step
from autopilot.nav.health import NOT_READY, make_health_params, stops_mission
from autopilot.waypoints import SequencerState
from autopilot.records import NEUTRAL_STOP, ActuatorCommand, NavInput

# Time budgets (µs) per task, from the frame compute measured on this machine with margin (see
# docs/executive.md): the full float frame runs in about 0.1-0.2 ms, fixed point in about 0.5-1 ms.
BUDGET_NAV_US = 3_000
BUDGET_LATCH_US = 200
# Samples kept between two navigation tasks (a 500 ms frame brings about 20 at the presets' rates);
# beyond this they are dropped and counted.
NAV_SAMPLES_MAX = 256
BUDGET_GUIDANCE_US = 3_000
BUDGET_CONTROL_US = 3_000
BUDGET_WRITE_US = 2_000
BUDGET_TELEMETRY_US = 5_000
BUDGET_HOUSEKEEPING_US = 20_000


class Firmware:
    """State holder and task bodies of the autopilot around the pure frame law."""

    def __init__(self, cfg: FrameConfig, on_output: Callable[[ActuatorCommand, int], None] | None = None,
                 on_frame: Callable[[object, ActuatorCommand], None] | None = None,
                 housekeeping: Callable[[], None] | None = None, navigation: bool = False):
        self.cfg = cfg
        self.state = initial_frame_state(cfg)
        self._fs_timeout_us = int(cfg.params["FS_TIMEOUT_MS"]) * 1000
        self._on_output = on_output
        self._on_frame = on_frame
        self._housekeeping = housekeeping
        self._pending: NavInput | None = None
        self._latched: NavInput | None = None
        self._latched_velocity: tuple | None = None   # the filter's velocity over the ground (navigation)
        self._guidance = None
        self._cmd: ActuatorCommand = NEUTRAL_STOP
        self._cmd_t_us = 0
        self.output: ActuatorCommand = NEUTRAL_STOP
        self.last_info = None
        self.in_failsafe = False
        self.failsafe_entries = 0
        self.failsafe_exits = 0
        self.frames_run = 0
        self.armed = True
        self.disarmed_frames = 0
        self.reconfigurations = 0
        self.uploaded_mission: Mission = cfg.mission   # what restart_from_waypoint re-flies
        self.leg_offset = 0    # leg j of the config in force is leg j + leg_offset of uploaded_mission
        self.navigation = navigation
        self._samples: list = []
        self.samples_dropped = 0
        self.nav_failsafe_frames = 0
        self.nav_estimate = None
        self.nav_flags = NOT_READY
        if navigation:
            self._nav_p = make_nav_params(cfg.ar, cfg.params)
            self._nav_h = make_health_params(self._nav_p, cfg.params)
            self.nav_state = initial_nav_state(self._nav_p)

    # ---- driver side (any time) ----
    def offer_input(self, nav: NavInput) -> None:
        """Hand over the newest validated navigation sample (the edge has refused bad ones)."""
        self._pending = nav

    def offer_samples(self, samples) -> None:
        """Hand over sensor samples (autopilot.nav.samples, validated by the edge) in arrival order."""
        room = NAV_SAMPLES_MAX - len(self._samples)
        if len(samples) > room:
            self.samples_dropped += len(samples) - max(room, 0)
            samples = samples[:max(room, 0)]
        self._samples.extend(samples)

    def reset_session(self) -> None:
        """A new simulator session: forget the input history (the laws' state is re-initialised)."""
        self._pending = None
        self._latched = None
        self.state = initial_frame_state(self.cfg)
        if self.navigation:
            self._samples = []
            self.nav_state = initial_nav_state(self._nav_p)

    @property
    def latched(self) -> NavInput | None:
        """The sample the last frame latched (None before the first)."""
        return self._latched

    # ---- between frames (the ground-station wiring) ----
    def reconfigure(self, cfg: FrameConfig, restart: bool) -> None:
        """Swap the FrameConfig as a whole. restart: a new mission, so the sequencer starts at leg 0 and
        every law starts from its initial state; otherwise (new parameters, same mission) the laws' state
        and the sequencer's position are kept and the next frame computes with the new constants."""
        self.cfg = cfg
        self._fs_timeout_us = int(cfg.params["FS_TIMEOUT_MS"]) * 1000
        if restart:
            self.state = initial_frame_state(cfg)
            self.uploaded_mission = cfg.mission
            self.leg_offset = 0
        if self.navigation:
            self._nav_p = make_nav_params(cfg.ar, cfg.params)
            self._nav_h = make_health_params(self._nav_p, cfg.params)
        self.reconfigurations += 1

    def restart_from_waypoint(self, waypoint_index: int) -> None:
        """Re-fly the uploaded mission from waypoint `waypoint_index` (a ground station's MISSION_START at
        that waypoint's item after COMPLETE, autopilot/app/gcs_link.py): a transit leg from where the vehicle
        is now to that waypoint at the speed of the leg that ends there, then the mission's legs from it on.
        The sequencer starts on the transit leg, so nothing behind the vehicle is "captured" at once.
        `leg_offset` maps the new legs back to the uploaded mission's (the transit is the leg that ends at the
        waypoint).
        ValueError (the reason) before the first sample, or for an index that is not a waypoint."""
        mission = self.uploaded_mission
        wps = mission.waypoints
        if not 0 <= waypoint_index < len(wps):
            raise ValueError(f"waypoint {waypoint_index} is not a waypoint of the mission (0..{len(wps) - 1})")
        nav = self._latched
        if nav is None:
            raise ValueError("no navigation sample yet: the vehicle's position is unknown")
        speeds = mission.leg_speeds_m_s(self.cfg.params["SPD_CRUISE_M_S"])
        speed = speeds[waypoint_index - 1] if waypoint_index >= 1 else speeds[0]
        here = Waypoint(nav.north_m, nav.east_m, max(nav.depth_m, 0.0), speed_m_s=speed)
        rest = wps[waypoint_index:]
        try:
            new = Mission(waypoints=(here,) + rest)
        except MissionError:
            if len(rest) < 2:      # already at the last waypoint: nothing left to fly
                raise ValueError(f"the vehicle is at waypoint {waypoint_index}, the last: nothing to re-fly") from None
            new, waypoint_index = Mission(waypoints=(here,) + rest[1:]), waypoint_index + 1
        cfg = build_frame_config(new, self.cfg.params, self.cfg.gains, arith=self.cfg.arith)
        uploaded = self.uploaded_mission
        self.reconfigure(cfg, restart=True)
        self.uploaded_mission = uploaded
        self.leg_offset = waypoint_index - 1

    def steer_to_leg(self, leg_index: int) -> None:
        """Make `leg_index` the active leg (a ground station's set-current): guidance starts it from a
        fresh state, as after a capture; the pitch trim and the speed integrator are kept."""
        if not 0 <= leg_index < len(self.cfg.legs):
            raise ValueError(f"leg {leg_index} is not a leg of the mission (0..{len(self.cfg.legs) - 1})")
        self.state = replace(self.state, seq=SequencerState(leg_index=leg_index, mission_complete=False),
                             guid_h=initial_guidance_state(self.cfg.guid_h),
                             guid_v=initial_guidance_state(self.cfg.guid_v))

    # ---- task bodies: fn(frame_index, release_ns) ----
    def navigation_task(self, frame: int, release_ns: int) -> None:
        """The filter over the samples since the last frame, then its estimate at the release time."""
        p = self._nav_p
        num = p.ar.num
        state = nav_command(self.nav_state, num(self.output.rudder_rad), num(self.output.stern_plane_rad))
        for sample in self._samples:
            state = nav_step(p, state, sample)
        self._samples = []
        self.nav_state = state
        nav, est = nav_output(p, self._nav_h, state, release_ns // 1000)
        self.nav_estimate = est
        self.nav_flags = est.flags if est is not None else NOT_READY
        if nav is None or stops_mission(self._nav_h, self.nav_flags):
            self._pending = None
            self.nav_failsafe_frames += 1
        else:
            self._pending = nav

    def latch_inputs(self, frame: int, release_ns: int) -> None:
        self._latched = self._pending
        est = self.nav_estimate
        self._latched_velocity = (est.vn_m_s, est.ve_m_s, est.vd_m_s) \
            if self.navigation and est is not None and self._pending is not None else None

    def guidance(self, frame: int, release_ns: int) -> None:
        """Guidance task: failsafe and arming checks, then sequencing, track errors, psi_com / theta_com."""
        self._guidance = None
        nav = self._latched
        release_us = release_ns // 1000
        stale = nav is None or release_us - nav.t_us > self._fs_timeout_us
        if stale:
            if not self.in_failsafe:
                self.in_failsafe = True
                self.failsafe_entries += 1
            self._cmd = NEUTRAL_STOP
            self._cmd_t_us = nav.t_us if nav is not None else release_us
            self.last_info = None
            return
        if self.in_failsafe:
            self.in_failsafe = False
            self.failsafe_exits += 1
        if not self.armed:
            self._cmd = NEUTRAL_STOP
            self._cmd_t_us = nav.t_us
            self.last_info = None
            self.disarmed_frames += 1
            return
        self._guidance = frame_guidance(self.cfg, self.state, nav, self._latched_velocity)

    def control(self, frame: int, release_ns: int) -> None:
        """Control task: the sliding-mode heading and pitch laws and the speed law on guidance's commands.

        When guidance decided on the failsafe or disarmed output there is nothing to do: that output stands.
        """
        g = self._guidance
        if g is None:
            return
        self._guidance = None
        cmd, self.state, info = frame_control(self.cfg, self.state, g)
        self._cmd = cmd
        self._cmd_t_us = g.nav.t_us
        self.last_info = info
        self.frames_run += 1

    def guidance_control(self, frame: int, release_ns: int) -> None:
        """Both halves in one call (the guidance task, then the control task)."""
        self.guidance(frame, release_ns)
        self.control(frame, release_ns)

    def write_outputs(self, frame: int, release_ns: int) -> None:
        self.output = self._cmd
        if self._on_output is not None:
            self._on_output(self._cmd, self._cmd_t_us)

    def telemetry(self, frame: int, release_ns: int) -> None:
        if self._on_frame is not None and self.last_info is not None:
            self._on_frame(self.last_info, self._cmd)

    def housekeeping_task(self, frame: int, release_ns: int) -> None:
        if self._housekeeping is not None:
            self._housekeeping()

    def task_table(self) -> tuple[Task, ...]:
        """The static table, in frame order (critical first, then slack)."""
        nav = (Task("navigation", 1, BUDGET_NAV_US, self.navigation_task),) if self.navigation else ()
        return nav + (
            Task("latch_inputs", 1, BUDGET_LATCH_US, self.latch_inputs),
            Task("guidance", 1, BUDGET_GUIDANCE_US, self.guidance),
            Task("control", 1, BUDGET_CONTROL_US, self.control),
            Task("write_outputs", 1, BUDGET_WRITE_US, self.write_outputs),
            Task("telemetry", 1, BUDGET_TELEMETRY_US, self.telemetry, slack=True),
            Task("housekeeping", 2, BUDGET_HOUSEKEEPING_US, self.housekeeping_task, slack=True),
        )
