"""The HIL message mapping: encode -> wire -> decode within the stated quantisation, refusals
counted by reason, actuator normalisation, HEARTBEAT fields."""
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from autopilot.records import NEUTRAL_STOP, ActuatorCommand
from firmware_iface.codec import MavEndpoint
from firmware_iface.hil_contract import ActuatorScaling, Home
from firmware_iface.hil_messages import (
    ActuatorDecoder,
    AutopilotMode,
    autopilot_mode_of,
    custom_mode_of,
    StateDecoder,
    MISSION_COMPLETE_FLAG,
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
from firmware_iface.links_memory import memory_pair
from link_helpers import FakeSnapshot

DEG = math.pi / 180


def over_the_wire(*messages):
    """Encode to real MAVLink 2 bytes and parse them back."""
    a, b = memory_pair()
    sender, receiver = MavEndpoint(a, 1, 25), MavEndpoint(b, 1, 1)
    for message in messages:
        sender.send(message)
    received = receiver.poll()
    assert len(received) == len(messages)
    return received


# --- quantisation ---------------------------------------------------------------------------------
envelope = st.builds(
    FakeSnapshot,
    t_us=st.integers(0, 900_000_000),
    north_m=st.floats(-5000, 5000), east_m=st.floats(-5000, 5000), depth_m=st.floats(-1, 500),
    roll_rad=st.floats(-0.5, 0.5), pitch_rad=st.floats(-1.3, 1.3), heading_rad=st.floats(-math.pi, math.pi),
    u_water_m_s=st.floats(-3, 3), v_water_m_s=st.floats(-1, 1), w_water_m_s=st.floats(-1, 1),
    p_rad_s=st.floats(-1, 1), q_rad_s=st.floats(-1, 1), r_rad_s=st.floats(-1, 1),
    vn_m_s=st.floats(-4, 4), ve_m_s=st.floats(-4, 4), vd_m_s=st.floats(-1, 1),
)


@settings(max_examples=200, deadline=None)
@given(envelope, st.integers(0, 255))
def test_odometry_round_trip_is_float32_exact_within_the_mission_envelope(snap, session):
    (message,) = over_the_wire(odometry_from_snapshot(snap, session))
    sample, reason = decode_odometry(message)
    assert reason is None and sample.session == session and sample.nav.t_us == snap.t_us
    nav = sample.nav
    # float32: relative error <= 2^-24; within 5 km that is <= 0.3 mm of position.
    for got, want in ((nav.north_m, snap.north_m), (nav.east_m, snap.east_m), (nav.depth_m, snap.depth_m),
                      (nav.u_m_s, snap.u_water_m_s), (nav.v_m_s, snap.v_water_m_s), (nav.w_m_s, snap.w_water_m_s),
                      (nav.p_rad_s, snap.p_rad_s), (nav.q_rad_s, snap.q_rad_s), (nav.r_rad_s, snap.r_rad_s)):
        assert abs(got - want) <= abs(want) * 2.0 ** -24 + 1e-30
    assert abs(nav.north_m - snap.north_m) <= 0.0003
    # attitude through a float32 quaternion: better than 1e-6 rad for |pitch| <= 75 deg
    for got, want in ((nav.roll_rad, snap.roll_rad), (nav.pitch_rad, snap.pitch_rad),
                      (nav.heading_rad, snap.heading_rad)):
        assert abs(math.remainder(got - want, math.tau)) <= 1e-6


@settings(max_examples=200, deadline=None)
@given(envelope)
def test_hil_state_quaternion_round_trip_within_its_integer_resolution(snap):
    (message,) = over_the_wire(hil_state_quaternion_from_snapshot(snap))
    state, reason = decode_hil_state_quaternion(message)
    assert reason is None
    assert abs(state.north_m - snap.north_m) <= 0.0056     # 1e-7 deg latitude = 1.11 cm
    assert abs(state.east_m - snap.east_m) <= 0.0045       # 1e-7 deg longitude at 36.8 N = 0.89 cm
    assert abs(state.depth_m - snap.depth_m) <= 0.0005 + 1e-9
    for got, want in ((state.vn_m_s, snap.vn_m_s), (state.ve_m_s, snap.ve_m_s), (state.vd_m_s, snap.vd_m_s)):
        assert abs(got - want) <= 0.005 + 1e-9


def test_hil_state_quaternion_places_home_at_the_configured_coordinates():
    home = Home(lat_deg=36.80, lon_deg=-121.90, alt_m=0.0)
    message = hil_state_quaternion_from_snapshot(FakeSnapshot(north_m=0.0, east_m=0.0, depth_m=5.0), home)
    assert (message.lat, message.lon, message.alt) == (368_000_000, -1_219_000_000, -5000)
    one_km_north = hil_state_quaternion_from_snapshot(FakeSnapshot(north_m=1000.0, east_m=0.0), home)
    metres_per_degree = 1000.0 / ((one_km_north.lat - message.lat) * 1e-7)
    assert 110_900 < metres_per_degree < 111_100      # a degree of latitude is ~111 km


def test_hil_state_quaternion_reports_water_speed_and_gravity_only_acceleration():
    snap = FakeSnapshot(u_water_m_s=1.5, v_water_m_s=0.0, w_water_m_s=0.0, roll_rad=0.0, pitch_rad=0.0)
    message = hil_state_quaternion_from_snapshot(snap)
    assert message.true_airspeed == message.ind_airspeed == 150
    assert (message.xacc, message.yacc, message.zacc) == (0, 0, -1000)


def test_hil_state_quaternion_saturates_integers_instead_of_failing_to_pack():
    message = hil_state_quaternion_from_snapshot(FakeSnapshot(vn_m_s=1e6, ve_m_s=-1e6, vd_m_s=math.nan))
    assert (message.vx, message.vy, message.vz) == (32767, -32768, 0)
    over_the_wire(message)


# --- refusals --------------------------------------------------------------------------------------
NON_FINITE = [
    # snapshot attribute, reason
    ("north_m", "non_finite.x"),
    ("east_m", "non_finite.y"),
    ("depth_m", "non_finite.z"),
    ("roll_rad", "non_finite.q[0]"),
    ("heading_rad", "non_finite.q[0]"),
    ("u_water_m_s", "non_finite.vx"),
    ("v_water_m_s", "non_finite.vy"),
    ("w_water_m_s", "non_finite.vz"),
    ("p_rad_s", "non_finite.rollspeed"),
    ("q_rad_s", "non_finite.pitchspeed"),
    ("r_rad_s", "non_finite.yawspeed"),
]


@pytest.mark.parametrize("bad_value", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("attribute, reason", NON_FINITE)
def test_non_finite_state_field_is_refused_and_counted(attribute, reason, bad_value):
    decoder = StateDecoder()
    (message,) = over_the_wire(odometry_from_snapshot(FakeSnapshot().with_(**{attribute: bad_value}), 1))
    assert decoder.decode(message) is None
    assert decoder.counters.rejected == {reason: 1}
    assert decoder.counters.accepted == 0


OUT_OF_RANGE = [
    ("north_m", 2e5, "range.x"),
    ("east_m", -2e5, "range.y"),
    ("depth_m", 7000.0, "range.z"),
    ("depth_m", -50.0, "range.z"),
    ("u_water_m_s", 40.0, "range.vx"),
    ("w_water_m_s", -40.0, "range.vz"),
    ("r_rad_s", 10.0, "range.yawspeed"),
]


@pytest.mark.parametrize("attribute, value, reason", OUT_OF_RANGE)
def test_out_of_range_state_field_is_refused_and_counted(attribute, value, reason):
    decoder = StateDecoder()
    (message,) = over_the_wire(odometry_from_snapshot(FakeSnapshot().with_(**{attribute: value}), 1))
    assert decoder.decode(message) is None
    assert decoder.counters.rejected == {reason: 1}


def odometry(**changes):
    fields = dict(time_usec=0, frame_id=mavlink.MAV_FRAME_LOCAL_NED, child_frame_id=mavlink.MAV_FRAME_BODY_FRD,
                  x=0.0, y=0.0, z=1.0, q=[1.0, 0.0, 0.0, 0.0], vx=1.5, vy=0.0, vz=0.0, rollspeed=0.0,
                  pitchspeed=0.0, yawspeed=0.0, pose_covariance=[math.nan] + [0.0] * 20,
                  velocity_covariance=[math.nan] + [0.0] * 20, reset_counter=0, estimator_type=1, quality=100)
    fields.update(changes)
    return mavlink.MAVLink_odometry_message(**fields)


@pytest.mark.parametrize("changes, reason", [
    ({}, None),
    ({"frame_id": mavlink.MAV_FRAME_LOCAL_FRD}, "frame_id"),
    ({"child_frame_id": mavlink.MAV_FRAME_LOCAL_NED}, "child_frame_id"),
    ({"quality": -1}, "quality_failed"),
    ({"quality": 0}, None),                       # 0 = unknown quality: still usable
    ({"q": [2.0, 0.0, 0.0, 0.0]}, "quaternion_norm"),
    ({"q": [0.0, 0.0, 0.0, 0.0]}, "quaternion_norm"),
    ({"time_usec": 2 ** 60}, "range.time_usec"),
])
def test_odometry_header_fields_are_checked(changes, reason):
    (message,) = over_the_wire(odometry(**changes))
    sample, got_reason = decode_odometry(message)
    assert got_reason == reason
    assert (sample is None) == (reason is not None)


def test_decoders_refuse_the_wrong_message_and_malformed_objects_without_raising():
    beat = simulator_heartbeat(lockstep=False, running=True)
    assert decode_odometry(beat) == (None, "wrong_message")
    assert decode_actuator_controls(beat) == (None, "wrong_message")
    assert decode_hil_state_quaternion(beat) == (None, "wrong_message")
    assert decode_heartbeat(odometry()) == (None, "wrong_message")
    broken = odometry()
    broken.q = [1.0]
    assert decode_odometry(broken) == (None, "malformed")
    assert decode_odometry(object()) == (None, "wrong_message")


def test_session_and_time_stamp_travel_unchanged():
    (first, second) = over_the_wire(odometry_from_snapshot(FakeSnapshot(t_us=900_000_000), 200),
                                    odometry_from_snapshot(FakeSnapshot(t_us=0), 201))
    a, b = decode_odometry(first)[0], decode_odometry(second)[0]
    assert (a.session, a.nav.t_us, b.session, b.nav.t_us) == (200, 900_000_000, 201, 0)


@pytest.mark.parametrize("bad", [-1, 256, 1.5, True])
def test_encoder_refuses_a_bad_session(bad):
    with pytest.raises(ValueError, match="session"):
        odometry_from_snapshot(FakeSnapshot(), bad)


@pytest.mark.parametrize("bad", [-1, 1.5, 2 ** 60])
def test_encoder_refuses_a_bad_time_stamp(bad):
    with pytest.raises(ValueError, match="time stamp"):
        odometry_from_snapshot(FakeSnapshot(t_us=bad), 0)


# --- actuators -------------------------------------------------------------------------------------
SCALE = ActuatorScaling()

ACTUATOR_TABLE = [
    # command (rudder rad, stern rad, rpm)     -> controls[0..2]
    ((0.0, 0.0, 0.0),                          (0.0, 0.0, 0.0)),
    ((20 * DEG, -20 * DEG, 1500.0),            (1.0, -1.0, 1.0)),
    ((10 * DEG, 5 * DEG, 750.0),               (0.5, 0.25, 0.5)),
    ((35 * DEG, -90 * DEG, 3000.0),            (1.0, -1.0, 1.0)),     # clipped at full scale
    ((0.0, 0.0, -300.0),                       (0.0, 0.0, -0.2)),     # astern
]


@pytest.mark.parametrize("command, controls", ACTUATOR_TABLE)
def test_actuator_channels_are_normalised_by_the_link_limits(command, controls):
    message = actuator_controls_from_command(ActuatorCommand(*command), 500_000, armed=True, lockstep=True)
    (wire,) = over_the_wire(message)
    assert [round(c, 6) for c in wire.controls[:3]] == list(controls)
    assert wire.controls[3:] == [0.0] * 13
    assert wire.time_usec == 500_000
    assert wire.mode == mavlink.MAV_MODE_FLAG_HIL_ENABLED | mavlink.MAV_MODE_FLAG_SAFETY_ARMED
    assert wire.flags == mavlink.HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP
    sample, reason = decode_actuator_controls(wire)
    assert reason is None
    assert sample.command.rudder_rad == pytest.approx(controls[0] * SCALE.rudder_max_rad, rel=1e-6)
    assert sample.command.stern_plane_rad == pytest.approx(controls[1] * SCALE.stern_plane_max_rad, rel=1e-6)
    assert sample.command.propeller_rpm == pytest.approx(controls[2] * SCALE.propeller_max_rpm, rel=1e-6)


def test_disarmed_actuators_are_applied_as_planes_neutral_propeller_stopped():
    message = actuator_controls_from_command(ActuatorCommand(0.1, 0.1, 1000.0), 0, armed=False, lockstep=False)
    (wire,) = over_the_wire(message)
    sample, _ = decode_actuator_controls(wire)
    assert not sample.armed and not sample.lockstep
    assert sample.command.propeller_rpm > 0
    assert sample.applied == NEUTRAL_STOP


def test_the_mission_complete_flag_travels_with_the_answer_beside_the_lockstep_flag():
    message = actuator_controls_from_command(ActuatorCommand(0.0, 0.0, 0.0), 1_000_000, armed=False,
                                             lockstep=True, mission_complete=True)
    (wire,) = over_the_wire(message)
    assert wire.flags == mavlink.HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP | MISSION_COMPLETE_FLAG == 3
    sample, _ = decode_actuator_controls(wire)
    assert sample.mission_complete and sample.lockstep
    (plain,) = over_the_wire(actuator_controls_from_command(ActuatorCommand(0.0, 0.0, 0.0), 0, armed=True,
                                                            lockstep=False))
    assert plain.flags == 0 and not decode_actuator_controls(plain)[0].mission_complete


def test_custom_scaling_is_a_link_parameter():
    scaling = ActuatorScaling(rudder_max_rad=30 * DEG, stern_plane_max_rad=25 * DEG, propeller_max_rpm=2000.0)
    message = actuator_controls_from_command(ActuatorCommand(15 * DEG, 25 * DEG, 500.0), 0, armed=True,
                                             lockstep=False, scaling=scaling)
    assert [round(c, 6) for c in message.controls[:3]] == [0.5, 1.0, 0.25]


@pytest.mark.parametrize("field", ["rudder_rad", "stern_plane_rad", "propeller_rpm"])
def test_non_finite_command_is_refused_by_the_encoder_naming_the_field(field):
    values = {"rudder_rad": 0.0, "stern_plane_rad": 0.0, "propeller_rpm": 0.0, field: math.nan}
    with pytest.raises(ValueError, match=field):
        actuator_controls_from_command(ActuatorCommand(**values), 0, armed=True, lockstep=True)


def hostile_actuators(controls=(0.0, 0.0, 0.0), mode=mavlink.MAV_MODE_FLAG_HIL_ENABLED):
    return mavlink.MAVLink_hil_actuator_controls_message(0, list(controls) + [0.0] * 13, mode, 0)


@pytest.mark.parametrize("message, reason", [
    (hostile_actuators((math.nan, 0.0, 0.0)), "non_finite.controls[0]"),
    (hostile_actuators((0.0, math.inf, 0.0)), "non_finite.controls[1]"),
    (hostile_actuators((0.0, 0.0, 1.5)), "range.controls[2]"),
    (hostile_actuators((-1.01, 0.0, 0.0)), "range.controls[0]"),
    (hostile_actuators(mode=mavlink.MAV_MODE_FLAG_SAFETY_ARMED), "mode_not_hil"),
])
def test_hostile_actuator_message_is_refused_and_counted(message, reason):
    decoder = ActuatorDecoder()
    (wire,) = over_the_wire(message)
    assert decoder.decode(wire) is None
    assert decoder.counters.rejected == {reason: 1}


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan])
def test_actuator_scaling_refuses_non_positive_limits(bad):
    with pytest.raises(ValueError, match="rudder_max_rad"):
        ActuatorScaling(rudder_max_rad=bad)


