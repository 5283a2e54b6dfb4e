"""The autopilot's HIL edge over an in-memory link, driven sample by sample: the lockstep handshake of
docs/hil-interface.md §10.2, sessions (§9), refusals (§5), link loss (§11), completion, real-time latching."""
import dataclasses
import math
import time
from types import SimpleNamespace

import pytest

from autopilot.app.hil_lockstep import LockstepEdge
from autopilot.app.hil_realtime import RealtimeEdge
from autopilot.frame import build_frame_config
from autopilot.params import ParamSet
from firmware_iface.codec import MavEndpoint
from firmware_iface.hil_messages import (
    AutopilotMode,
    autopilot_mode_of,
    decode_actuator_controls,
    odometry_from_snapshot,
    simulator_heartbeat,
)
from firmware_iface.links_memory import memory_pair
from hil_sim.run_inproc import build_plant, load_mission
from hil_sim.scenario import load_scenario

FRAME_US = 500_000


class FakeWall:
    """Wall clock under the test's control (ns)."""

    def __init__(self) -> None:
        self.t_ns = 1_000_000_000
        self.spin_ns = 0
        self.perf_ns = time.perf_counter_ns

    def now_ns(self) -> int:
        return self.t_ns


@pytest.fixture()
def bench():
    scenario = load_scenario("paper")
    mission = load_mission(scenario).mission
    _, plant = build_plant(scenario)
    cfg = build_frame_config(mission, ParamSet.default(), "nps_auv_u1p5")
    sim_link, ap_link = memory_pair("edge-test")
    sim = MavEndpoint(sim_link, 1, 25)
    wall = FakeWall()
    ns = SimpleNamespace(sim=sim, wall=wall, snap=plant.snapshot(), mission=mission, cfg=cfg)
    ns.lockstep = LockstepEdge(MavEndpoint(ap_link, 1, 1), cfg, now_ns=wall.now_ns, perf_ns=time.perf_counter_ns)
    yield ns
    sim_link.close()
    ap_link.close()


def send_sample(b, t_us, session=7, **snapshot_changes):
    b.sim.send(odometry_from_snapshot(dataclasses.replace(b.snap, t_us=t_us, **snapshot_changes), session))


def send_raw(b, msg):
    b.sim.send(msg)


def answers(b):
    """(time_usec, decoded ActuatorSample, raw message) of every HIL_ACTUATOR_CONTROLS received."""
    out = []
    for msg in b.sim.poll():
        if msg.get_type() == "HIL_ACTUATOR_CONTROLS":
            sample, reason = decode_actuator_controls(msg)
            assert reason is None
            out.append((msg.time_usec, sample, msg))
    return out


def test_a_sample_at_a_frame_boundary_is_answered_once_with_its_stamp_and_the_lockstep_flag(bench):
    edge = bench.lockstep
    for k in range(3):
        send_sample(bench, k * FRAME_US)
        edge.drain()
    got = answers(bench)
    assert [t for t, _, _ in got] == [0, FRAME_US, 2 * FRAME_US]
    assert all(sample.lockstep and sample.armed for _, sample, _ in got)
    assert edge.firmware.frames_run == 3 and edge.counters.frames_answered == 3
    assert len(edge.frame_log) == 3 and edge.frame_log.column("t_s") == [0.0, 0.5, 1.0]


def test_a_repeated_sample_is_answered_from_the_stored_answer_without_running_the_frame_again(bench):
    edge = bench.lockstep
    send_sample(bench, 0)
    edge.drain()
    send_sample(bench, 0)
    send_sample(bench, 0)
    edge.drain()
    got = answers(bench)
    assert [t for t, _, _ in got] == [0, 0, 0]
    assert got[1][2].controls == got[0][2].controls == got[2][2].controls
    assert edge.firmware.frames_run == 1
    assert edge.counters.duplicates_answered == 2 and edge.executive.frames == 1


def test_an_older_sample_of_the_same_session_is_stale_ignored_and_counted(bench):
    edge = bench.lockstep
    for t in (0, FRAME_US, 2 * FRAME_US):
        send_sample(bench, t)
        edge.drain()
    answers(bench)
    send_sample(bench, FRAME_US)
    edge.drain()
    assert answers(bench) == []
    assert edge.counters.samples_stale == 1 and edge.firmware.frames_run == 3


@pytest.mark.parametrize("restart", [
    {"session": 8, "t_us": 0},           # a new session number
    {"session": 7, "t_us": 0},           # the same number drawn again: time back to 0
])
def test_a_new_stream_restarts_the_mission_without_a_restart_of_the_process(bench, restart):
    edge = bench.lockstep
    for t in (0, FRAME_US, 2 * FRAME_US):
        send_sample(bench, t, session=7)
        edge.drain()
    answers(bench)
    send_sample(bench, restart["t_us"], session=restart["session"])
    edge.drain()
    assert [t for t, _, _ in answers(bench)] == [0]
    assert edge.counters.new_streams == 1 and edge.counters.streams == 2
    assert edge.executive.frames == 1 and len(edge.previous_executive_stats) == 1
    assert [e["event"] for e in edge.events] == ["stream_started", "new_stream"]


