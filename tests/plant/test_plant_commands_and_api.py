"""The Plant's edge: commands clamped and counted, bad values refused, state access, integer time."""
from __future__ import annotations

import dataclasses
import math

import pytest

from hil_sim.plant import COMMAND_NAMES, STATE_NAMES, Plant, PlantSnapshot, PlantStateError
from plant_helpers import nps, run


def test_out_of_range_commands_are_clamped_and_counted_per_channel():
    plant = Plant(nps())
    lim = nps().rudder_max_rad
    plant.command(math.radians(30.0), math.radians(-25.0), 2000.0, bow_port_rad=0.1, bow_stbd_rad=-1.0)
    plant.command(math.radians(25.0), 0.0, 1000.0)
    plant.command(0.1, 0.1, -1600.0)
    assert plant.clamp_counts == {"rudder": 2, "stern_plane": 1, "bow_port": 0, "bow_stbd": 1, "propeller": 2}
    assert plant.commands["rudder_rad"] == 0.1
    plant.command(math.radians(30.0), 0.0, 0.0)
    assert plant.commands["rudder_rad"] == lim
    run(plant, 3.0)
    assert plant.snapshot().rudder_rad == pytest.approx(lim, rel=1e-9)
    assert plant.snapshot().rudder_rad <= lim


def test_clamp_counts_start_again_at_reset_and_cannot_be_changed_from_outside():
    plant = Plant(nps())
    plant.command(1.0, 0.0, 0.0)
    counts = plant.clamp_counts
    counts["rudder"] = 99
    assert plant.clamp_counts["rudder"] == 1
    plant.reset()
    assert sum(plant.clamp_counts.values()) == 0


@pytest.mark.parametrize("args, channel", [
    ((float("nan"), 0.0, 0.0), "rudder_rad"),
    ((0.0, float("inf"), 0.0), "stern_plane_rad"),
    ((0.0, 0.0, float("-inf")), "propeller_rpm"),
    ((0.0, 0.0, "fast"), "propeller_rpm"),
    ((0.0, 0.0, None), "propeller_rpm"),
    ((True, 0.0, 0.0), "rudder_rad"),
])
def test_non_finite_or_non_numeric_commands_are_refused_and_change_nothing(args, channel):
    plant = Plant(nps())
    plant.command(0.05, 0.02, 900.0)
    before = plant.commands
    with pytest.raises(ValueError, match=channel):
        plant.command(*args)
    with pytest.raises(ValueError, match="bow_port_rad"):
        plant.command(0.0, 0.0, 0.0, bow_port_rad=float("nan"))
    assert plant.commands == before
    assert sum(plant.clamp_counts.values()) == 0


def test_time_is_an_integer_count_of_microseconds():
    plant = Plant(nps())
    plant.reset(u_m_s=1.0)
    for _ in range(12345):
        plant.step()
    assert plant.step_index == 12345
    assert plant.t_us == 123_450_000 and isinstance(plant.t_us, int)
    assert plant.snapshot().t_us == 123_450_000
    assert Plant(nps(), dt_s=0.005).dt_us == 5000


def test_reset_starts_at_the_given_pose_and_speed_with_the_steady_rpm():
    plant = Plant(nps())
    plant.reset(north_m=0.0, east_m=30.0, depth_m=1.0, heading_rad=2 * math.pi + 0.25, u_m_s=1.5)
    s = plant.snapshot()
    assert (s.t_us, s.north_m, s.east_m, s.depth_m) == (0, 0.0, 30.0, 1.0)
    assert s.heading_rad == pytest.approx(0.25)
    assert s.u_m_s == 1.5 and s.v_m_s == 0.0 and s.r_rad_s == 0.0
    assert s.propeller_rpm == pytest.approx(nps().rpm_for_speed(1.5))
    assert plant.commands["propeller_rpm"] == s.propeller_rpm
    run(plant, 10.0)
    assert plant.snapshot().u_m_s == pytest.approx(1.5, abs=1e-4)       # it starts in equilibrium


def test_heading_in_the_snapshot_is_wrapped_to_minus_pi_exclusive_pi_inclusive():
    plant = Plant(nps())
    plant.reset(u_m_s=1.5)
    plant.command(math.radians(20.0), 0.0, plant.commands["propeller_rpm"])
    seen = []
    for _ in range(200):
        run(plant, 1.0)
        seen.append(plant.snapshot().heading_rad)
    assert all(-math.pi < h <= math.pi for h in seen)
    assert min(seen) < -3.0 and max(seen) > 3.0          # it went all the way round


