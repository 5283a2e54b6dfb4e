"""The parameter table: MAVLink-sized names, sane defaults, and refusals that name the parameter."""
import math

import pytest

from autopilot.params import NAME_MAX_LEN, PAPER_LAW_PARAMS, PARAM_TABLE, ParamError, ParamSet, param_def


def test_every_name_is_unique_short_and_upper_case():
    names = [d.name for d in PARAM_TABLE]
    assert len(names) == len(set(names))
    for n in names:
        assert len(n) <= NAME_MAX_LEN and n == n.upper() and " " not in n


def test_every_parameter_has_unit_range_default_and_description():
    for d in PARAM_TABLE:
        assert d.unit and d.description
        assert d.min <= d.default <= d.max, d.name


@pytest.mark.parametrize("name, value", [
    ("GUID_H_DMAX_M", 5.0), ("GUID_V_DMAX_M", 5.0), ("GUID_H_LIM_DEG", 45.0), ("FRAME_PERIOD_MS", 500),
    ("SPD_CRUISE_M_S", 1.5), ("SMC_RUD_MAX_DEG", 20.0), ("SMC_STN_MAX_DEG", 20.0),
])
def test_defaults_follow_the_paper_and_the_vehicle(name, value):
    assert ParamSet.default()[name] == value


def test_heading_p_mode_can_hold_the_reference_crab_inside_d_max():
    # without the observer's crab angle, the P-mode steady state is |d| = crab / Kp: it must lie inside
    # D_max, or PID is never entered; and the paper's law settings let the integral alone hold the crab
    crab_bc_rad = math.asin(0.7717 * math.sin(math.radians(70.0)) / 1.5)
    for p in (ParamSet.default(), ParamSet.default().with_values(PAPER_LAW_PARAMS)):
        assert p["GUID_H_KP"] * p["GUID_H_DMAX_M"] >= crab_bc_rad * 0.99
    paper_law = ParamSet.default().with_values(PAPER_LAW_PARAMS)
    assert paper_law["GUID_CUR_FF"] == 0
    assert crab_bc_rad < math.radians(paper_law["GUID_H_IMAX_DEG"])


def test_guidance_gain_defaults_are_modest():
    p = ParamSet.default()
    assert 0.03 <= p["GUID_V_KP"] <= 0.06
    assert p["GUID_H_KI"] < p["GUID_H_KP"] / 10 and p["GUID_V_KI"] < p["GUID_V_KP"] / 10


def test_heading_correction_can_never_be_set_beyond_45_degrees():
    with pytest.raises(ParamError, match="GUID_H_LIM_DEG"):
        ParamSet.default().with_value("GUID_H_LIM_DEG", 50.0)


def test_with_value_returns_a_new_set_and_leaves_the_old_one_alone():
    old = ParamSet.default()
    before = old["GUID_H_KP"]
    new = old.with_value("GUID_H_KP", 0.04)
    assert before != 0.04
    assert new["GUID_H_KP"] == 0.04 and old["GUID_H_KP"] == before


@pytest.mark.parametrize("name, value, message", [
    ("GUID_H_KPP", 0.04, "unknown parameter 'GUID_H_KPP'"),
    ("GUID_H_KP", math.nan, "GUID_H_KP: value nan is not finite"),
    ("GUID_H_KP", math.inf, "GUID_H_KP: value inf is not finite"),
    ("GUID_H_KP", -0.1, "GUID_H_KP: value -0.1 rad/m is outside"),
    ("WP_RADIUS_M", 0.5, "WP_RADIUS_M: value 0.5 m is outside"),
    ("SMC_FUNC", 1.5, "SMC_FUNC: value 1.5 must be an integer"),
    ("SMC_FUNC", 3, "SMC_FUNC: value 3.0 enum is outside"),
    ("SPD_KP", "200", "SPD_KP: value must be a number"),
    ("SPD_KP", True, "SPD_KP: value must be a number"),
])
def test_bad_values_are_refused_naming_the_parameter(name, value, message):
    with pytest.raises(ParamError) as exc:
        ParamSet.default().with_value(name, value)
    assert message in str(exc.value)


def test_reading_an_unknown_name_is_an_error_not_a_default():
    with pytest.raises(ParamError, match="GUID_H_KQ"):
        ParamSet.default()["GUID_H_KQ"]


def test_integer_parameters_are_stored_as_integers():
    p = ParamSet.default().with_value("FRAME_PERIOD_MS", 250.0)
    assert p["FRAME_PERIOD_MS"] == 250 and isinstance(p["FRAME_PERIOD_MS"], int)


def test_with_values_applies_several_and_validates_each():
    p = ParamSet.default().with_values({"GUID_H_KP": 0.04, "WP_RADIUS_M": 15.0})
    assert (p["GUID_H_KP"], p["WP_RADIUS_M"]) == (0.04, 15.0)
    with pytest.raises(ParamError, match="WP_RADIUS_M"):
        ParamSet.default().with_values({"GUID_H_KP": 0.04, "WP_RADIUS_M": 500.0})


def test_param_error_is_a_value_error_and_lookup_gives_the_definition():
    assert issubclass(ParamError, ValueError)
    assert param_def("SPD_FF_RPM_MPS").unit == "rpm/(m/s)"
