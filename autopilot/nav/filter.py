"""The navigation filter: sensor samples in, the state guidance and control use out (docs/navigation.md).

A set of small decoupled Kalman filters, scalar ones and one 6-state, each measurement a scalar update so
that every gain is one bounded reciprocal (scalar.reciprocal) and every covariance stays in the range of Q16.16:

- attitude (roll, pitch, heading), per axis: x <- x + (filtered rate, trapezoid) * dt, measured by the AHRS
  angle; covariance normalised by the measurement variance (Pn = P / R), growing by NAV_ATT_RW_FR of one raw
  gyro sample's integration plus (NAV_ATT_TURN_FR * rate)^2 * 1 s per s (the model lags a manoeuvre). The
  Euler rates are taken as the body rates (small roll and pitch); the AHRS heading bias is not observable
  here and stays in the estimate (the horizontal filter estimates it for the dead reckoning).
- body rates (p, q, r) and water-relative velocity (u, v, w), per axis, predicted at the AHRS rate by the
  vehicle's linear steering and diving models (NAV_M_*: v, r from v, r and the rudder; w, q from theta, w, q
  and the stern plane; the commands in force are the firmware's last output) plus a white acceleration
  (NAV_ANG_ACC_DPS2, NAV_VEL_ACC_MPS2, per sqrt(Hz)), measured by the gyro / the DVL water track. With the
  model coefficients at 0 they are random walks. The model carries the dynamics between samples, so the
  noise can be filtered hard without the lag a random walk would need for it.
- depth: x <- x + v_down * dt (the DVL velocity rotated to NED), measured by the pressure depth.
- horizontal: one 6-state filter (autopilot/nav/horizontal.py) of position (m), the current over the
  ground c (cm/s), the DVL scale correction k (%) and the AHRS heading bias b (crad):
      predict  p <- p + (d + (c + k d + b d_perp) / 100) * dt,  d = the water velocity rotated to NED, as
               measured (the filtered velocity plus a low-pass, NAV_DR_TAU_S, of measured minus filtered: the
               models' slow errors do not average out, the DVL noise does); c, k, b random walks
      bottom track: z = 100 R (v_bottom - v_water) of one ping measures c
      fix (USBL, GPS): z = p at the fix's measurement time (see below), north then east, one gate for both
  k and b turn with the vehicle and c does not, so a turn separates them; their priors are the suite's
  datasheet sigmas (NAV_SCL_SIG_PCT, NAV_HB_SIG_DEG).

Late fixes: every DVL prediction stores (time, state, covariance, velocity input) in a ring of
NAV_RING_LEN entries. A fix measured at t_fix is compared with the stored state at t_fix (the newest entry
at or before it, predicted forward to t_fix), and corrects the present state through the cross-covariance
Phi(Delta) P(t_fix) H^T (exact for a pure prediction since t_fix). A fix older than the ring is refused
and counted as late.

Smooth output: a correction of the horizontal position or of the current (a fix, bottom track) moves the
state at once but the position and velocity handed to guidance only over NAV_OUT_TAU_S: the output is
state + offset, the offset takes minus each correction (and the measured-minus-filtered part of the dead
reckoning's move) and returns to zero through two first-order stages
of tau in cascade ((1 + t/tau) exp(-t/tau): no step in the rate guidance sees), advanced per DVL prediction
and interpolated to the frame's time by nav_output (the output predictor of PX4's EKF2 works alike).
Guidance steers on the cross-track error (the paper's law on its difference too): a 0.3 m fix jump
would read as a 0.6 m/s cross-track rate for one frame.

Gates: the normalised innovation squared (chi-square) against NAV_GATE_FIX (2 degrees of freedom) for fixes
and bottom track, NAV_GATE_1D (1 degree of freedom) for depth; a rejected sample is counted and changes
nothing, except that after NAV_REJ_RESET rejections in a row the estimate is taken to be what left, and the
next sample restarts it (depth: the measured depth; position: the fix, with the fix's variance).
Per sample only multiply, add and compare; sin/cos by the polynomials of arith.py.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from autopilot.arith import Arith, clamp, sin_cos_approx, wrap_pi
from autopilot.nav import horizontal as hz
from autopilot.nav.samples import AhrsSample, DepthSample, DvlSample, FixSample
from autopilot.nav.scalar import RatioTable, make_ratio_table, reciprocal, same, seconds
from autopilot.params import ParamSet

CM_PER_M = 100.0
PN_MAX = 1.0e4            # normalised variances are clamped here (a sensor silent for very long)
POS_VAR_MAX_M2 = 1.0e4    # horizontal covariance clamp (100 m 1-sigma)
CUR_VAR_INIT = 1.0e4      # (cm/s)^2: 1 m/s 1-sigma, nothing known of the current at start
CUR_VAR_MAX = 1.0e4
VAR_MIN = 1.0e-4
BIAS_VAR_MAX = 1.0e4     # %^2 and crad^2: far beyond any real DVL scale or heading bias


@dataclass(frozen=True)
class NavParams:
    ar: Arith
    rt: RatioTable
    inv_sig_depth: Any
    c_att_rw: Any          # (NAV_ATT_RW_FR * gyro sigma / angle sigma)^2 per s^2: Pn grows by c * dt^2
    c_hdg_rw: Any
    c_att_turn: Any        # (NAV_ATT_TURN_FR / angle sigma)^2 * 1 s: Pn grows by it * rate^2 * dt
    c_hdg_turn: Any
    c_rate: Any            # (angular acceleration PSD / gyro variance): Pn grows by c * dt per AHRS sample
    c_vel: Any             # (acceleration PSD / water-track variance)
    m_v: tuple             # sway: v_dot = m_v[0] v + m_v[1] r + m_v[2] rudder
    m_r: tuple             # yaw:  r_dot = m_r[0] v + m_r[1] r + m_r[2] rudder
    m_w: tuple             # heave: w_dot = m_w[0] theta + m_w[1] w + m_w[2] q + m_w[3] stern
    m_q: tuple             # pitch: q_dot = m_q[0] theta + m_q[1] w + m_q[2] q + m_q[3] stern
    c_depth: Any           # (water-track sigma / depth sigma)^2
    q_pos: Any             # water-track variance (m^2/s^2): position variance grows by q_pos * dt^2
    q_cur: Any             # current random walk ((cm/s)^2 per s)
    q_turn: Any            # (dead-reckoning velocity error, cm/s)^2: c's variance grows by it per rad turned
    q_scale: Any           # random walk of the DVL scale correction (%^2 per s)
    q_hbias: Any           # random walk of the heading bias (crad^2 per s)
    cov_init: tuple        # the horizontal covariance before the first fix (priors of c, k, b)
    var_max6: tuple        # the clamp of each horizontal variance
    r_bottom: Any          # variance of 100 (v_bottom - v_water) ((cm/s)^2)
    gate_fix: Any
    gate_1d: Any
    cm_per_m: Any
    m_per_cm: Any
    one: Any
    half: Any
    pn_max: Any
    pos_var_max: Any
    cur_var_max: Any
    var_min: Any
    cur_var_init: Any
    ring_len: int
    inv_out_tau: Any       # 1 / NAV_OUT_TAU_S
    rej_reset: int         # NAV_REJ_RESET: consecutive gate rejections after which a sample is accepted
    inv_dr_tau: Any        # 1 / NAV_DR_TAU_S


@dataclass(frozen=True)
class NavState:
    att_ready: bool
    t_att_us: int
    roll: Any
    pitch: Any
    heading: Any
    pn_att: Any            # roll and pitch share it
    pn_hdg: Any
    p_rate: Any
    q_rate: Any
    r_rate: Any
    pn_rate: Any
    vel_ready: bool
    t_dvl_us: int
    t_bottom_us: int
    u: Any
    v: Any
    w: Any
    pn_vel: Any
    vn_in: Any             # water velocity rotated to NED (m/s): the dead-reckoning input
    ve_in: Any
    vn_sm: Any             # the filtered water velocity rotated to NED (m/s): what guidance is given
    ve_sm: Any
    dr_n: Any              # low-passed (measured - filtered) water velocity, NED (m/s)
    dr_e: Any
    vd_in: Any             # down velocity (the filtered water velocity rotated; no vertical current assumed)
    depth_ready: bool
    t_depth_us: int
    depth: Any
    pn_depth: Any
    pos_ready: bool
    t_pos_us: int
    t_fix_us: int
    pn_m: Any
    pe_m: Any
    cn_cms: Any
    ce_cms: Any
    sc_pct: Any            # DVL scale correction (%): the true water speed is (1 + sc / 100) of the DVL's
    hb_crad: Any           # heading bias (centiradians): the AHRS heading reads hb / 100 rad high
    cov: tuple             # the horizontal covariance (autopilot.nav.horizontal: 21 numbers)
    p_pp: Any              # the larger position variance (m^2), for health and the logs
    p_cc: Any              # the larger current variance ((cm/s)^2)
    off_n_m: Any           # output offset (output = state + offset), decaying to zero
    off_e_m: Any
    off_cn_cms: Any        # the same for the current handed to guidance (velocity over the ground)
    off_ce_cms: Any
    lag_n_m: Any           # first stage of the output smoothing (see _predict_pos): the offset follows it
    lag_e_m: Any
    lag_cn_cms: Any
    lag_ce_cms: Any
    rudder_rad: Any        # the commands in force (the firmware's last output), inputs of the models
    stern_rad: Any
    ring: tuple            # (t_us, horizontal state, covariance, vn_in, ve_in), oldest first
    fixes_accepted: int = 0
    fixes_rejected: int = 0
    fixes_late: int = 0
    bottom_rejected: int = 0
    depth_rejected: int = 0
    depth_rej_run: int = 0     # consecutive rejections: at NAV_REJ_RESET the next one is accepted
    fix_rej_run: int = 0
    # memos: what the last sample computed from its interval (and a variance) alone, reused while they repeat
    # (sensors at a fixed rate: the products of dt once, the scalar filters' steady gains once)
    ahrs_dt_us: int = -1
    ahrs_k: tuple = ()     # dt, dt/2, c_rate dt, c_vel dt, c_att_rw dt^2, c_hdg_rw dt^2, c_att_turn dt, c_hdg_turn dt
    pos_dt_us: int = -1
    pos_k: tuple = ()      # dt, _pos_interval, the output smoothing's go and keep of a horizontal prediction
    rate_memo: tuple = ()  # (dt_us, pn_rate before, pn_rate after): the rate filter's steady state
    vel_memo: tuple = ()   # (Pn, gain) of the water-track update (_gain_memo)
    att_memo: tuple = ()   # ... of the roll and pitch update
    hdg_memo: tuple = ()   # ... of the heading update
    depth_memo: tuple = ()  # (dt_us, pn_depth before, Pn predicted, 1 / (Pn + 1), gain)


def make_nav_params(ar: Arith, params: ParamSet) -> NavParams:
    """Config time: the filter's constants from the NAV_* parameters (sensor sigmas from the datasheets)."""
    rad = math.radians
    sig_hdg, sig_att = rad(params["NAV_HDG_SIG_DEG"]), rad(params["NAV_ATT_SIG_DEG"])
    sig_rate, acc_ang = rad(params["NAV_GYR_SIG_DPS"]), rad(params["NAV_ANG_ACC_DPS2"])
    sig_bt, sig_wt = params["NAV_DVL_SIG_MPS"], params["NAV_DVW_SIG_MPS"]
    acc_lin, sig_depth = params["NAV_VEL_ACC_MPS2"], params["NAV_DEP_SIG_M"]
    att_rw, turn_fr = params["NAV_ATT_RW_FR"], params["NAV_ATT_TURN_FR"]
    n = ar.num
    return NavParams(
        ar=ar, rt=make_ratio_table(ar),
        inv_sig_depth=n(1.0 / sig_depth),
        c_att_rw=n((att_rw * sig_rate / sig_att) ** 2), c_hdg_rw=n((att_rw * sig_rate / sig_hdg) ** 2),
        c_att_turn=n(min(PN_MAX, (turn_fr / sig_att) ** 2)), c_hdg_turn=n(min(PN_MAX, (turn_fr / sig_hdg) ** 2)),
        c_rate=n((acc_ang / sig_rate) ** 2),
        c_vel=n((acc_lin / sig_wt) ** 2), c_depth=n((sig_wt / sig_depth) ** 2),
        m_v=ar.vec(params[f"NAV_M_V{k}"] for k in "VRD"), m_r=ar.vec(params[f"NAV_M_R{k}"] for k in "VRD"),
        m_w=ar.vec(params[f"NAV_M_W{k}"] for k in "TWQD"), m_q=ar.vec(params[f"NAV_M_Q{k}"] for k in "TWQD"),
        q_pos=n(sig_wt ** 2), q_cur=n(params["NAV_CUR_RW_CMS"] ** 2), q_turn=n(params["NAV_DR_ERR_CMS"] ** 2),
        q_scale=n(params["NAV_SCL_RW_PCT"] ** 2), q_hbias=n((CM_PER_M * rad(params["NAV_HB_RW_DEG"])) ** 2),
        cov_init=_cov_init(ar, params), var_max6=ar.vec((POS_VAR_MAX_M2, POS_VAR_MAX_M2, CUR_VAR_MAX, CUR_VAR_MAX,
                                                          BIAS_VAR_MAX, BIAS_VAR_MAX)),
        r_bottom=n(CM_PER_M ** 2 * (sig_bt ** 2 + sig_wt ** 2)),
        gate_fix=n(params["NAV_GATE_FIX"]), gate_1d=n(params["NAV_GATE_1D"]),
        cm_per_m=n(CM_PER_M), m_per_cm=n(1.0 / CM_PER_M), one=ar.one, half=n(0.5), pn_max=n(PN_MAX),
        pos_var_max=n(POS_VAR_MAX_M2), cur_var_max=n(CUR_VAR_MAX), var_min=n(VAR_MIN), cur_var_init=n(CUR_VAR_INIT),
        ring_len=int(params["NAV_RING_LEN"]), inv_out_tau=n(1.0 / params["NAV_OUT_TAU_S"]),
        rej_reset=int(params["NAV_REJ_RESET"]), inv_dr_tau=n(1.0 / params["NAV_DR_TAU_S"]),
    )