# --- heartbeats ------------------------------------------------------------------------------------
@pytest.mark.parametrize("mode, armed, status, extra_flags", [
    (AutopilotMode.STANDBY, False, mavlink.MAV_STATE_STANDBY, 0),
    (AutopilotMode.MISSION, True, mavlink.MAV_STATE_ACTIVE,
     mavlink.MAV_MODE_FLAG_SAFETY_ARMED | mavlink.MAV_MODE_FLAG_AUTO_ENABLED | mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED),
    (AutopilotMode.FAILSAFE, True, mavlink.MAV_STATE_CRITICAL, mavlink.MAV_MODE_FLAG_SAFETY_ARMED),
    (AutopilotMode.COMPLETE, False, mavlink.MAV_STATE_STANDBY, 0),
])
def test_autopilot_heartbeat_is_a_hil_submarine(mode, armed, status, extra_flags):
    (wire,) = over_the_wire(autopilot_heartbeat(mode, armed=armed))
    assert (wire.type, wire.autopilot) == (mavlink.MAV_TYPE_SUBMARINE, mavlink.MAV_AUTOPILOT_GENERIC)
    assert wire.base_mode == (mavlink.MAV_MODE_FLAG_HIL_ENABLED | mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
                              | extra_flags)
    assert (wire.custom_mode, wire.system_status, wire.mavlink_version) == (custom_mode_of(mode), status, 3)
    beat, _ = decode_heartbeat(wire)
    assert (beat.role, beat.armed, autopilot_mode_of(beat.custom_mode)) == ("autopilot", armed, int(mode))


