"""The fast Q16.16 model gives what the plain one (q16_reference.py, the code before the fast paths) gives:
the same raw integers, the same sticky flags and the same refusals, operation by operation and over a
recorded frame + navigation replay (the raw outputs of every frame, compared in full)."""
import math
import operator
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import q16_reference as ref
from autopilot import arith as arith_mod
from autopilot import fixed_point as fp
from autopilot.firmware import Firmware
from hil_sim.bench.timing_nav import record_batches

EDGES = [fp.RAW_MIN, fp.RAW_MIN + 1, -fp.ONE_RAW - 1, -fp.ONE_RAW, -1, 0, 1, fp.ONE_RAW - 1, fp.ONE_RAW,
         fp.RAW_MAX - 1, fp.RAW_MAX]
raws = st.one_of(st.sampled_from(EDGES), st.integers(fp.RAW_MIN, fp.RAW_MAX))
flags = st.booleans()


def pair(raw, sat):
    return fp.Q16_16(raw, sat), ref.Q16_16(raw, sat)


def same(fast, slow):
    """Equal type name, raw and flag (a result) or equal plain value (a comparison, bool, hash)."""
    if isinstance(slow, (ref.Q16_16, ref.Q2_30)):
        return (type(fast).__name__, fast.raw, fast.sat) == (type(slow).__name__, slow.raw, slow.sat)
    return type(fast) is type(slow) and fast == slow


def outcome(fn):
    try:
        return "ok", fn()
    except Exception as exc:  # the refusals are part of the behaviour compared
        return "raised", (type(exc), str(exc))


def assert_same_outcome(fast_fn, slow_fn):
    f, s = outcome(fast_fn), outcome(slow_fn)
    assert f[0] == s[0], (f, s)
    if f[0] == "raised":
        assert f[1] == s[1]
    else:
        assert same(f[1], s[1]), (f[1], s[1])


BINARY = [operator.add, operator.sub, operator.mul, operator.lt, operator.le, operator.gt, operator.ge,
          operator.eq, operator.ne]
UNARY = [operator.neg, abs, operator.pos, bool, hash, repr, lambda x: x.to_float(), lambda x: x.trunc_int()]


@settings(max_examples=400, deadline=None)
@given(raws, flags, raws, flags)
def test_every_binary_operation_gives_the_reference_raw_and_flag(a, sa, b, sb):
    fa, ra = pair(a, sa)
    fb, rb = pair(b, sb)
    for op in BINARY:
        assert_same_outcome(lambda op=op: op(fa, fb), lambda op=op: op(ra, rb))


@settings(max_examples=200, deadline=None)
@given(raws, flags)
def test_every_unary_operation_gives_the_reference(a, sa):
    fa, ra = pair(a, sa)
    for op in UNARY:
        f, s = op(fa), op(ra)
        assert same(f, s) if not isinstance(f, str) else f == s


@settings(max_examples=300, deadline=None)
@given(raws, flags, raws, flags)
def test_projection_on_a_unit_component_gives_the_reference(a, sa, u, su):
    fa, ra = pair(a, sa)
    fu, ru = fp.Q2_30(u, su), ref.Q2_30(u, su)
    assert same(fa * fu, ra * ru)
    assert same(fu * fa, ru * ra)


@pytest.mark.parametrize("raw", [fp.RAW_MAX + 1, fp.RAW_MIN - 1, 1 << 40, -(1 << 40), 12345])
@pytest.mark.parametrize("sat", [False, True, 0, 1])
def test_the_checked_constructor_saturates_and_flags_like_the_reference(raw, sat):
    assert same(fp.Q16_16(raw, sat), ref.Q16_16(raw, sat))
    assert same(fp.Q2_30(raw, sat), ref.Q2_30(raw, sat))


@pytest.mark.parametrize("x", [0.0, -0.0, 1.5, -2.25, 1e-9, -7.62939453125e-06, 32767.99999, 40000.0, -1e12,
                               float("inf"), float("-inf"), 0.70710678, -1.99999999])
def test_conversion_from_float_gives_the_reference(x):
    assert same(fp.Q16_16.from_float(x), ref.Q16_16.from_float(x))
    assert same(fp.Q2_30.from_float(x), ref.Q2_30.from_float(x))


@settings(max_examples=500, deadline=None)
@given(st.one_of(st.floats(allow_nan=False), st.floats(-40000.0, 40000.0),
                 st.integers(-(1 << 32), 1 << 32).map(lambda n: n / 2.0 ** 17),
                 st.sampled_from([32767.99999237060546875, 32767.999992370605, -32768.0, -32768.00000762939453125,
                                  -32768.0000076293945, 32767.999984741211, 5e-324, -5e-324])))
def test_every_float_converts_like_the_reference(x):
    fast = fp.Q16_16.from_float(x)
    if math.isfinite(x) and abs(x) * fp.ONE_RAW == math.inf:
        # the one difference: above 2.7e303 the reference's x * 65536 overflowed and it raised OverflowError;
        # the fast one saturates and flags, as both docstrings say
        assert (fast.raw, fast.sat) == ((fp.RAW_MAX if x > 0 else fp.RAW_MIN), True)
        with pytest.raises(OverflowError):
            ref.Q16_16.from_float(x)
    else:
        assert same(fast, ref.Q16_16.from_float(x))