def _cov_init(ar: Arith, params: ParamSet) -> tuple:
    """Diagonal priors: position unknown, current 1 m/s, the DVL scale and heading bias of the datasheet."""
    diag = (POS_VAR_MAX_M2, POS_VAR_MAX_M2, CUR_VAR_INIT, CUR_VAR_INIT, params["NAV_SCL_SIG_PCT"] ** 2,
            (CM_PER_M * math.radians(params["NAV_HB_SIG_DEG"])) ** 2)
    cov = [0.0] * hz.N_COV
    for i, v in enumerate(diag):
        cov[hz.DIAG[i]] = max(v, VAR_MIN)
    return ar.vec(cov)


def initial_nav_state(p: NavParams) -> NavState:
    z = p.ar.zero
    return NavState(att_ready=False, t_att_us=0, roll=z, pitch=z, heading=z, pn_att=p.one, pn_hdg=p.one,
                    p_rate=z, q_rate=z, r_rate=z, pn_rate=p.one, vel_ready=False, t_dvl_us=0, t_bottom_us=0,
                    u=z, v=z, w=z, pn_vel=p.one, vn_in=z, ve_in=z, vn_sm=z, ve_sm=z, dr_n=z, dr_e=z, vd_in=z,
                    depth_ready=False, t_depth_us=0, depth=z, pn_depth=p.one, pos_ready=False, t_pos_us=0,
                    t_fix_us=0, pn_m=z, pe_m=z, cn_cms=z, ce_cms=z, sc_pct=z, hb_crad=z, cov=p.cov_init,
                    p_pp=p.pos_var_max, p_cc=p.cur_var_init, off_n_m=z, off_e_m=z, off_cn_cms=z, off_ce_cms=z,
                    lag_n_m=z, lag_e_m=z, lag_cn_cms=z, lag_ce_cms=z, rudder_rad=z, stern_rad=z, ring=())


