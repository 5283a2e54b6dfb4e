"""The filter's memos (the products of a repeated sensor interval, the gains of a repeated variance) change
no number: a recorded mems flight filtered with them gives what it gives with every memo emptied before
each sample, field by field, in float and in Q16.16 (raw and saturation flag)."""
from dataclasses import fields

import pytest

from autopilot.firmware import Firmware
from autopilot.nav import filter as nf
from hil_sim.bench.timing_nav import record_batches

MEMOS = {"ahrs_dt_us": -1, "ahrs_k": (), "rate_memo": (), "vel_memo": (), "att_memo": (), "hdg_memo": (),
         "depth_memo": (), "pos_dt_us": -1, "pos_k": ()}
NUMBERS = [f.name for f in fields(nf.NavState) if f.name not in MEMOS]


@pytest.fixture(scope="module")
def flight():
    return record_batches(40)


def _key(value):
    """A number as what it is in full: raw and flag for Q16.16, repr otherwise (tuples element-wise)."""
    if isinstance(value, tuple):
        return tuple(_key(v) for v in value)
    if hasattr(value, "raw"):
        return ("q16", value.raw, value.sat)
    return repr(value)


@pytest.mark.slow
@pytest.mark.parametrize("arith", ["float", "fixed"])
def test_memos_give_the_numbers_of_the_full_computation(flight, arith):
    batches, build = flight
    p = Firmware(build(arith), navigation=True)._nav_p
    with_memo = without = nf.initial_nav_state(p)
    hits = 0
    for batch in batches:
        for sample in batch:
            before = with_memo
            with_memo = nf.nav_step(p, with_memo, sample)
            without = nf.nav_step(p, nf._with(without, **MEMOS), sample)
            hits += type(sample).__name__ == "AhrsSample" and with_memo.rate_memo is before.rate_memo
            for name in NUMBERS:
                assert _key(getattr(with_memo, name)) == _key(getattr(without, name)), name
    if arith == "fixed":
        assert hits > 0   # the rate filter settles in Q16.16: the memo is used, not only kept
