"""Ocean current: drift with zero thrust, the kinematics of a current seen from a rotating body, the model."""
from __future__ import annotations

import math

import pytest

from hil_sim.current import KNOT_M_S, CurrentVariation, OceanCurrent
from hil_sim.plant import Plant
from plant_helpers import nps, run


def _water_speed(s):
    return math.sqrt(s.u_water_m_s**2 + s.v_water_m_s**2 + s.w_water_m_s**2)


@pytest.mark.slow
def test_head_current_with_zero_thrust_decays_as_quadratic_drag_says():
    # Current from dead ahead, vehicle at rest over ground: u_r(t) = u0 / (1 + k u0 t), k = r2 Cd0 / m11_eff.
    veh = nps()
    cur = OceanCurrent(speed_m_s=0.7717, toward_rad=math.pi)
    plant = Plant(veh, current=cur)
    plant.reset(u_m_s=0.0, rpm=0.0, water_relative=False)
    snaps = run(plant, 300.0, every_s=10.0)
    k = veh.scale(2) * veh.prop_cd0 * float(veh.mass_matrix_inv[0, 0])
    for s in snaps:
        t = s.t_us * 1e-6
        assert s.u_water_m_s == pytest.approx(0.7717 / (1.0 + k * 0.7717 * t), rel=0.01)
    last = snaps[-1]
    # the ground velocity tends to the current: what is left is exactly the decaying water speed
    assert last.vn_m_s - last.current_vn_m_s == pytest.approx(last.u_water_m_s, abs=1e-6)
    assert last.u_water_m_s < 0.35 * 0.7717


@pytest.mark.slow
def test_oblique_current_with_zero_thrust_the_vehicle_comes_to_drift_with_the_water():
    cur = OceanCurrent.from_knots_degrees(1.5, 20.0)
    plant = Plant(nps(), current=cur)
    plant.reset(u_m_s=0.0, rpm=0.0, water_relative=False)
    snaps = run(plant, 600.0, every_s=5.0)
    speeds = [_water_speed(s) for s in snaps]
    assert all(b <= a + 1e-9 for a, b in zip(speeds, speeds[1:])), "water-relative speed must only decay"
    assert speeds[-1] < 0.25 * cur.speed_m_s
    assert abs(snaps[-1].v_water_m_s) < 1e-3 and abs(snaps[-1].w_water_m_s) < 1e-3
    ground_error = math.hypot(snaps[-1].vn_m_s - snaps[-1].current_vn_m_s, snaps[-1].ve_m_s - snaps[-1].current_ve_m_s)
    assert ground_error == pytest.approx(speeds[-1], abs=1e-3)
    assert ground_error < 0.25 * cur.speed_m_s


def test_a_uniform_current_only_carries_the_water_relative_motion_along():
    # Galilean invariance: in a uniform constant current the motion relative to the water (velocities,
    # rates, attitude) is the same as in still water, whatever the body does; position is shifted by c t.
    # This needs the nu_c x omega term right while the body turns, rolls and pitches.
    cur = OceanCurrent(speed_m_s=0.6, toward_rad=math.radians(60.0), vertical_m_s=0.05)
    still, moving = Plant(nps()), Plant(nps(), current=cur)
    for plant in (still, moving):
        plant.reset(north_m=1.0, east_m=2.0, depth_m=10.0, heading_rad=0.3, u_m_s=1.2)
        plant.command(math.radians(15.0), math.radians(5.0), 1000.0)
    run(still, 60.0)
    run(moving, 60.0)
    a, b = still.snapshot(), moving.snapshot()
    for name in ("u_water_m_s", "v_water_m_s", "w_water_m_s", "p_rad_s", "q_rad_s", "r_rad_s",
                 "roll_rad", "pitch_rad", "heading_rad"):
        assert getattr(b, name) == pytest.approx(getattr(a, name), abs=1e-9), name
    cn, ce, cd = cur.velocity_ned(0)
    assert b.north_m - a.north_m == pytest.approx(cn * 60.0, abs=1e-6)
    assert b.east_m - a.east_m == pytest.approx(ce * 60.0, abs=1e-6)
    assert b.depth_m - a.depth_m == pytest.approx(cd * 60.0, abs=1e-6)
    assert abs(a.heading_rad - 0.3) > 0.5                      # it really turned


def test_steady_speed_through_the_water_does_not_depend_on_the_current():
    for toward_deg in (0.0, 90.0, 180.0):
        plant = Plant(nps(), current=OceanCurrent.from_knots_degrees(1.5, toward_deg))
        plant.reset(u_m_s=1.5)
        run(plant, 60.0)
        assert plant.snapshot().u_water_m_s == pytest.approx(1.5, abs=2e-3), toward_deg


def test_current_units_and_directions():
    cur = OceanCurrent.from_knots_degrees(1.5, 20.0)
    assert cur.speed_m_s == pytest.approx(0.7717, abs=1e-4)
    vn, ve, vd = cur.velocity_ned(0)
    assert math.degrees(math.atan2(ve, vn)) == pytest.approx(20.0)
    assert math.hypot(vn, ve) == pytest.approx(1.5 * KNOT_M_S)
    assert OceanCurrent.none().velocity_ned(123) == (0.0, 0.0, 0.0)
    assert OceanCurrent(1.0, math.pi / 2, vertical_m_s=0.1).velocity_ned(7) == pytest.approx((0.0, 1.0, 0.1))