_STATE_FIELDS = frozenset(f.name for f in fields(NavState))


def _with(s: NavState, **changes) -> NavState:
    """`dataclasses.replace` without the per-field __init__ (the state has some 60 fields and is renewed
    several times per sample): a new frozen NavState with `changes` applied."""
    if not changes.keys() <= _STATE_FIELDS:
        raise TypeError(f"NavState has no field {sorted(changes.keys() - _STATE_FIELDS)}")
    new = object.__new__(NavState)
    fields_ = new.__dict__
    fields_.update(s.__dict__)
    fields_.update(changes)
    return new


# ---- scalar normalised filter -------------------------------------------------------------------

def _gain1(p: NavParams, pn, inv_s=None):
    """Gain (and posterior normalised variance: the same number) of a normalised scalar filter, Pn / (Pn + 1);
    inv_s: 1 / (Pn + 1) when the caller has it (the gate's). Axes that share one Pn share it: computed once
    per sample, not once per axis."""
    if inv_s is None:
        inv_s = reciprocal(p.rt, pn + p.one)
    return pn * inv_s


def _gain_memo(p: NavParams, pn, memo: tuple):
    """(_gain1 of pn, the memo (pn, gain)): the last gain again when pn repeats (a variance at its steady
    state, or a turn term that rounds to nothing)."""
    if memo and same(memo[0], pn):
        return memo[1], memo
    gain = _gain1(p, pn)
    return gain, (pn, gain)


