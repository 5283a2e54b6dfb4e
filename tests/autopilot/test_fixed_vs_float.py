"""The fixed-point frame agrees with the float frame within bounds derived from the Q16.16 steps.

Bound model (docs/fixed-point.md): every conversion rounds to 0.5 LSB, every product truncates by < 1 LSB,
gains carry 0.5 LSB of rounding (an error of 0.5 LSB times the signal they multiply), unit vectors are
Q2.30. The errors are propagated through the frame from the float path's own values, so the bound is
tight where the signals are small and grows with them. Near a discontinuity of the laws (|d| at D_max,
sigma at 0 for sign(), a heading error at +-180 deg, the capture sphere or plane, a saturation edge that
decides an integrator) the two paths may legitimately take different branches; such samples are skipped
(single frame) or end the comparison (sequence), and are counted so that the test fails if they dominate.
"""
import dataclasses
import math

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from autopilot.frame import build_frame_config, frame_step, initial_frame_state
from autopilot.gains import Gains, GainsMeta, SmcGains, load_gains
from autopilot.mission import Mission, MissionError
from autopilot.params import ParamSet
from autopilot.records import NavInput

pytestmark = pytest.mark.slow   # closed-loop frame sequences, 2-6 s each

LSB = 2.0 ** -16
TANH_TABLE_ERR = 5e-5 + 7e-5          # float table vs tanh, plus fixed table vs tanh (the bounds test_arith checks)

PAPER = load_gains("paper_bian_wang")
# a second set shaped like a design for the NPS AUV (small k, |hb_inv| ~ 6), to vary the magnitudes
DESIGN_LIKE = Gains(
    origin="test", meta=GainsMeta("test", 1.5, "test"),
    heading=SmcGains(h=(0.3, 0.05, 1.0), k=(0.0, 0.25, 0.9), hb_inv=-6.5, eta=0.1, boundary_layer=0.05, poles=None),
    pitch=SmcGains(h=(0.02, 0.35, -0.1, 1.0), k=(0.0, 0.6, -0.4, 1.8), hb_inv=-5.0, eta=0.1, boundary_layer=0.05,
                   poles=None),
)
GAINS = {"paper": PAPER, "design_like": DESIGN_LIKE}


def wrap(x):
    return (x + math.pi) % (2.0 * math.pi) - math.pi


@dataclasses.dataclass
class Bounds:
    rudder: float
    stern: float
    rpm: float
    d1: float
    d2: float
    sigma_h: float
    sigma_p: float
    e_psi_err: float
    e_theta_err: float


D_DOT_MAX_M_S = 4.0   # assumed bound on |d_dot| (the vehicle's speed is below 2.5 m/s)


@dataclasses.dataclass
class Memory:
    """What the float path has accumulated so far, for the error of the integrators (k = frames run)."""

    frames: int = 0
    sum_abs_d1_dt: float = 0.0
    sum_abs_d2_dt: float = 0.0
    sum_abs_speed_err_dt: float = 0.0
    sum_e_theta_err_dt: float = 0.0
    sum_abs_theta_err_dt: float = 0.0
    sum_e_u_dt: float = 0.0          # the approach speed's error, integrated by the speed loop


def track_error_bounds(cfg, nav, info) -> tuple[float, float]:
    """|fixed - float| of d1 and d2 (m): Q2.30 unit vectors times the offset from the leg's start, and the
    conversions and products."""
    a, _ = cfg.mission.leg(info.leg_index) if not info.mission_complete else cfg.mission.leg(cfg.mission.leg_count - 1)
    rel = abs(nav.north_m - a.north_m) + abs(nav.east_m - a.east_m) + abs(nav.depth_m - a.depth_m)
    unit = 0.5 * 2.0 ** -30                 # Q2.30 unit vectors
    return unit * rel + 6 * LSB, unit * rel + 8 * LSB


