"""The parameter microservice: list, read, set; every PARAM_SET answered; refusals are a PARAM_ERROR, then the
old value echoed."""
import math
import struct

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.params import PARAM_TABLE, ParamSet
from firmware_iface.gcs_params import (PARAM_TYPE_INT32, PARAM_TYPE_REAL32, ParamConfig, ParamProtocol,
                                       float32_shortest)
from gcs_helpers import decoded, messages, notes

A = mavlink
N = len(PARAM_TABLE)


def param_set(name, value, ptype=PARAM_TYPE_REAL32):
    return decoded(A.MAVLink_param_set_message(1, 1, name.encode("ascii"), value, ptype))


def read(name="", index=-1):
    return decoded(A.MAVLink_param_request_read_message(1, 1, name.encode("ascii"), index))


def test_a_list_streams_every_parameter_with_its_index_count_and_real32_type():
    proto = ParamProtocol(ParamSet.default(), ParamConfig(list_burst=N))
    out = proto.handle(decoded(A.MAVLink_param_request_list_message(1, 1)), 0)
    assert [m.param_index for m in out] == list(range(N))
    assert {m.param_count for m in out} == {N}
    for m, d in zip(out, PARAM_TABLE):
        assert m.param_id == d.name and len(d.name) <= 16
        assert m.param_type == PARAM_TYPE_REAL32       # integers too (gcs_params: MAVProxy reads by value)
        assert m.param_value == pytest.approx(d.default, rel=1e-6)


def test_a_list_is_paced_in_bursts_and_a_new_request_restarts_it():
    proto = ParamProtocol(ParamSet.default(), ParamConfig(list_burst=10))
    first = proto.handle(decoded(A.MAVLink_param_request_list_message(1, 1)), 0)
    assert len(first) == 10 and proto.streaming
    second = proto.tick(1)
    assert [m.param_index for m in second] == list(range(10, 20))
    restart = proto.handle(decoded(A.MAVLink_param_request_list_message(1, 1)), 2)
    assert restart[0].param_index == 0
    rest = []
    while proto.streaming:
        rest += proto.tick(3)
    assert len(restart) + len(rest) == N


@pytest.mark.parametrize("msg, index", [(read("WP_RADIUS_M"), [p.name for p in PARAM_TABLE].index("WP_RADIUS_M")),
                                        (read(index=0), 0), (read("IGNORED", 3), 3)])
def test_read_by_name_or_by_index(msg, index):
    proto = ParamProtocol(ParamSet.default())
    out = proto.handle(msg, 0)
    assert [m.param_index for m in out] == [index] and out[0].param_id == PARAM_TABLE[index].name


@pytest.mark.parametrize("msg, reason", [(read("NO_SUCH_PARAM"), "unknown_name"), (read(index=N), "unknown_index"),
                                         (read("guid_h_kp"), "unknown_name")])
def test_read_of_an_unknown_parameter_gets_a_note_not_a_phantom_value(msg, reason):
    proto = ParamProtocol(ParamSet.default())
    out = proto.handle(msg, 0)
    assert [m.get_type() for m in messages(out)] == ["PARAM_ERROR"] and "param read refused" in notes(out)[0].text
    assert messages(out)[0].error == A.MAV_PARAM_ERROR_DOES_NOT_EXIST
    assert proto.refused[reason] == 1


def test_an_accepted_set_is_echoed_and_handed_over():
    proto = ParamProtocol(ParamSet.default())
    out = proto.handle(param_set("GUID_H_KP", 0.2), 0)
    assert [(m.param_id, m.param_index) for m in out] == [("GUID_H_KP", 1)]
    assert out[0].param_value == pytest.approx(0.2)
    change = proto.take_change()
    assert change["GUID_H_KP"] == 0.2 and proto.params["GUID_H_KP"] == 0.2
    assert proto.take_change() is None


BYTEWISE_500 = struct.unpack("<f", struct.pack("<i", 500))[0]     # how MAVSDK / QGC send an INT32 500
BYTEWISE_2500 = struct.unpack("<f", struct.pack("<i", 2500))[0]


@pytest.mark.parametrize("wire, ptype", [(BYTEWISE_2500, PARAM_TYPE_INT32), (2500.0, PARAM_TYPE_REAL32)])
def test_an_integer_parameter_is_set_bytewise_as_int32_or_by_value_as_real32(wire, ptype):
    proto = ParamProtocol(ParamSet.default())
    out = proto.handle(param_set("FS_TIMEOUT_MS", wire, ptype), 0)
    assert out[0].param_value == 2500.0 and out[0].param_type == PARAM_TYPE_REAL32
    value = proto.take_change()["FS_TIMEOUT_MS"]
    assert value == 2500 and isinstance(value, int)