def _grow(p: NavParams, pn, c, dt):
    """Normalised variance after dt of a white-noise-per-sample integration (c * dt^2)."""
    return clamp(pn + c * (dt * dt), p.var_min, p.pn_max)


def _walk(p: NavParams, pn, c, dt):
    """Normalised variance after dt of a white acceleration (c * dt)."""
    return clamp(pn + c * dt, p.var_min, p.pn_max)


def nav_command(s: NavState, rudder_rad, stern_rad) -> NavState:
    """The actuator commands in force from now on (numbers of the filter's Arith)."""
    return _with(s, rudder_rad=rudder_rad, stern_rad=stern_rad)


# ---- per sample ---------------------------------------------------------------------------------

def nav_step(p: NavParams, s: NavState, sample) -> NavState:
    """The state after one sample (any of autopilot.nav.samples; the edge has refused non-finite ones)."""
    kind = type(sample)
    if kind is AhrsSample:
        return _ahrs(p, s, sample)
    if kind is DvlSample:
        return _dvl(p, s, sample)
    if kind is DepthSample:
        return _depth(p, s, sample)
    if kind is FixSample:
        return _fix(p, s, sample)
    raise TypeError(f"not a sensor sample: {kind.__name__}")


def _ahrs(p: NavParams, s: NavState, a: AhrsSample) -> NavState:
    ar = p.ar
    n = ar.num
    roll_m, pitch_m, hdg_m = n(a.roll_rad), n(a.pitch_rad), n(a.heading_rad)
    pr, qr, rr = n(a.p_rad_s), n(a.q_rad_s), n(a.r_rad_s)
    if not s.att_ready:
        return _with(s, att_ready=True, t_att_us=a.t_us, roll=roll_m, pitch=pitch_m, heading=wrap_pi(ar, hdg_m),
                       p_rate=pr, q_rate=qr, r_rate=rr, pn_att=p.one, pn_hdg=p.one, pn_rate=p.one)
    dt_us = a.t_us - s.t_att_us
    if dt_us == s.ahrs_dt_us:
        memo = {}
        dt, half_dt, rate_walk, vel_walk, att_rw, hdg_rw, att_turn, hdg_turn = s.ahrs_k
    else:
        dt = seconds(ar, dt_us)
        dt2 = dt * dt
        k = (dt, dt * p.half, p.c_rate * dt, p.c_vel * dt, p.c_att_rw * dt2, p.c_hdg_rw * dt2,
             p.c_att_turn * dt, p.c_hdg_turn * dt)
        memo = dict(ahrs_dt_us=dt_us, ahrs_k=k)
        dt, half_dt, rate_walk, vel_walk, att_rw, hdg_rw, att_turn, hdg_turn = k
    mv, mr, mw, mq = p.m_v, p.m_r, p.m_w, p.m_q
    v_dot = mv[0] * s.v + mv[1] * s.r_rate + mv[2] * s.rudder_rad
    r_dot = mr[0] * s.v + mr[1] * s.r_rate + mr[2] * s.rudder_rad
    w_dot = mw[0] * s.pitch + mw[1] * s.w + mw[2] * s.q_rate + mw[3] * s.stern_rad
    q_dot = mq[0] * s.pitch + mq[1] * s.w + mq[2] * s.q_rate + mq[3] * s.stern_rad
    r_pred = s.r_rate + r_dot * dt
    q_pred = s.q_rate + q_dot * dt
    if s.vel_ready:
        memo.update(v=s.v + v_dot * dt, w=s.w + w_dot * dt,
                    pn_vel=clamp(s.pn_vel + vel_walk, p.var_min, p.pn_max))
    # p, q, r share one gain (and the posterior variance is the gain); at a fixed rate it settles
    rm = s.rate_memo
    if rm and rm[0] == dt_us and same(rm[1], s.pn_rate):
        pn_r = rm[2]
    else:
        pn_r = _gain1(p, clamp(s.pn_rate + rate_walk, p.var_min, p.pn_max))
        memo.update(rate_memo=(dt_us, s.pn_rate, pn_r))
    p_rate = s.p_rate + pn_r * (pr - s.p_rate)
    q_rate = q_pred + pn_r * (qr - q_pred)
    r_rate = r_pred + pn_r * (rr - r_pred)
    # the angles integrate the filtered rates (trapezoid over the interval): their error is the rate
    # filter's, pn_r of the gyro variance, not one raw gyro sample's
    roll_pred = s.roll + (s.p_rate + p_rate) * half_dt
    pitch_pred = s.pitch + (s.q_rate + q_rate) * half_dt
    hdg_pred = wrap_pi(ar, s.heading + (s.r_rate + r_rate) * half_dt)
    # ... and with the rate squared: in a manoeuvre the rate filter's model misses a fraction of the rate
    # (NAV_ATT_TURN_FR, correlated over about 1 s), which the angle integrates
    lo, hi = p.var_min, p.pn_max
    pn_att = clamp(clamp(s.pn_att + att_rw, lo, hi) + att_turn * q_rate * q_rate, lo, hi)
    pn_hdg = clamp(clamp(s.pn_hdg + hdg_rw, lo, hi) + hdg_turn * r_rate * r_rate, lo, hi)
    pn_roll, att_memo = _gain_memo(p, pn_att, s.att_memo)
    roll = roll_pred + pn_roll * (roll_m - roll_pred)
    pitch = pitch_pred + pn_roll * (pitch_m - pitch_pred)
    k_hdg, hdg_memo = _gain_memo(p, pn_hdg, s.hdg_memo)
    heading = hdg_pred + k_hdg * wrap_pi(ar, hdg_m - hdg_pred)
    return _with(s, t_att_us=a.t_us, roll=roll, pitch=pitch, heading=wrap_pi(ar, heading), pn_att=pn_roll,
                   pn_hdg=k_hdg, p_rate=p_rate, q_rate=q_rate, r_rate=r_rate, pn_rate=pn_r, att_memo=att_memo,
                   hdg_memo=hdg_memo, **memo)