def approach_speed_bound(cfg, d1, e_d1) -> float:
    """|fixed - float| of the speed command (m/s): the approach speed's ramp u_leg + gap (|d1| 2/D - 1)
    (los_guidance.approach_speed), with the rounding of 2/D and of the two speeds and two truncating products."""
    p = cfg.params
    u_leg = min(p["SPD_CRUISE_M_S"], p["SPD_MAX_M_S"])
    gap = min(p["GUID_APP_SPD"], p["SPD_MAX_M_S"]) - u_leg
    if p["GUID_LAW"] != 3 or p["GUID_APP_SPD"] <= 0.0 or gap <= 0.0:
        return 0.5 * LSB
    inv = 2.0 / p["GUID_APP_D_M"]
    e_x = inv * e_d1 + 0.5 * LSB * abs(d1) + LSB
    return gap * e_x + abs(abs(d1) * inv - 1.0) * LSB + 3 * LSB


def frame_bounds(cfg, gains, nav, info, mem: Memory) -> Bounds:
    """Worst-case |fixed - float| for this frame, propagated from the float path's values.

    mem must already include this frame (frames >= 1). LSB terms count conversions (0.5 each),
    truncating products (1 each) and gain rounding (0.5 LSB times the signal multiplied).
    """
    p = cfg.params
    dt = p["FRAME_PERIOD_MS"] / 1000.0
    k = mem.frames
    e_d1, e_d2 = track_error_bounds(cfg, nav, info)   # 2 conversions of 3 coordinates, 2-3 products

    def e_corr(plane, d, e_d, sum_abs_d_dt):
        kp, ki, kd = p[f"GUID_{plane}_KP"], p[f"GUID_{plane}_KI"], p[f"GUID_{plane}_KD"]
        e_p = kp * e_d + 0.5 * LSB * abs(d) + LSB
        if k == 1:
            e_dd = 0.0
        else:
            e_dd = kd * (2.0 * e_d / dt + LSB) + 0.5 * LSB * D_DOT_MAX_M_S + LSB
        e_integ = k * (dt * e_d + LSB)
        e_i = ki * e_integ + 0.5 * LSB * sum_abs_d_dt + LSB
        # the transfer term copies D and I terms at a mode switch, then decays (1 LSB per frame, geometric)
        e_bump = e_dd + e_i + 12 * LSB
        return e_p + e_dd + e_i + e_bump + 2 * LSB

    e_psi_err = e_corr("H", info.d1_m, e_d1, mem.sum_abs_d1_dt) + 5 * LSB
    e_theta_err = e_corr("V", info.d2_m, e_d2, mem.sum_abs_d2_dt) + 4 * LSB
    func = p["SMC_FUNC"]

    def e_delta(g: SmcGains, x, e_x, sigma, eta_scl, phi_scl):
        e_sigma = (sum(abs(h) * e for h, e in zip(g.h, e_x)) + 0.5 * LSB * sum(abs(v) for v in x)
                   + len(x) * LSB)
        inv_phi = 1.0 / (g.boundary_layer * phi_scl)
        if func == 0:
            e_f = 0.0   # same branch of sign() (a sigma near 0 is skipped)
        else:
            table = TANH_TABLE_ERR if func == 2 else 0.0
            e_f = min(2.0, inv_phi * e_sigma + 0.5 * LSB * abs(sigma) + 2 * LSB + table)
        hbeta = abs(g.hb_inv * g.eta * eta_scl)
        e = (sum(abs(kk) * e for kk, e in zip(g.k, e_x)) + 0.5 * LSB * sum(abs(v) for v in x) + hbeta * e_f
             + 0.5 * LSB + (len(x) + 2) * LSB)
        return e, e_sigma

    xh = (wrap(nav.heading_rad - info.psi_com_rad), nav.v_m_s, nav.r_rad_s)
    rud, e_sh = e_delta(gains.heading, xh, (e_psi_err, 0.5 * LSB, 0.5 * LSB), info.sigma_heading,
                        p["SMC_H_ETA_SCL"], p["SMC_H_PHI_SCL"])
    # theta_I used in this frame is the sum of the k - 1 earlier pitch errors
    e_ti = mem.sum_e_theta_err_dt + (k - 1) * LSB
    theta_i_prev = mem.sum_abs_theta_err_dt
    xp = (theta_i_prev, nav.pitch_rad - info.theta_com_rad, nav.w_m_s, nav.q_rad_s)
    stn, e_sp = e_delta(gains.pitch, xp, (e_ti, e_theta_err, 0.5 * LSB, 0.5 * LSB), info.sigma_pitch,
                        p["SMC_P_ETA_SCL"], p["SMC_P_PHI_SCL"])
    u_com = info.u_com_m_s
    err = abs(u_com - nav.u_m_s)
    e_u = approach_speed_bound(cfg, info.d1_m, e_d1)
    rpm = (0.5 * LSB * (u_com + err + mem.sum_abs_speed_err_dt)
           + (p["SPD_FF_RPM_MPS"] + p["SPD_KP"]) * e_u + p["SPD_KI"] * mem.sum_e_u_dt
           + (0.5 * p["SPD_FF_RPM_MPS"] + p["SPD_KP"] + p["SPD_KI"] * k * (dt + 1)) * LSB + 5 * LSB)
    return Bounds(rud, stn, rpm, e_d1, e_d2, e_sh, e_sp, e_psi_err, e_theta_err)