@pytest.mark.parametrize("other", [1, 1.0, True, None, "1", fp.Q2_30(5)])
@pytest.mark.parametrize("op", BINARY + [operator.truediv, operator.floordiv, operator.mod, operator.pow])
def test_refusals_are_the_reference_refusals(op, other):
    ref_other = ref.Q2_30(5) if isinstance(other, fp.Q2_30) else other
    fa, ra = pair(3 * fp.ONE_RAW, False)
    assert_same_outcome(lambda: op(fa, other), lambda: op(ra, ref_other))
    assert_same_outcome(lambda: op(other, fa), lambda: op(ref_other, ra))


def test_values_stay_immutable():
    x = fp.Q16_16(fp.ONE_RAW) * fp.Q16_16(2 * fp.ONE_RAW)
    for name in ("raw", "sat", "other"):
        with pytest.raises(AttributeError):
            setattr(x, name, 5)


# ---- a recorded frame + navigation replay, in the fast model and in the reference ----------------

REPLAY_FRAMES = 60  # 30 s of the mems flight of `auv-hil bench timing`: every sensor, USBL fixes


@pytest.fixture(scope="module")
def recorded():
    return record_batches(REPLAY_FRAMES)


def replay_trace(batches, build) -> list:
    """Per frame: the repr of the filter's state, its estimate, the frame state, the command and the info."""
    cfg = build("fixed")
    fw = Firmware(cfg, navigation=True)
    period_ns = cfg.frame_period_us * 1000
    trace = []
    for k, batch in enumerate(batches):
        fw.offer_samples(batch)
        release_ns = k * period_ns
        fw.navigation_task(k, release_ns)
        fw.latch_inputs(k, release_ns)
        fw.guidance(k, release_ns)
        fw.control(k, release_ns)
        fw.write_outputs(k, release_ns)
        trace.append(repr((fw.nav_state, fw.nav_estimate, fw.state, fw.output, fw.last_info)))
    return trace, fw


@pytest.fixture
def reference_model(monkeypatch):
    """Every autopilot module's Q16_16 / Q2_30, and the fixed Arith, swapped for the reference's."""
    swap = {id(fp.Q16_16): ref.Q16_16, id(fp.Q2_30): ref.Q2_30}
    for name, module in list(sys.modules.items()):
        if name.startswith("autopilot") and module is not fp:
            for attr, value in list(vars(module).items()):
                if id(value) in swap:
                    monkeypatch.setattr(module, attr, swap[id(value)])
    monkeypatch.setattr(arith_mod, "FIXED", arith_mod._make_arith(
        "fixed", ref.Q16_16.from_float, ref.Q2_30.from_float, ref.Q16_16.to_float, lambda q: q.sat,
        ref.Q16_16.trunc_int))


@pytest.fixture(scope="module")
def fast_trace(recorded):
    return replay_trace(*recorded)


def test_a_recorded_frame_and_navigation_replay_is_raw_for_raw_the_reference(recorded, fast_trace,
                                                                           reference_model):
    fast, fast_fw = fast_trace
    slow, slow_fw = replay_trace(*recorded)
    assert type(slow_fw.nav_state.heading) is ref.Q16_16  # the reference really ran
    assert type(fast_fw.nav_state.heading) is fp.Q16_16
    assert len(set(fast)) == REPLAY_FRAMES  # every frame moved the state
    for k, (f, s) in enumerate(zip(fast, slow)):
        assert f == s, f"frame {k} differs"


# ---- the generic helpers: the same operations as their plain forms (no constant negated per call) ------

def plain_horner(coeffs, x2):
    acc = coeffs[-1]
    for c in coeffs[-2::-1]:
        acc = c + x2 * acc
    return acc


def plain_sin_cos(ar, x):
    """sin_cos_approx as first written: -pi, -pi/2 negated per call, the coefficients sliced per call."""
    neg = False
    if x > ar.half_pi:
        x, neg = ar.pi - x, True
    elif x < -ar.half_pi:
        x, neg = -ar.pi - x, True
    y = x * ar.two_over_pi
    y2 = y * y
    c = plain_horner(ar.cos_coeffs, y2)
    return y * plain_horner(ar.sin_coeffs, y2), (-c if neg else c)


@settings(max_examples=300, deadline=None)
@given(st.integers(-205887, 205887), st.sampled_from(["float", "fixed"]))
def test_sin_cos_asin_wrap_and_sign_give_their_plain_forms(raw, name):
    ar = arith_mod.get_arith(name)
    x = ar.num(raw / fp.ONE_RAW)  # (-pi, pi]
    assert repr(arith_mod.sin_cos_approx(ar, x)) == repr(plain_sin_cos(ar, x))
    small = arith_mod.clamp_sym(x, ar.asin_arg_max)[0]
    assert repr(arith_mod.asin_approx(ar, x)[0]) == repr(small * plain_horner(ar.asin_coeffs, small * small))
    big = x + x + x
    plain_wrap = big - ar.two_pi if big > ar.pi else big + ar.two_pi if big <= -ar.pi else big
    assert repr(arith_mod.wrap_pi(ar, big)) == repr(plain_wrap)
    plain_sign = ar.one if x > ar.zero else -ar.one if x < ar.zero else ar.zero
    assert repr(arith_mod.sign(ar, x)) == repr(plain_sign)