def body_to_ned(ar: Arith, roll, pitch, heading, u, v, w) -> tuple:
    """(north, east, down) of a body-frame vector (ZYX Euler rotation, polynomial sin/cos)."""
    return _rotate(_rotation(ar, roll, pitch, heading), u, v, w)


def _rotation(ar: Arith, roll, pitch, heading) -> tuple:
    """The sines and cosines of the Euler angles (one set serves every vector of a DVL ping)."""
    return (*sin_cos_approx(ar, wrap_pi(ar, roll)), *sin_cos_approx(ar, wrap_pi(ar, pitch)),
            *sin_cos_approx(ar, wrap_pi(ar, heading)))


def _rotate(rot: tuple, u, v, w) -> tuple:
    sphi, cphi, sth, cth, spsi, cpsi = rot
    side = v * sphi + w * cphi
    fwd = u * cth + side * sth
    stbd = v * cphi - w * sphi
    down = -u * sth + side * cth
    return fwd * cpsi - stbd * spsi, fwd * spsi + stbd * cpsi, down


def _x(s: NavState) -> tuple:
    """The horizontal state vector (autopilot.nav.horizontal)."""
    return s.pn_m, s.pe_m, s.cn_cms, s.ce_cms, s.sc_pct, s.hb_crad


def _x_fields(p: NavParams, x: tuple, cov: tuple) -> dict:
    """NavState fields of a horizontal state and covariance (the covariance's diagonal held in range)."""
    cov = hz.clamp_diag(cov, p.var_min, p.var_max6)
    d = hz.DIAG
    p_pp = cov[d[0]] if cov[d[0]] > cov[d[1]] else cov[d[1]]
    p_cc = cov[d[2]] if cov[d[2]] > cov[d[3]] else cov[d[3]]
    return dict(pn_m=x[0], pe_m=x[1], cn_cms=x[2], ce_cms=x[3], sc_pct=x[4], hb_crad=x[5], cov=cov,
                p_pp=p_pp, p_cc=p_cc)