@pytest.mark.parametrize("wire, reason", [
    ({"quality": -1}, "quality_failed"),
    ({"x": math.nan}, "non_finite.x"),
    ({"frame_id": 8}, "frame_id"),
    ({"z": -50.0}, "range.z"),
])
def test_refused_samples_are_counted_by_reason_and_never_answered(bench, wire, reason):
    edge = bench.lockstep
    msg = odometry_from_snapshot(bench.snap, 7)
    for name, value in wire.items():
        setattr(msg, name, value)
    send_raw(bench, msg)
    edge.drain()
    assert answers(bench) == []
    assert edge.decoder.counters.rejected == {reason: 1}
    assert edge.firmware.frames_run == 0 and edge.mode() == AutopilotMode.STANDBY


def test_a_stamp_between_frame_boundaries_runs_no_frame(bench):
    edge = bench.lockstep
    send_sample(bench, 0)
    edge.drain()
    send_sample(bench, 250_000)
    edge.drain()
    assert [t for t, _, _ in answers(bench)] == [0]
    assert edge.counters.samples_not_due == 1 and edge.firmware.frames_run == 1


def test_lockstep_silence_beyond_fs_timeout_is_reported_as_failsafe_and_the_next_sample_leaves_it(bench):
    edge = bench.lockstep
    send_sample(bench, 0)
    edge.drain()
    bench.wall.t_ns += 1_500_000_000            # exactly the timeout: not yet
    edge.watch_link(bench.wall.now_ns())
    assert not edge.in_failsafe
    bench.wall.t_ns += 1_000_000
    edge.watch_link(bench.wall.now_ns())
    assert edge.in_failsafe and edge.mode() == AutopilotMode.FAILSAFE and edge.failsafe_entries == 1
    beats = [m for m in bench.sim.poll() if m.get_type() == "HEARTBEAT"]
    assert autopilot_mode_of(beats[-1].custom_mode) == AutopilotMode.FAILSAFE
    send_sample(bench, FRAME_US)
    edge.drain()
    assert not edge.in_failsafe and edge.failsafe_exits == 1 and edge.mode() == AutopilotMode.MISSION
    assert [t for t, _, _ in answers(bench)] == [FRAME_US]


def test_completion_is_announced_by_heartbeat_before_a_disarmed_answer(bench):
    edge = bench.lockstep
    points = [(0.0, 30.0, 1.0)] + [wp.as_tuple() for wp in bench.mission.waypoints[1:]]
    for k, (north, east, depth) in enumerate(points):
        send_sample(bench, k * FRAME_US, north_m=north, east_m=east, depth_m=depth)
        edge.drain()
    received = bench.sim.poll()
    assert edge.mission_complete and edge.mode() == AutopilotMode.COMPLETE
    kinds = [(m.get_type(), autopilot_mode_of(m.custom_mode) if m.get_type() == "HEARTBEAT" else None)
             for m in received]
    complete_at = kinds.index(("HEARTBEAT", AutopilotMode.COMPLETE))
    last_answer = received[complete_at + 1]
    assert last_answer.get_type() == "HIL_ACTUATOR_CONTROLS"
    sample, _ = decode_actuator_controls(last_answer)
    assert not sample.armed and sample.t_us == edge.mission_complete_t_us
    # the answer carries the completion too (a lossy link may drop the heartbeat); the earlier ones do not
    assert sample.mission_complete
    earlier = [decode_actuator_controls(m)[0] for m in received[:complete_at]
               if m.get_type() == "HIL_ACTUATOR_CONTROLS"]
    assert earlier and not any(a.mission_complete for a in earlier)


def test_the_simulators_stop_heartbeat_is_noticed(bench):
    edge = bench.lockstep
    send_raw(bench, simulator_heartbeat(lockstep=True, running=True))
    edge.drain()
    assert edge.sim_stopped_ns is None
    send_raw(bench, simulator_heartbeat(lockstep=True, running=False))
    edge.drain()
    assert edge.sim_stopped_ns == bench.wall.now_ns()


def test_a_simulator_in_the_other_mode_is_reported_as_a_mismatch(bench):
    edge = bench.lockstep
    send_raw(bench, simulator_heartbeat(lockstep=False, running=True))
    edge.drain()
    assert edge.counters.mode_mismatch == 1


def test_real_time_answers_carry_the_latched_samples_stamp_and_fail_safe_on_a_stale_latch():
    scenario = load_scenario("paper")
    _, plant = build_plant(scenario)
    cfg = build_frame_config(load_mission(scenario).mission, ParamSet.default(), "nps_auv_u1p5")
    sim_link, ap_link = memory_pair("edge-rt")
    sim = MavEndpoint(sim_link, 1, 25)
    wall = FakeWall()
    edge = RealtimeEdge(MavEndpoint(ap_link, 1, 1), cfg, wall=wall)
    snap = plant.snapshot()
    ex = edge.executive
    ex.start(wall.t_ns)
    for stamp_us in (40_000, 90_000):                         # two samples; the newest is latched
        sim.send(odometry_from_snapshot(dataclasses.replace(snap, t_us=stamp_us), 3))
    ex.tick(wall.now_ns())
    got = [m for m in sim.poll() if m.get_type() == "HIL_ACTUATOR_CONTROLS"]
    assert [m.time_usec for m in got] == [90_000] and not got[0].flags
    wall.t_ns += 2 * 1_000_000_000                             # no sample for 2 s > FS_TIMEOUT
    ex.tick(wall.now_ns())
    got = [m for m in sim.poll() if m.get_type() == "HIL_ACTUATOR_CONTROLS"]
    sample, _ = decode_actuator_controls(got[-1])
    assert edge.in_failsafe and edge.failsafe_entries == 1
    assert sample.t_us == 90_000 and sample.command.propeller_rpm == 0.0 and sample.command.rudder_rad == 0.0
    sim_link.close()
    ap_link.close()