def test_snapshot_is_frozen_and_carries_the_documented_fields():
    s = Plant(nps()).snapshot()
    assert isinstance(s, PlantSnapshot)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.north_m = 1.0
    names = [f.name for f in dataclasses.fields(PlantSnapshot)]
    assert names[:25] == ["t_us", "north_m", "east_m", "depth_m", "roll_rad", "pitch_rad", "heading_rad", "u_m_s",
                          "v_m_s", "w_m_s", "p_rad_s", "q_rad_s", "r_rad_s", "u_water_m_s", "v_water_m_s",
                          "w_water_m_s", "vn_m_s", "ve_m_s", "vd_m_s", "current_vn_m_s", "current_ve_m_s",
                          "current_vd_m_s", "rudder_rad", "stern_plane_rad", "propeller_rpm"]


def test_state_vector_round_trips_and_state_derivative_leaves_the_plant_alone():
    plant = Plant(nps())
    plant.reset(u_m_s=1.5, depth_m=3.0)
    plant.command(0.1, -0.05, 1100.0)
    run(plant, 5.0)
    x = plant.state_vector()
    assert len(x) == len(STATE_NAMES) == 17
    before = plant.snapshot()
    rates = plant.state_derivative(x, [0.1, -0.05, 0.0, 0.0, 1100.0])
    named = plant.state_derivative(x, dict(zip(COMMAND_NAMES, [0.1, -0.05, 0.0, 0.0, 1100.0])))
    assert rates == named and len(rates) == 17
    assert plant.snapshot() == before
    # the depth rate is the NED down velocity, the actuator rates are the lag
    assert rates[8] == pytest.approx(before.vd_m_s)
    assert rates[12] == pytest.approx((0.1 - x[12]) / 0.1)
    other = Plant(nps())
    other.set_state_vector(x)
    assert other.state_vector() == x


def test_one_step_equals_rk4_of_state_derivative():
    # the stepper's shortcuts (closed-form actuator stages, no position stages) change nothing
    plant = Plant(nps())
    plant.reset(u_m_s=1.4, roll_rad=0.1, pitch_rad=0.05, heading_rad=1.0)
    cmd = [math.radians(15.0), math.radians(-8.0), 0.02, -0.03, 1300.0]
    plant.command(cmd[0], cmd[1], cmd[4], bow_port_rad=cmd[2], bow_stbd_rad=cmd[3])
    run(plant, 0.3)
    x0 = plant.state_vector()
    h = plant.dt_s
    f = lambda x: plant.state_derivative(x, cmd)
    k1 = f(x0)
    k2 = f([a + h / 2 * b for a, b in zip(x0, k1)])
    k3 = f([a + h / 2 * b for a, b in zip(x0, k2)])
    k4 = f([a + h * b for a, b in zip(x0, k3)])
    expected = [a + h / 6 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(x0, k1, k2, k3, k4)]
    plant.step()
    assert plant.state_vector() == pytest.approx(expected, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("bad, word", [
    ([0.0] * 16, "17"),
    ([0.0] * 16 + [float("nan")], "propeller_rpm"),
    ([0.0] * 12 + [1.0] + [0.0] * 4, "rudder_rad"),
    ([0.0] * 10 + [math.radians(89.0)] + [0.0] * 6, "pitch_rad"),
])
def test_bad_state_vectors_are_refused_by_name(bad, word):
    with pytest.raises(ValueError, match=word):
        Plant(nps()).set_state_vector(bad)


@pytest.mark.parametrize("kwargs, word", [
    (dict(dt_s=0.0), "dt_s"), (dict(dt_s=float("nan")), "dt_s"), (dict(dt_s=0.0100005), "dt_s"),
    (dict(dt_s=0.2), "dt_s"), (dict(current="strong"), "current"),
])
def test_bad_plant_construction_is_refused(kwargs, word):
    with pytest.raises(ValueError, match=word):
        Plant(nps(), **kwargs)


def test_a_non_finite_state_stops_the_plant_with_a_named_error():
    plant = Plant(nps())
    plant.reset(u_m_s=1.0)
    x = plant.state_vector()
    x[0] = 1e200                       # finite but absurd: the quadratic terms overflow in the step
    plant.set_state_vector(x)
    with pytest.raises(PlantStateError, match="non-finite"):
        plant.step()
    assert plant.step_index == 0
