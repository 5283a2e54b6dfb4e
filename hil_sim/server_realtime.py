"""The simulator's real-time loop (docs/hil-interface.md §10.1 and §11).

Step k starts at the absolute deadline t0 + k * 10 ms of the monotonic clock, integer ns, so the
schedule cannot drift; between deadlines the loop waits on the link and applies each valid actuator
message as it arrives (it takes effect at the next plant step) and spins the last SPIN_NS for a precise
start. The lateness of every step start is recorded (step jitter). A step that starts late is not
skipped (the plant's time must keep up with the wall, as the water's does): the following steps run back
to back until the schedule is met again. This machine's hypervisor stops the whole VM for up to ~250 ms
a few times a minute; those are caught up. If the loop falls more than MAX_BEHIND_NS behind (the process
was stopped), the missed whole steps are given up instead of being run in a burst: the schedule moves on
by them (counted in slipped_steps, and visible in the pacing error).

State samples (ODOMETRY + HIL_STATE_QUATERNION) go out every 100/STATE_RATE steps, stamped with the
plant's time. The control latency of each answer (its arrival - the wall time its sample was sent at)
is recorded. COMMAND_HOLD: the last applied command is held for at most command_hold_us after the last
valid answer (or after the loop started), then planes neutral + propeller stopped until a valid answer
arrives; both events are counted and logged.

Sensor mode (docs/hil-interface.md §17.4): each sensor sample goes out at the step it falls due (the
step's deadline is its time on the wall), a USBL fix at its measurement time + latency with the measurement
stamp; at every 500 ms of simulated time the boundary marker (and HIL_STATE_QUATERNION) follow the step's
samples. The messages are those of lockstep; only when they leave differs. Samples due while muted are lost.
"""
from __future__ import annotations

from hil_sim.server_config import SIM_DT_NS, STEPS_PER_FRAME

SPIN_NS = 300_000
# Stalls of the machine up to this long are caught up (at most 100 steps back to back, ~5 ms of compute);
# a longer one (the process was stopped) is given up and counted instead.
MAX_BEHIND_NS = 1_000_000_000


def run_realtime(server) -> str:
    """Step the plant at 100 Hz of wall time; returns the stop reason (see SimServer.run)."""
    cfg = server.config
    now_ns = server.now_ns
    hold_ns = cfg.command_hold_us * 1000
    t0 = now_ns() + SIM_DT_NS
    start = t0
    server.schedule_t0_ns = t0
    k = 0
    late_list = server.step_late_ns
    while True:
        deadline = t0 + k * SIM_DT_NS
        _wait_until(server, deadline)
        now = now_ns()
        late = now - deadline
        if late > MAX_BEHIND_NS:
            missed = late // SIM_DT_NS
            t0 += missed * SIM_DT_NS
            server.schedule_t0_ns = t0
            server.counters.slipped_steps += missed
            late -= missed * SIM_DT_NS
        if late >= SIM_DT_NS:
            server.counters.late_steps += 1
        late_list.append(late)
        _apply_answers(server)
        reference = server.last_answer_ns if server.last_answer_ns is not None else start
        if not server.in_safe_action and now - reference > hold_ns:
            server.safe_action()
        if server.in_safe_action:
            server.counters.safe_steps += 1
        if server.stop():
            reason = "stop_requested"
            break
        if cfg.stop_on_complete and server.autopilot_complete:
            reason = "mission_complete"
            break
        muted = server.muted_at(server.snap.t_us)
        if server.suite is not None:
            if muted:
                server.drop_samples()
            elif k % STEPS_PER_FRAME == 0:
                server.send(server.state_messages(server.snap))
            else:
                server.send_samples()
            if not muted:
                server.heartbeat_if_due(now)
        elif not muted:
            if k % server.steps_per_sample == 0:
                server.send(server.state_messages(server.snap))
            server.heartbeat_if_due(now)
        if k >= server.max_steps:
            reason = "duration"
            break
        server.step()
        k += 1
    wall_s = (now - start) / 1e9
    sim_s = k * SIM_DT_NS / 1e9
    server.pacing = {
        "sim_s": round(sim_s, 6),
        "wall_s": round(wall_s, 6),
        "error_fraction": round((wall_s - sim_s) / sim_s, 6) if sim_s > 0 else None,
        "slipped_steps": server.counters.slipped_steps,
        "start_ns": start,
    }
    return reason


def _apply_answers(server) -> None:
    for sample in server.poll():
        # Control latency: arrival of the answer - the wall time at which its sample was due (and sent).
        server.latency_ns.append(server.now_ns() - (server.schedule_t0_ns + sample.t_us * 1000))
        server.apply(sample)


def _wait_until(server, deadline_ns: int) -> None:
    """Wait on the link (applying answers) until SPIN_NS before the deadline, then spin to it."""
    now_ns = server.now_ns
    wait = server.link.wait_readable
    while True:
        remaining = deadline_ns - now_ns()
        if remaining <= SPIN_NS:
            break
        if wait((remaining - SPIN_NS) / 1e9):
            _apply_answers(server)
    while now_ns() < deadline_ns:
        pass