def _pos_interval(p: NavParams, dt) -> tuple:
    """The products of a horizontal prediction's interval alone: (a = dt / 100, the process noise's
    q_pos dt^2, q_cur dt, q_scale dt, q_hbias dt)."""
    return dt * p.m_per_cm, p.q_pos * (dt * dt), p.q_cur * dt, p.q_scale * dt, p.q_hbias * dt


def _q_diag(p: NavParams, s: NavState, dt, k: tuple) -> tuple:
    """Process noise of a horizontal prediction over dt (k: its _pos_interval)."""
    turn = s.r_rate * dt   # the dead-reckoning error (heading bias, DVL scale) turns with the vehicle
    if turn < p.ar.zero:
        turn = p.ar.zero - turn
    q_cur = k[2] + p.q_turn * turn
    return k[1], k[1], q_cur, q_cur, k[3], k[4]


def _predict_pos(p: NavParams, s: NavState, t_us: int) -> NavState:
    """Horizontal prediction from s.t_pos_us to t_us on the stored velocity input."""
    dt_us = t_us - s.t_pos_us
    memo = {}
    if dt_us == s.pos_dt_us:
        dt, k, go, keep = s.pos_k
    else:
        dt = seconds(p.ar, dt_us)
        k = _pos_interval(p, dt)
        go = clamp(dt * p.inv_out_tau, p.ar.zero, p.one)
        keep = p.one - go
        memo = dict(pos_dt_us=dt_us, pos_k=(dt, k, go, keep))
    a = k[0]
    en, ee = hz.velocity_error(_x(s), s.vn_in, s.ve_in)
    pn = s.pn_m + s.vn_in * dt + en * a
    pe = s.pe_m + s.ve_in * dt + ee * a
    cov = hz.predict(s.cov, a, s.vn_in, s.ve_in, _q_diag(p, s, dt, k))
    x = (pn, pe, s.cn_cms, s.ce_cms, s.sc_pct, s.hb_crad)
    # the part of the move that the measured-minus-filtered water velocity makes reaches the output through
    # the smoothing, as a correction does (the output moves on the filtered velocity)
    hn, he = s.dr_n * dt, s.dr_e * dt
    lag_n, lag_e = s.lag_n_m - hn, s.lag_e_m - he
    return _with(s, t_pos_us=t_us, **_x_fields(p, x, cov),
                   off_n_m=(s.off_n_m - hn) * keep + lag_n * go, off_e_m=(s.off_e_m - he) * keep + lag_e * go,
                   off_cn_cms=s.off_cn_cms * keep + s.lag_cn_cms * go,
                   off_ce_cms=s.off_ce_cms * keep + s.lag_ce_cms * go,
                   lag_n_m=lag_n * keep, lag_e_m=lag_e * keep, lag_cn_cms=s.lag_cn_cms * keep,
                   lag_ce_cms=s.lag_ce_cms * keep, **memo)