def test_the_table_limits_can_be_set_exactly_through_float32():
    proto = ParamProtocol(ParamSet.default())
    proto.handle(param_set("SMC_H_PHI_SCL", 0.01), 0)     # 0.01 as float32 is 0.0099999998
    assert proto.take_change()["SMC_H_PHI_SCL"] == 0.01


def test_setting_the_value_already_in_force_is_echoed_without_a_change():
    proto = ParamProtocol(ParamSet.default())
    in_force = ParamSet.default()["WP_RADIUS_M"]
    out = proto.handle(param_set("WP_RADIUS_M", in_force), 0)
    assert out[0].param_value == in_force and proto.take_change() is None


REFUSED_SETS = [
    # (case, name, value, param_type, reason counted, text in the note)
    ("wrong type UINT8 for a float", "GUID_H_KP", 0.2, A.MAV_PARAM_TYPE_UINT8, "wrong_type", "REAL32"),
    ("wrong type INT32 for a float", "GUID_H_KP", 0.2, PARAM_TYPE_INT32, "wrong_type", "REAL32"),
    ("wrong type REAL64", "FS_TIMEOUT_MS", 2000.0, A.MAV_PARAM_TYPE_REAL64, "wrong_type", "REAL32 or INT32"),
    ("NaN", "GUID_H_KP", math.nan, PARAM_TYPE_REAL32, "not_finite", "not finite"),
    ("+inf", "SPD_KP", math.inf, PARAM_TYPE_REAL32, "not_finite", "not finite"),
    ("above the range", "GUID_H_KP", 5.0, PARAM_TYPE_REAL32, "out_of_range", "outside"),
    ("below the range", "WP_RADIUS_M", 0.5, PARAM_TYPE_REAL32, "out_of_range", "outside"),
    ("fraction for an integer", "SMC_FUNC", 1.5, PARAM_TYPE_REAL32, "not_integer", "integer"),
    ("by-value integer typed INT32", "FRAME_PERIOD_MS", 500.0, PARAM_TYPE_INT32, "out_of_range", "outside"),
    ("bytewise integer typed REAL32", "FRAME_PERIOD_MS", BYTEWISE_500, PARAM_TYPE_REAL32, "out_of_range", "outside"),
]


@pytest.mark.parametrize("case, name, value, ptype, reason, text", REFUSED_SETS, ids=[c[0] for c in REFUSED_SETS])
def test_a_refused_set_is_a_param_error_then_the_old_value_and_changes_nothing(case, name, value, ptype, reason,
                                                                               text):
    params = ParamSet.default()
    proto = ParamProtocol(params)
    out = proto.handle(param_set(name, value, ptype), 0)
    error, echo = messages(out)
    assert (error.get_type(), error.param_id, error.error) == ("PARAM_ERROR", name,
                                                               A.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE)
    assert error.param_index == [d.name for d in PARAM_TABLE].index(name)
    assert echo.get_type() == "PARAM_VALUE" and echo.param_id == name
    assert echo.param_value == pytest.approx(params[name])
    assert text in notes(out)[0].text and name in notes(out)[0].text
    assert proto.params is params and proto.take_change() is None
    assert dict(proto.refused) == {reason: 1}


def test_an_unknown_name_gets_a_note_and_no_parameter_value():
    proto = ParamProtocol(ParamSet.default())
    out = proto.handle(param_set("NO_SUCH_PARAM", 1.0), 0)
    assert [(m.get_type(), m.param_index, m.error) for m in messages(out)] == [
        ("PARAM_ERROR", -1, A.MAV_PARAM_ERROR_DOES_NOT_EXIST)]
    assert "unknown parameter 'NO_SUCH_PARAM'" in notes(out)[0].text
    assert dict(proto.refused) == {"unknown_name": 1}


def test_set_params_from_the_autopilot_broadcasts_only_what_differs():
    proto = ParamProtocol(ParamSet.default())
    out = proto.set_params(ParamSet.default().with_values({"WP_RADIUS_M": 10.0, "SMC_FUNC": 0}))
    assert sorted(m.param_id for m in out) == ["SMC_FUNC", "WP_RADIUS_M"]
    assert proto.take_change() is None


@pytest.mark.parametrize("wire, meant", [(0.10000000149011612, 0.1), (795.7999877929688, 795.8), (500.0, 500.0),
                                         (0.009999999776482582, 0.01), (1e-45, 1e-45), (-2.5, -2.5)])
def test_float32_values_read_as_the_decimal_the_sender_typed(wire, meant):
    assert float32_shortest(wire) == meant


def test_float32_shortest_leaves_non_finite_values_alone():
    assert math.isnan(float32_shortest(math.nan)) and float32_shortest(math.inf) == math.inf