def test_simulator_heartbeat_is_not_mistaken_for_a_vehicle():
    (wire,) = over_the_wire(simulator_heartbeat(lockstep=True, running=True))
    assert (wire.type, wire.autopilot) == (mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_AUTOPILOT_INVALID)
    assert wire.get_srcComponent() == 25
    assert wire.base_mode == mavlink.MAV_MODE_FLAG_HIL_ENABLED
    assert (wire.custom_mode, wire.system_status) == (1, mavlink.MAV_STATE_ACTIVE)
    assert decode_heartbeat(wire)[0].role == "simulator"
    idle = simulator_heartbeat(lockstep=False, running=False)
    assert (idle.custom_mode, idle.system_status) == (0, mavlink.MAV_STATE_STANDBY)


def test_the_real_plant_snapshot_maps_to_navinput_with_water_relative_velocity():
    plant_module = pytest.importorskip("hil_sim.plant")
    vehicle_module = pytest.importorskip("hil_sim.vehicle")
    current_module = pytest.importorskip("hil_sim.current")
    current = current_module.OceanCurrent.from_knots_degrees(1.5, 20.0)
    plant = plant_module.Plant(vehicle_module.load_vehicle("nps_auv"), current)
    plant.reset(north_m=0.0, east_m=30.0, depth_m=1.0, heading_rad=0.0, u_m_s=1.5)
    for _ in range(50):
        plant.step()
    snap = plant.snapshot()
    (message,) = over_the_wire(odometry_from_snapshot(snap, 9))
    nav = decode_odometry(message)[0].nav
    assert nav.t_us == snap.t_us == 500_000
    assert nav.u_m_s == pytest.approx(snap.u_water_m_s, rel=1e-6)
    assert abs(nav.u_m_s - snap.u_m_s) > 0.1           # in a current, water and ground differ
    assert nav.east_m == pytest.approx(snap.east_m, rel=1e-6)
    assert math.remainder(nav.heading_rad - snap.heading_rad, math.tau) == pytest.approx(0.0, abs=1e-6)