def _dvl(p: NavParams, s: NavState, d: DvlSample) -> NavState:
    ar = p.ar
    n = ar.num
    if not (s.att_ready and d.water_valid):
        return s
    wu, wv, ww = n(d.wt_u_m_s), n(d.wt_v_m_s), n(d.wt_w_m_s)
    vel_memo = s.vel_memo
    if s.vel_ready:
        pn_u, vel_memo = _gain_memo(p, s.pn_vel, vel_memo)
        u, v, w = s.u + pn_u * (wu - s.u), s.v + pn_u * (wv - s.v), s.w + pn_u * (ww - s.w)
    else:
        u, v, w, pn_u = wu, wv, ww, p.one
    rot = _rotation(ar, s.roll, s.pitch, s.heading)
    vn_sm, ve_sm, vd = _rotate(rot, u, v, w)
    # dead reckoning on the measured water track: its noise is white and integrates to little; the filtered
    # velocities lag (u) or follow a model that misses some of the sway (v), errors that do not average out
    vn_raw, ve_raw, _ = _rotate(rot, wu, wv, ww)
    # ... through a low-pass of its difference from the filtered one: the model's slow errors pass, the
    # noise's frame-to-frame wander (which the heading law would turn into rudder steps) does not
    if s.vel_ready:
        g = clamp(seconds(ar, d.t_us - s.t_dvl_us) * p.inv_dr_tau, ar.zero, p.one)
        dr_n = s.dr_n + (vn_raw - vn_sm - s.dr_n) * g
        dr_e = s.dr_e + (ve_raw - ve_sm - s.dr_e) * g
    else:
        dr_n, dr_e = ar.zero, ar.zero
    vn, ve = vn_sm + dr_n, ve_sm + dr_e
    if s.pos_ready:
        s = _predict_pos(p, s, d.t_us)
    s = _with(s, vel_ready=True, t_dvl_us=d.t_us, u=u, v=v, w=w, pn_vel=pn_u, vn_in=vn, ve_in=ve, vd_in=vd,
              vn_sm=vn_sm, ve_sm=ve_sm, dr_n=dr_n, dr_e=dr_e, vel_memo=vel_memo)
    if d.bottom_valid:
        # bottom minus water track of one ping: the vehicle's own motion cancels, the current is left
        cn, ce, _ = _rotate(rot, n(d.bt_u_m_s) - wu, n(d.bt_v_m_s) - wv, n(d.bt_w_m_s) - ww)
        s = _with(s, t_bottom_us=d.t_us)
        if s.pos_ready:
            s = _bottom_update(p, s, cn * p.cm_per_m, ce * p.cm_per_m)
    if s.pos_ready:
        entry = (s.t_pos_us, _x(s), s.cov, s.vn_in, s.ve_in)
        ring = s.ring + (entry,)
        if len(ring) > p.ring_len:
            ring = ring[1:]
        s = _with(s, ring=ring)
    return s


def _hold_back(p: NavParams, s: NavState, x_old: tuple, x_new: tuple) -> dict:
    """A correction of the state is held back from the output: minus it into both smoothing stages (the
    velocity's: of c + k d + b d_perp at the present water velocity)."""
    dn, de = x_new[0] - x_old[0], x_new[1] - x_old[1]
    vn0, ve0 = hz.velocity_error(x_old, s.vn_sm, s.ve_sm)
    vn1, ve1 = hz.velocity_error(x_new, s.vn_sm, s.ve_sm)
    dcn, dce = vn1 - vn0, ve1 - ve0
    return dict(off_n_m=s.off_n_m - dn, off_e_m=s.off_e_m - de, off_cn_cms=s.off_cn_cms - dcn,
                off_ce_cms=s.off_ce_cms - dce, lag_n_m=s.lag_n_m - dn, lag_e_m=s.lag_e_m - de,
                lag_cn_cms=s.lag_cn_cms - dcn, lag_ce_cms=s.lag_ce_cms - dce)


def _bottom_update(p: NavParams, s: NavState, zn_cms, ze_cms) -> NavState:
    """Bottom track minus water track measures the current (c_n, c_e) directly (its own scale and heading
    errors act on the current only: a second-order term)."""
    x = _x(s)
    m2, m3 = hz.col(s.cov, 2), hz.col(s.cov, 3)
    x_new, cov, ok = hz.update2(p.rt, x, s.cov, 2, 3, zn_cms - x[2], ze_cms - x[3], m2, m3, m2, m3,
                                p.r_bottom, p.gate_fix)
    if not ok:
        return _with(s, bottom_rejected=s.bottom_rejected + 1)
    return _with(s, **_x_fields(p, x_new, cov), **_hold_back(p, s, x, x_new))


def _depth(p: NavParams, s: NavState, d: DepthSample) -> NavState:
    ar = p.ar
    z = ar.num(d.depth_m)
    if not s.depth_ready:
        return _with(s, depth_ready=True, t_depth_us=d.t_us, depth=z, pn_depth=p.one)
    dt_us = d.t_us - s.t_depth_us
    dm = s.depth_memo     # Pn, 1 / (Pn + 1) and the gain are functions of the interval and Pn alone
    memo = {}
    if dm and dm[0] == dt_us and same(dm[1], s.pn_depth):
        dt, pn, inv_s, gain = dm[2:]
    else:
        dt = seconds(ar, dt_us)
        pn = _grow(p, s.pn_depth, p.c_depth, dt)
        inv_s = reciprocal(p.rt, pn + p.one)
        gain = _gain1(p, pn, inv_s)
        memo = dict(depth_memo=(dt_us, s.pn_depth, dt, pn, inv_s, gain))
    pred = s.depth + s.vd_in * dt
    innov = z - pred
    zn = innov * p.inv_sig_depth
    if zn * zn * inv_s > p.gate_1d and s.depth_rej_run < p.rej_reset:
        return _with(s, t_depth_us=d.t_us, depth=pred, pn_depth=pn, depth_rejected=s.depth_rejected + 1,
                       depth_rej_run=s.depth_rej_run + 1, **memo)
    if s.depth_rej_run >= p.rej_reset:
        return _with(s, t_depth_us=d.t_us, depth=z, pn_depth=p.one, depth_rej_run=0, **memo)
    return _with(s, t_depth_us=d.t_us, depth=pred + gain * innov, pn_depth=gain, depth_rej_run=0, **memo)


