"""Propeller: thrust equals drag at u = 0.012 n; from rest at full rpm it accelerates smoothly."""
from __future__ import annotations

import math

import pytest

from hil_sim.plant import Plant
from plant_helpers import nps, run

RPM_TO_RAD_S = 2.0 * math.pi / 60.0


@pytest.mark.slow
@pytest.mark.parametrize("rpm, start_m_s, seconds", [
    (1500.0, 1.5, 250.0),
    (1000.0, 1.0, 300.0),
    (600.0, 0.5, 400.0),
])
def test_steady_speed_is_where_thrust_equals_drag(rpm, start_m_s, seconds):
    plant = Plant(nps())
    plant.reset(u_m_s=start_m_s)
    plant.command(0.0, 0.0, rpm)
    run(plant, seconds)
    expected = 0.012 * rpm * RPM_TO_RAD_S
    assert plant.snapshot().u_water_m_s == pytest.approx(expected, rel=0.01)
    # and it is a real equilibrium, not a passing value: the residual acceleration is tiny
    assert abs(plant.state_derivative(plant.state_vector(), [0, 0, 0, 0, rpm])[0]) < 1e-4


@pytest.mark.slow
def test_full_rpm_steady_speed_is_1_885_m_s():
    plant = Plant(nps())
    plant.reset(u_m_s=1.8)
    plant.command(0.0, 0.0, 1500.0)
    run(plant, 300.0)
    assert plant.snapshot().u_m_s == pytest.approx(1.885, rel=0.01)
    assert plant.snapshot().u_m_s == pytest.approx(0.012 * 1500 * RPM_TO_RAD_S, rel=1e-5)


@pytest.mark.slow
def test_from_rest_at_full_rpm_it_accelerates_smoothly_to_the_steady_speed():
    plant = Plant(nps())
    plant.reset(u_m_s=0.0, rpm=0.0)
    plant.command(0.0, 0.0, 1500.0)
    snaps = run(plant, 300.0, every_s=0.1)
    speeds = [s.u_m_s for s in snaps]
    assert all(math.isfinite(u) for u in speeds)
    assert all(b >= a for a, b in zip(speeds, speeds[1:])), "surge speed must never decrease"
    # no kick: the first second only gains what bollard thrust can give (a = F / m_11 ~ 0.033 m/s^2)
    assert speeds[9] < 0.05
    assert speeds[-1] == pytest.approx(0.012 * 1500 * RPM_TO_RAD_S, rel=2e-3)
    # the rest of the state stays quiet: no pitch or depth excursion from the start-up
    assert max(abs(s.pitch_rad) for s in snaps) < math.radians(0.5)
    assert max(abs(s.depth_m) for s in snaps) < 1.0


@pytest.mark.slow
def test_stopping_the_propeller_lets_the_vehicle_coast_down_without_reversing():
    plant = Plant(nps())
    plant.reset(u_m_s=1.5)
    plant.command(0.0, 0.0, 0.0)
    snaps = run(plant, 300.0, every_s=1.0)
    speeds = [s.u_m_s for s in snaps]
    assert all(b <= a for a, b in zip(speeds, speeds[1:]))
    assert 0.0 < speeds[-1] < 0.5


def test_reverse_rpm_from_rest_backs_the_vehicle_without_blowing_up():
    plant = Plant(nps())
    plant.reset(u_m_s=0.0, rpm=0.0)
    plant.command(0.0, 0.0, -800.0)
    snaps = run(plant, 120.0, every_s=1.0)
    assert all(math.isfinite(v) for v in plant.state_vector())
    assert snaps[-1].u_m_s < -0.1