def _varying(seed=7):
    return OceanCurrent(0.7717, math.radians(20.0),
                        variation=CurrentVariation(speed_sigma_m_s=0.1, direction_sigma_rad=0.2,
                                                   time_constant_s=120.0, seed=seed))


def test_varying_current_is_deterministic_per_step_index_whatever_the_query_order():
    a, b = _varying(), _varying()
    forward = [a.velocity_ned(k) for k in range(0, 50_000, 137)]
    backward = [b.velocity_ned(k) for k in reversed(range(0, 50_000, 137))][::-1]
    assert forward == backward
    assert _varying(seed=8).velocity_ned(30_000) != a.velocity_ned(30_000)
    assert a.velocity_ned(0) == pytest.approx(OceanCurrent(0.7717, math.radians(20.0)).velocity_ned(0))


def test_varying_current_wanders_slowly_and_continuously_around_the_mean():
    cur = _varying()
    samples = [cur.velocity_ned(k) for k in range(0, 600_000, 100)]      # 6000 s, every second
    speeds = [math.hypot(vn, ve) for vn, ve, _ in samples]
    # continuous at the step scale: one 0.01 s step moves the current by well under a mm/s
    per_step = [math.dist(cur.velocity_ned(k), cur.velocity_ned(k + 1)) for k in range(0, 20_000)]
    assert max(per_step) < 1e-3
    assert 0.5 < sum(speeds) / len(speeds) < 1.05             # centred near 0.77
    assert max(speeds) - min(speeds) > 0.05                   # it really varies
    assert all(s >= 0.0 for s in speeds)


def test_plant_follows_a_varying_current():
    cur = OceanCurrent(0.7717, math.radians(20.0), dt_s=0.01,
                       variation=CurrentVariation(0.2, 0.5, 30.0, seed=3))
    plant = Plant(nps(), current=cur)
    plant.reset(u_m_s=1.5)
    run(plant, 120.0)
    s = plant.snapshot()
    assert (s.current_vn_m_s, s.current_ve_m_s, s.current_vd_m_s) == cur.velocity_ned(plant.step_index)
    assert s.u_water_m_s == pytest.approx(1.5, abs=0.02)       # the speed through the water holds


@pytest.mark.parametrize("kwargs, word", [
    (dict(speed_m_s=-1.0, toward_rad=0.0), "speed_m_s"),
    (dict(speed_m_s=float("nan"), toward_rad=0.0), "speed_m_s"),
    (dict(speed_m_s=1.0, toward_rad=float("inf")), "toward_rad"),
    (dict(speed_m_s=1.0, toward_rad=0.0, vertical_m_s="x"), "vertical_m_s"),
    (dict(speed_m_s=1.0, toward_rad=0.0, dt_s=0.0), "dt_s"),
    (dict(speed_m_s=1.0, toward_rad=0.0, variation=CurrentVariation(0.1, 0.1, 10.0, 1, knot_interval_s=0.015)),
     "knot_interval_s"),
])
def test_bad_current_parameters_are_refused_by_name(kwargs, word):
    with pytest.raises(ValueError, match=word):
        OceanCurrent(**kwargs)


def test_bad_variation_and_step_index_are_refused():
    with pytest.raises(ValueError, match="time_constant_s"):
        CurrentVariation(0.1, 0.1, 0.0, 1)
    with pytest.raises(ValueError, match="seed"):
        CurrentVariation(0.1, 0.1, 10.0, 1.5)
    with pytest.raises(ValueError, match="step_index"):
        OceanCurrent.none().velocity_ned(-1)
    with pytest.raises(ValueError, match="dt_s"):
        Plant(nps(), current=OceanCurrent(1.0, 0.0, dt_s=0.02, variation=CurrentVariation(0.1, 0.1, 10.0, 1)))


def test_variation_has_the_gauss_markov_spread_and_correlation_time():
    sigma_s, sigma_d, tau_s = 0.1, 0.2, 60.0
    cur = OceanCurrent(0.7717, 0.0, variation=CurrentVariation(sigma_s, sigma_d, tau_s, seed=11))
    knots = [cur.velocity_ned(k * 100) for k in range(30_000)]          # one per second, 30000 s
    d_speed = [math.hypot(vn, ve) - 0.7717 for vn, ve, _ in knots]
    d_dir = [math.atan2(ve, vn) for vn, ve, _ in knots]

    def stats(xs):
        mean = sum(xs) / len(xs)
        var = sum((x - mean) ** 2 for x in xs) / len(xs)
        lag1 = sum((a - mean) * (b - mean) for a, b in zip(xs, xs[1:])) / (len(xs) - 1) / var
        return math.sqrt(var), lag1

    for xs, sigma in ((d_speed, sigma_s), (d_dir, sigma_d)):
        std, lag1 = stats(xs)
        assert std == pytest.approx(sigma, rel=0.25)
        assert lag1 == pytest.approx(math.exp(-1.0 / tau_s), abs=0.01)