def remember(mem: Memory, cfg, nav, info) -> Memory:
    """Memory including this frame's track and speed errors (call before frame_bounds)."""
    dt = cfg.params["FRAME_PERIOD_MS"] / 1000.0
    e_u = approach_speed_bound(cfg, info.d1_m, track_error_bounds(cfg, nav, info)[0])
    return dataclasses.replace(
        mem, frames=mem.frames + 1,
        sum_abs_d1_dt=mem.sum_abs_d1_dt + abs(info.d1_m) * dt,
        sum_abs_d2_dt=mem.sum_abs_d2_dt + abs(info.d2_m) * dt,
        sum_abs_speed_err_dt=mem.sum_abs_speed_err_dt + abs(info.u_com_m_s - nav.u_m_s) * dt,
        sum_e_u_dt=mem.sum_e_u_dt + e_u * dt,
    )


def remember_pitch(mem: Memory, cfg, nav, info, b: Bounds) -> Memory:
    """Add this frame's pitch error to theta_I (call after frame_bounds: the law uses it from the next frame)."""
    dt = cfg.params["FRAME_PERIOD_MS"] / 1000.0
    return dataclasses.replace(
        mem, sum_e_theta_err_dt=mem.sum_e_theta_err_dt + b.e_theta_err * dt,
        sum_abs_theta_err_dt=mem.sum_abs_theta_err_dt + abs(nav.pitch_rad - info.theta_com_rad) * dt,
    )


def near_a_discontinuity(cfg, nav, fi, b: Bounds, margin=4.0) -> bool:
    p = cfg.params
    if abs(abs(fi.d1_m) - p["GUID_H_DMAX_M"]) < margin * b.d1 or abs(abs(fi.d2_m) - p["GUID_V_DMAX_M"]) < margin * b.d2:
        return True
    if abs(abs(wrap(nav.heading_rad - fi.psi_com_rad)) - math.pi) < margin * b.e_psi_err:
        return True
    if p["SMC_FUNC"] == 0 and (abs(fi.sigma_heading) < margin * b.sigma_h or abs(fi.sigma_pitch) < margin * b.sigma_p):
        return True
    if not fi.mission_complete:
        a, bb = cfg.mission.leg(fi.leg_index)
        length = math.dist(a.as_tuple(), bb.as_tuple())
        dist = math.dist((nav.north_m, nav.east_m, nav.depth_m), bb.as_tuple())
        if abs(fi.along_m - length) < 1e-3 or abs(dist - p["WP_RADIUS_M"]) < 1e-3:
            return True
    return False


def saturation_edges_differ(fi, qi) -> bool:
    return ((fi.psi_corr_saturated, fi.theta_corr_saturated, fi.rudder_saturated, fi.stern_saturated,
             fi.rpm_saturated) != (qi.psi_corr_saturated, qi.theta_corr_saturated, qi.rudder_saturated,
                                    qi.stern_saturated, qi.rpm_saturated))


coord = st.floats(min_value=-1500.0, max_value=1500.0, allow_nan=False)
depth = st.floats(min_value=0.0, max_value=200.0, allow_nan=False)
waypoint = st.tuples(coord, coord, depth)
missions = st.lists(waypoint, min_size=2, max_size=4)


