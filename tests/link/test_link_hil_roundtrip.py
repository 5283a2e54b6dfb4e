"""Every HIL message, both directions, over every real transport: what arrives decodes to what was
sent, within the wire's stated quantisation (docs/hil-interface.md, "Quantisation")."""
import math

import pytest

from autopilot.records import ActuatorCommand
from firmware_iface.hil_messages import (
    AutopilotMode,
    autopilot_mode_of,
    actuator_controls_from_command,
    autopilot_heartbeat,
    decode_actuator_controls,
    decode_heartbeat,
    decode_hil_state_quaternion,
    decode_odometry,
    hil_state_quaternion_from_snapshot,
    odometry_from_snapshot,
    simulator_heartbeat,
)
from firmware_iface.links import open_link
from firmware_iface.codec import MavEndpoint
from link_helpers import FakeSnapshot, collect, hil_link_pair

FLOAT32_REL = 2.0 ** -24          # half an ulp, relative
ANGLE_TOL_RAD = 1e-6              # float32 quaternion -> Euler, away from pitch +-90 deg
LATLON_TOL_M = 0.0056             # half of 1e-7 deg of latitude (1.11 cm) plus float slack
ALT_TOL_M = 0.0005                # half a millimetre
SPEED_TOL_M_S = 0.005             # half a cm/s


def close32(a, b):
    return abs(a - b) <= abs(b) * FLOAT32_REL * 2 + 1e-12


def angle_close(a, b):
    return abs(math.remainder(a - b, math.tau)) <= ANGLE_TOL_RAD


def check_state(sample, snap, session):
    nav = sample.nav
    assert sample.session == session
    assert nav.t_us == snap.t_us
    for got, want in ((nav.north_m, snap.north_m), (nav.east_m, snap.east_m), (nav.depth_m, snap.depth_m),
                      (nav.u_m_s, snap.u_water_m_s), (nav.v_m_s, snap.v_water_m_s), (nav.w_m_s, snap.w_water_m_s),
                      (nav.p_rad_s, snap.p_rad_s), (nav.q_rad_s, snap.q_rad_s), (nav.r_rad_s, snap.r_rad_s)):
        assert close32(got, want), (got, want)
    for got, want in ((nav.roll_rad, snap.roll_rad), (nav.pitch_rad, snap.pitch_rad),
                      (nav.heading_rad, snap.heading_rad)):
        assert angle_close(got, want), (got, want)


def check_global(state, snap):
    assert state.t_us == snap.t_us
    assert abs(state.north_m - snap.north_m) <= LATLON_TOL_M
    assert abs(state.east_m - snap.east_m) <= LATLON_TOL_M
    assert abs(state.depth_m - snap.depth_m) <= ALT_TOL_M
    for got, want in ((state.vn_m_s, snap.vn_m_s), (state.ve_m_s, snap.ve_m_s), (state.vd_m_s, snap.vd_m_s)):
        assert abs(got - want) <= SPEED_TOL_M_S + 1e-9
    water = math.sqrt(snap.u_water_m_s ** 2 + snap.v_water_m_s ** 2 + snap.w_water_m_s ** 2)
    assert abs(state.water_speed_m_s - water) <= SPEED_TOL_M_S + 1e-9
    assert angle_close(state.heading_rad, snap.heading_rad)


@pytest.mark.parametrize("kind", ["udp", "tcp", "pty", "mem"])
def test_every_hil_message_survives_a_round_trip(kind):
    snap = FakeSnapshot(t_us=3_000_000, heading_rad=-2.9, north_m=612.34, east_m=298.76, depth_m=40.01)
    command = ActuatorCommand(rudder_rad=-0.2, stern_plane_rad=0.1, propeller_rpm=1234.5)
    with hil_link_pair(kind) as (sim, autopilot):
        # The simulator is the udpout / tcp client: it speaks first, then the bound side replies.
        sim.send(simulator_heartbeat(lockstep=True, running=True))
        sim.send(odometry_from_snapshot(snap, session=42))
        sim.send(hil_state_quaternion_from_snapshot(snap))
        received = collect(autopilot, 3)
        assert [m.get_type() for m in received] == ["HEARTBEAT", "ODOMETRY", "HIL_STATE_QUATERNION"]
        beat, _ = decode_heartbeat(received[0])
        assert beat.role == "simulator" and beat.hil
        sample, reason = decode_odometry(received[1])
        assert reason is None
        check_state(sample, snap, session=42)
        global_state, reason = decode_hil_state_quaternion(received[2])
        assert reason is None
        check_global(global_state, snap)

        autopilot.send(actuator_controls_from_command(command, sample.nav.t_us, armed=True, lockstep=True))
        autopilot.send(autopilot_heartbeat(AutopilotMode.MISSION, armed=True))
        answers = collect(sim, 2)
        assert [m.get_type() for m in answers] == ["HIL_ACTUATOR_CONTROLS", "HEARTBEAT"]
        actuators, reason = decode_actuator_controls(answers[0])
        assert reason is None
        assert actuators.t_us == snap.t_us and actuators.armed and actuators.lockstep
        assert close32(actuators.command.rudder_rad, command.rudder_rad)
        assert close32(actuators.command.stern_plane_rad, command.stern_plane_rad)
        assert close32(actuators.command.propeller_rpm, command.propeller_rpm)
        beat, _ = decode_heartbeat(answers[1])
        assert beat.role == "autopilot" and beat.armed and autopilot_mode_of(beat.custom_mode) == AutopilotMode.MISSION

        for endpoint in (sim, autopilot):
            stats = endpoint.stats()
            assert stats["bad_crc"] == stats["bad_frames"] == stats["bytes_discarded"] == 0
            assert stats["seq_lost"] == 0


def test_pyserial_loop_url_returns_what_was_sent():
    with open_link("loop://") as link:
        endpoint = MavEndpoint(link, 1, 1)
        snap = FakeSnapshot()
        endpoint.send(odometry_from_snapshot(snap, session=1))
        endpoint.send(actuator_controls_from_command(ActuatorCommand(0.1, 0.0, 500.0), snap.t_us,
                                                     armed=True, lockstep=False))
        messages = collect(endpoint, 2)
        assert [m.get_type() for m in messages] == ["ODOMETRY", "HIL_ACTUATOR_CONTROLS"]
        check_state(decode_odometry(messages[0])[0], snap, session=1)
        assert not decode_actuator_controls(messages[1])[0].lockstep
