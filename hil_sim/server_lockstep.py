"""The simulator's lockstep loop: the handshake of docs/hil-interface.md §10.2.

At each frame boundary t_k = k * 500 ms the state sample stamped t_k is sent (sensor mode: every sensor
message of the window (t_{k-1}, t_k], then the boundary marker stamped t_k; a re-send repeats the marker only),
and the plant does not
step past t_k until a valid HIL_ACTUATOR_CONTROLS with time_usec == t_k has arrived. Silence for
LOCKSTEP_RESEND (wall clock) re-sends the same sample (same stamp, same values: the sensor noise is drawn
once per boundary); answers with another stamp are late answers to earlier samples (counted, ignored);
no answer within LOCKSTEP_TIMEOUT of the first send raises LockstepTimeout with the contract's message.
The answer is applied at t_k and held for the 50 plant steps to t_{k+1}. The loop never blocks longer
than the next re-send, heartbeat or stop check.
"""
from __future__ import annotations

from hil_sim.server_config import STEPS_PER_FRAME, LockstepTimeout

STOP_CHECK_NS = 200_000_000


def run_lockstep(server) -> str:
    """Step the plant in lockstep with the autopilot; returns the stop reason (see SimServer.run)."""
    cfg = server.config
    step = 0
    while True:
        if step >= server.max_steps:
            return "duration"
        if step % STEPS_PER_FRAME == 0:
            if server.mute_due(server.snap.t_us):
                if not _stay_silent(server, int(cfg.mute_for_s * 1e9)):
                    return "stop_requested"
            answer = exchange(server, server.snap)
            if answer is None:
                return "stop_requested"
            server.apply(answer)
            if cfg.stop_on_complete and server.autopilot_complete:
                return "mission_complete"
        server.step()
        step += 1


def exchange(server, snap):
    """Send the sample of `snap` and wait for its answer; the ActuatorSample, or None if asked to stop."""
    cfg = server.config
    t_k = snap.t_us
    msgs = server.state_messages(snap)
    now_ns = server.now_ns
    resend_ns = cfg.resend_us * 1000
    timeout_ns = cfg.lockstep_timeout_us * 1000
    first = now_ns()
    server.send(msgs)
    next_resend = first + resend_ns
    deadline = first + timeout_ns
    resends = 0
    wait = server.link.wait_readable
    perf = server.perf_ns
    while True:
        p0 = perf()
        now = now_ns()
        wait(max(0, min(next_resend, deadline, now + STOP_CHECK_NS) - now) / 1e9)
        server.busy_ns["wait"] += perf() - p0
        matched = None
        for sample in server.poll():
            if sample.t_us == t_k and matched is None:
                matched = sample
            else:
                server.counters.stale_answers += 1
        now = now_ns()
        if matched is not None:
            server.round_trip_ns.append(now - first)
            server.counters.frames_exchanged += 1
            server.heartbeat_if_due(now)
            return matched
        server.heartbeat_if_due(now)
        if server.stop():
            return None
        if now >= deadline:
            raise LockstepTimeout(
                f"autopilot silent in lockstep: no answer to t_k = {t_k} µs after "
                f"{cfg.lockstep_timeout_us / 1e6:g} s, {resends} re-sends")
        if now >= next_resend:
            server.send(server.resend_messages(msgs))
            resends += 1
            server.counters.resends += 1
            next_resend += resend_ns
            if next_resend <= now:
                next_resend = now + resend_ns


def _stay_silent(server, silent_ns: int) -> bool:
    """The mute test option in lockstep: send nothing for `silent_ns` of wall time at this boundary,
    still reading the link; False if asked to stop meanwhile."""
    server.set_muted(True)
    end = server.now_ns() + silent_ns
    while True:
        now = server.now_ns()
        if now >= end:
            break
        if server.stop():
            return False
        server.link.wait_readable(min(end - now, STOP_CHECK_NS) / 1e9)
        for _ in server.poll():
            server.counters.stale_answers += 1
    server.set_muted(False)
    return True
