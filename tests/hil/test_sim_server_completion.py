"""The simulator's lockstep loop over an in-memory link, answered by a scripted autopilot in a thread:
the mission's completion reaches the simulator with the answer itself (docs/hil-interface.md §7, §8),
so a run stops at the completing boundary even when no COMPLETE heartbeat ever arrives."""
import threading

from autopilot.records import ActuatorCommand
from firmware_iface.codec import MavEndpoint
from firmware_iface.hil_messages import actuator_controls_from_command
from firmware_iface.links_memory import memory_pair
from hil_sim.scenario import load_scenario
from hil_sim.server import SimServer
from hil_sim.server_config import ServerConfig

FRAME_US = 500_000
COMPLETE_AT_US = 1_500_000


def scripted_autopilot(endpoint, done: threading.Event) -> None:
    """Answer every frame-boundary ODOMETRY; the answer at COMPLETE_AT_US and later carry the flag.
    Sends no heartbeat at all: the answer is the only way the simulator can learn of the completion."""
    while not done.is_set():
        endpoint.link.wait_readable(0.05)
        for msg in endpoint.poll():
            if msg.get_type() != "ODOMETRY" or msg.time_usec % FRAME_US:
                continue
            complete = msg.time_usec >= COMPLETE_AT_US
            endpoint.send(actuator_controls_from_command(
                ActuatorCommand(0.0, 0.0, 0.0 if complete else 600.0), msg.time_usec,
                armed=not complete, lockstep=True, mission_complete=complete))


def test_a_lockstep_run_stops_at_the_boundary_whose_answer_says_the_mission_is_complete():
    sim_link, ap_link = memory_pair("completion")
    server = SimServer(ServerConfig(load_scenario("paper"), lockstep=True, duration_s=30.0,
                                    stop_on_complete=True, session=3), MavEndpoint(sim_link, 1, 25))
    done = threading.Event()
    responder = threading.Thread(target=scripted_autopilot, args=(MavEndpoint(ap_link, 1, 1), done), daemon=True)
    responder.start()
    try:
        reason = server.run()
    finally:
        done.set()
        responder.join(5.0)
        sim_link.close()
        ap_link.close()
    assert reason == "mission_complete"
    assert server.snap.t_us == COMPLETE_AT_US
    assert server.counters.autopilot_heartbeats == 0 and server.autopilot_complete
