"""Sign conventions of the actuators, and the integrator's order."""
from __future__ import annotations

import math

import pytest

from hil_sim.current import OceanCurrent
from hil_sim.plant import Plant
from hil_sim.plant_rk4 import actuator_stage_factors
from plant_helpers import nps, run


@pytest.mark.parametrize("rudder_deg, turn", [(10.0, "port"), (-10.0, "starboard")])
def test_positive_rudder_turns_to_port_negative_to_starboard(rudder_deg, turn):
    plant = Plant(nps())
    plant.reset(u_m_s=1.5, depth_m=10.0)
    plant.command(math.radians(rudder_deg), 0.0, plant.commands["propeller_rpm"])
    run(plant, 20.0)
    s = plant.snapshot()
    if turn == "port":
        assert s.r_rad_s < -0.01 and s.heading_rad < -0.2 and s.east_m < 0.0
    else:
        assert s.r_rad_s > 0.01 and s.heading_rad > 0.2 and s.east_m > 0.0


@pytest.mark.parametrize("stern_deg, pitch", [(5.0, "nose down"), (-5.0, "nose up")])
def test_positive_stern_plane_pitches_nose_down_and_dives(stern_deg, pitch):
    plant = Plant(nps())
    plant.reset(u_m_s=1.5, depth_m=20.0)
    plant.command(0.0, math.radians(stern_deg), plant.commands["propeller_rpm"])
    run(plant, 10.0)
    s = plant.snapshot()
    if pitch == "nose down":
        assert s.pitch_rad < -math.radians(2.0) and s.depth_m > 20.2
    else:
        assert s.pitch_rad > math.radians(2.0) and s.depth_m < 19.8


def test_the_first_instant_of_a_rudder_command_gives_a_port_yaw_acceleration():
    plant = Plant(nps())
    plant.reset(u_m_s=1.5)
    x = plant.state_vector()
    x[12] = math.radians(10.0)            # rudder already at +10 deg
    assert plant.state_derivative(x, [x[12], 0, 0, 0, x[16]])[5] < 0.0
    x[12], x[13] = 0.0, math.radians(10.0)
    assert plant.state_derivative(x, [0, x[13], 0, 0, x[16]])[4] < 0.0     # stern plane: nose-down q_dot


def _end_position(dt_s: float):
    plant = Plant(nps(), current=OceanCurrent.from_knots_degrees(1.5, 20.0), dt_s=dt_s)
    plant.reset(u_m_s=1.5, depth_m=5.0)
    plant.command(math.radians(20.0), math.radians(10.0), 1500.0)
    run(plant, 60.0)
    s = plant.snapshot()
    return (s.north_m, s.east_m, s.depth_m)


def test_halving_dt_moves_a_60_s_manoeuvre_end_position_by_well_under_a_millimetre():
    coarse, fine, finer = _end_position(0.02), _end_position(0.01), _end_position(0.005)
    assert math.dist(fine, finer) < 1e-5          # metres: a hundredth of a millimetre
    # and the convergence is fourth order (error ratio 2^4 = 16 per halving)
    ratio = math.dist(coarse, fine) / math.dist(fine, finer)
    assert 10.0 < ratio < 25.0


def test_actuator_stage_factors_are_rk4_applied_to_the_lag():
    dt, tau = 0.01, 0.1
    a2, a3, a4, beta = actuator_stage_factors(dt, tau)
    # RK4 of x' = (1 - x)/tau from x = 0, stage by stage
    k1 = 1.0 / tau
    k2 = (1.0 - dt / 2 * k1) / tau
    k3 = (1.0 - dt / 2 * k2) / tau
    k4 = (1.0 - dt * k3) / tau
    assert (a2, a3, a4) == pytest.approx((dt / 2 * k1, dt / 2 * k2, dt * k3), rel=1e-15)
    assert beta == pytest.approx(dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), rel=1e-15)
    assert beta == pytest.approx(1.0 - math.exp(-dt / tau), rel=1e-6)      # and close to the exact lag


def test_actuators_follow_a_first_order_lag_of_a_tenth_of_a_second():
    plant = Plant(nps())
    plant.reset(u_m_s=1.5)
    rpm = plant.commands["propeller_rpm"]
    plant.command(math.radians(20.0), math.radians(-20.0), rpm)
    run(plant, 0.1)
    s = plant.snapshot()
    assert s.rudder_rad == pytest.approx(math.radians(20.0) * (1 - math.exp(-1.0)), rel=1e-6)
    assert s.stern_plane_rad == pytest.approx(-math.radians(20.0) * (1 - math.exp(-1.0)), rel=1e-6)
    run(plant, 2.0)
    assert plant.snapshot().rudder_rad == pytest.approx(math.radians(20.0), rel=1e-8)
    assert abs(plant.snapshot().rudder_rad) <= nps().rudder_max_rad