def place_nav(mission, u, near, fraction, offsets, heading_off, pitch_off, rates):
    """A NavInput on or near the first leg (near=True: small errors, commands inside the boundary layer)."""
    (a, b) = mission.leg(0)
    dn, de, dd = b.north_m - a.north_m, b.east_m - a.east_m, b.depth_m - a.depth_m
    course = math.atan2(de, dn)
    path = math.atan2(-dd, math.hypot(dn, de))
    scale = (6.0, 6.0, 4.0) if near else (60.0, 60.0, 15.0)
    on, oe, od = (o * s_ for o, s_ in zip(offsets, scale))
    v, w, q, r = rates
    heading = wrap(course + heading_off * (0.3 if near else math.pi))
    return NavInput(
        t_us=0, north_m=a.north_m + fraction * dn + on, east_m=a.east_m + fraction * de + oe,
        depth_m=max(0.0, a.depth_m + fraction * dd + od), roll_rad=0.0,
        pitch_rad=path + pitch_off * (0.1 if near else 0.4), heading_rad=heading, u_m_s=u,
        v_m_s=v * (0.05 if near else 0.3), w_m_s=w * (0.05 if near else 0.3), p_rad_s=0.0,
        q_rad_s=q * (0.004 if near else 0.05), r_rad_s=r * (0.01 if near else 0.1),
    )


unit_float = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False)


@st.composite
def scenario(draw):
    points = draw(missions)
    try:
        mission = Mission.from_points(points)
    except MissionError:
        assume(False)
    nav = place_nav(mission, u=draw(st.floats(min_value=0.0, max_value=2.2)), near=draw(st.booleans()),
                    fraction=draw(st.floats(min_value=0.0, max_value=0.9)),
                    offsets=draw(st.tuples(unit_float, unit_float, unit_float)),
                    heading_off=draw(unit_float), pitch_off=draw(unit_float),
                    rates=draw(st.tuples(unit_float, unit_float, unit_float, unit_float)))
    return mission, nav


def configs(mission, gains, func):
    # pass-through capture: near_a_discontinuity knows its sphere and plane (pass-by: tests/autopilot/test_turns.py)
    params = ParamSet.default().with_values({"SMC_FUNC": func, "WP_TURN_MODE": 0, "MAX_DEPTH": 6000.0})
    return (build_frame_config(mission, params, gains, "float"), build_frame_config(mission, params, gains, "fixed"))


def assert_within(fc, fi, qc, qi, b: Bounds):
    assert abs(qc.rudder_rad - fc.rudder_rad) <= b.rudder
    assert abs(qc.stern_plane_rad - fc.stern_plane_rad) <= b.stern
    assert abs(qc.propeller_rpm - fc.propeller_rpm) <= b.rpm
    assert abs(qi.d1_m - fi.d1_m) <= b.d1 and abs(qi.d2_m - fi.d2_m) <= b.d2
    assert abs(qi.sigma_heading - fi.sigma_heading) <= b.sigma_h
    assert abs(qi.sigma_pitch - fi.sigma_pitch) <= b.sigma_p
    assert (qi.guid_h_mode, qi.guid_v_mode, qi.reached_index, qi.leg_index) == \
        (fi.guid_h_mode, fi.guid_v_mode, fi.reached_index, fi.leg_index)
    assert qi.sat_events == 0


@pytest.mark.parametrize("func", [0, 1, 2], ids=["sign", "sat", "tanh"])
@pytest.mark.parametrize("gains_name", sorted(GAINS))
@settings(max_examples=150, deadline=None)
@given(case=scenario())
def test_one_frame_fixed_matches_float_within_the_derived_bound(gains_name, func, case):
    mission, nav = case
    gains = GAINS[gains_name]
    cf, cq = configs(mission, gains, func)
    fc, _, fi = frame_step(cf, initial_frame_state(cf), nav)
    qc, _, qi = frame_step(cq, initial_frame_state(cq), nav)
    b = frame_bounds(cf, gains, nav, fi, remember(Memory(), cf, nav, fi))
    assume(not near_a_discontinuity(cf, nav, fi, b))
    assume(not saturation_edges_differ(fi, qi))
    assert_within(fc, fi, qc, qi, b)