def _restart_cov(p: NavParams, cov: tuple, r) -> tuple:
    """The covariance of a position restarted from a fix of variance r: position uncorrelated with the rest."""
    out = list(cov)
    for i in (0, 1):
        for j in range(hz.N_STATES):
            out[hz.IDX[i][j]] = p.ar.zero
        out[hz.IDX[i][i]] = r
    return tuple(out)


def _fix(p: NavParams, s: NavState, f: FixSample) -> NavState:
    ar = p.ar
    n = ar.num
    zn, ze, sig = n(f.north_m), n(f.east_m), n(f.sigma_m)
    r = sig * sig
    if not s.pos_ready:
        if not s.vel_ready:
            return s
        x = (zn, ze, ar.zero, ar.zero, ar.zero, ar.zero)
        cov = _restart_cov(p, p.cov_init, clamp(r, p.var_min, p.pos_var_max))
        return _with(s, pos_ready=True, t_pos_us=s.t_dvl_us, t_fix_us=f.t_us, **_x_fields(p, x, cov),
                       fixes_accepted=s.fixes_accepted + 1, fix_rej_run=0)
    # the newest stored state at or before the measurement time, and the water-velocity displacement since
    # it (for the cross-covariance of now with then)
    past = None
    k_past = 0
    ring = s.ring
    for k in range(len(ring) - 1, -1, -1):
        if ring[k][0] <= f.t_us:
            past = ring[k]
            k_past = k
            break
    if past is None:
        if f.t_us < s.t_pos_us:
            return _with(s, fixes_late=s.fixes_late + 1)
        past = (s.t_pos_us, _x(s), s.cov, s.vn_in, s.ve_in)
        k_past = len(ring)
    if f.t_us > s.t_pos_us:
        s = _predict_pos(p, s, f.t_us)
    t0, x0, cov0, vn0, ve0 = past
    # the stored state predicted forward to the measurement time
    dt0 = seconds(ar, f.t_us - t0)
    k0 = _pos_interval(p, dt0)
    a0 = k0[0]
    en, ee = hz.velocity_error(x0, vn0, ve0)
    xf_n = x0[0] + vn0 * dt0 + en * a0
    xf_e = x0[1] + ve0 * dt0 + ee * a0
    cov_f = hz.predict(cov0, a0, vn0, ve0, _q_diag(p, s, dt0, k0))
    # from the measurement time to now: elapsed time and water-velocity displacement, segment by segment
    t_prev, sn, se = f.t_us, ar.zero, ar.zero
    vn_seg, ve_seg = vn0, ve0
    for k in range(k_past + 1, len(ring)):
        dt_k = seconds(ar, ring[k][0] - t_prev)
        sn, se = sn + vn_seg * dt_k, se + ve_seg * dt_k
        t_prev, vn_seg, ve_seg = ring[k][0], ring[k][3], ring[k][4]
    dt_k = seconds(ar, s.t_pos_us - t_prev)
    sn, se = sn + vn_seg * dt_k, se + ve_seg * dt_k
    a = seconds(ar, s.t_pos_us - f.t_us) * p.m_per_cm
    sn, se = sn * p.m_per_cm, se * p.m_per_cm
    m0, m1 = hz.col(cov_f, 0), hz.col(cov_f, 1)
    c0, c1 = hz.phi_col(m0, a, sn, se), hz.phi_col(m1, a, sn, se)
    x = _x(s)
    x_new, cov, ok = hz.update2(p.rt, x, s.cov, 0, 1, zn - xf_n, ze - xf_e, m0, m1, c0, c1, r,
                                p.gate_fix)
    if not ok and s.fix_rej_run < p.rej_reset:
        return _with(s, fixes_rejected=s.fixes_rejected + 1, fix_rej_run=s.fix_rej_run + 1)
    if not ok:   # the estimate, not the fixes, has left: restart the position from this fix
        x = (zn, ze, s.cn_cms, s.ce_cms, s.sc_pct, s.hb_crad)
        cov = _restart_cov(p, s.cov, clamp(r, p.var_min, p.pos_var_max))
        return _with(s, t_fix_us=f.t_us, **_x_fields(p, x, cov), fix_rej_run=0,
                       fixes_accepted=s.fixes_accepted + 1)
    return _with(s, t_fix_us=f.t_us, **_x_fields(p, x_new, cov), **_hold_back(p, s, x, x_new),
                   fixes_accepted=s.fixes_accepted + 1, fix_rej_run=0)