def _trajectory(nav: NavInput, leg, steps: int, turn_rad_s: float, dive_m_s: float):
    """A smooth open-loop path: constant speed and turn rate from the start point (no plant)."""
    a, b = leg
    course = math.atan2(b.east_m - a.east_m, b.north_m - a.north_m)
    heading = nav.heading_rad
    n, e, d = nav.north_m, nav.east_m, nav.depth_m
    out = []
    for k in range(steps):
        out.append(dataclasses.replace(nav, t_us=k * 500_000, north_m=n, east_m=e, depth_m=d,
                                       heading_rad=wrap(heading), r_rad_s=turn_rad_s))
        n += 0.75 * math.cos(course + 0.3 * math.sin(0.1 * k))
        e += 0.75 * math.sin(course + 0.3 * math.sin(0.1 * k))
        d = max(0.0, d + 0.5 * dive_m_s)
        heading += 0.5 * turn_rad_s
    return out


def compare_sequence(mission, nav0, gains, func, turn, dive, steps=40):
    """Frames compared before the first legitimate branch difference (or the end of the leg)."""
    cf, cq = configs(mission, gains, func)
    sf, sq = initial_frame_state(cf), initial_frame_state(cq)
    mem = Memory()
    compared = 0
    for nav in _trajectory(nav0, mission.leg(0), steps, turn, dive):
        fc, sf, fi = frame_step(cf, sf, nav)
        qc, sq, qi = frame_step(cq, sq, nav)
        if fi.reached_index >= 0 or fi.leg_index != 0:
            break
        mem = remember(mem, cf, nav, fi)
        b = frame_bounds(cf, gains, nav, fi, mem)
        if near_a_discontinuity(cf, nav, fi, b) or saturation_edges_differ(fi, qi):
            break
        assert_within(fc, fi, qc, qi, b)
        mem = remember_pitch(mem, cf, nav, fi, b)
        compared += 1
    return compared


@pytest.mark.parametrize("func", [1, 2], ids=["sat", "tanh"])
@pytest.mark.parametrize("gains_name", sorted(GAINS))
@settings(max_examples=60, deadline=None)
@given(case=scenario(), turn=st.floats(min_value=-0.05, max_value=0.05), dive=st.floats(min_value=-0.2, max_value=0.2))
def test_a_sequence_of_frames_stays_within_the_bound_until_a_branch_differs(gains_name, func, case, turn, dive):
    mission, nav0 = case
    assume(compare_sequence(mission, nav0, GAINS[gains_name], func, turn, dive) >= 1)


def test_the_comparison_is_not_vacuous_and_the_bound_is_tight():
    """A fixed random sample (both gain sets, sat and tanh): few frames skipped, the bound holds, and it is
    within 100x of the real error where the outputs are not saturated."""
    import random
    rng = random.Random(20240611)
    skipped, ratios = 0, {"rudder": [], "stern": [], "rpm": []}
    trials = 0
    while trials < 400:
        points = [(rng.uniform(-1500, 1500), rng.uniform(-1500, 1500), rng.uniform(0, 200)) for _ in range(3)]
        try:
            mission = Mission.from_points(points)
        except MissionError:
            continue
        trials += 1
        u1 = lambda: rng.uniform(-1.0, 1.0)
        nav = place_nav(mission, rng.uniform(0.0, 2.2), trials % 4 != 0, rng.uniform(0.0, 0.9), (u1(), u1(), u1()),
                        u1(), u1(), (u1(), u1(), u1(), u1()))
        gains = (PAPER, DESIGN_LIKE)[trials % 2]
        cf, cq = configs(mission, gains, 1 + trials % 3 // 2)
        fc, _, fi = frame_step(cf, initial_frame_state(cf), nav)
        qc, _, qi = frame_step(cq, initial_frame_state(cq), nav)
        b = frame_bounds(cf, gains, nav, fi, remember(Memory(), cf, nav, fi))
        if near_a_discontinuity(cf, nav, fi, b) or saturation_edges_differ(fi, qi):
            skipped += 1
            continue
        assert_within(fc, fi, qc, qi, b)
        if not fi.rudder_saturated:
            ratios["rudder"].append(abs(qc.rudder_rad - fc.rudder_rad) / b.rudder)
        if not fi.stern_saturated:
            ratios["stern"].append(abs(qc.stern_plane_rad - fc.stern_plane_rad) / b.stern)
        ratios["rpm"].append(abs(qc.propeller_rpm - fc.propeller_rpm) / b.rpm)
    assert skipped < 0.1 * trials
    for name, r in ratios.items():
        assert len(r) > 20, name
        assert max(r) <= 1.0 and max(r) > 0.05, (name, max(r))   # holds, and is not 20x too loose
