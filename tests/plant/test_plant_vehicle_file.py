"""The vehicle file: the NPS data as loaded, the mass matrix, and errors that name the bad key."""
from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from hil_sim.vehicle import COEFFICIENT_GROUPS, VEHICLE_DIR, VehicleFileError, load_vehicle
from plant_helpers import nps

NPS_TEXT = (VEHICLE_DIR / "nps_auv.toml").read_text()

# Derived values of the coefficients reference: M = M_RB + M_A, SI, rounded to 0.1.
EXPECTED_DIAGONAL = [6023.3, 9639.9, 23755.3, 4181.3, 50022.3, 20874.1]
EXPECTED_OFF_DIAGONAL = {(0, 4): 332.0, (1, 3): -380.6, (1, 5): -485.3, (5, 1): -485.3, (2, 4): 2749.8,
                         (3, 5): 86.5, (3, 4): 13.6, (4, 5): 13.6}


def test_mass_matrix_matches_the_derived_values():
    mm = nps().mass_matrix
    assert [round(x, 1) for x in np.diag(mm)] == EXPECTED_DIAGONAL
    for (i, j), value in EXPECTED_OFF_DIAGONAL.items():
        assert round(float(mm[i, j]), 1) == value, (i, j)
    assert np.allclose(mm, mm.T)


def test_mass_matrix_inverse_is_built_once_and_is_the_inverse():
    veh = nps()
    assert np.allclose(veh.mass_matrix @ veh.mass_matrix_inv, np.eye(6), atol=1e-12)
    assert len(veh.mass_matrix_inv_flat) == 36
    assert veh.mass_matrix_inv_flat[7] == pytest.approx(float(veh.mass_matrix_inv[1, 1]))
    assert not veh.mass_matrix.flags.writeable


@pytest.mark.parametrize("name, value", [
    ("Xvv", 5.3e-2), ("Yv", -1.0e-1), ("Nr", -1.6e-2), ("Ydr", 2.7e-2), ("Ndr", -1.3e-2), ("Mds", -4.1e-2),
    ("Zds", -7.3e-2), ("Zdb2", -1.3e-2), ("Xqdsn", 2.0e-3), ("Kpn", -5.7e-4), ("Muw", 1.0e-1), ("Xwdb2", 0.5e-2),
])
def test_coefficients_load_by_their_source_names(name, value):
    assert nps().coeff[name] == value
    assert nps().coeff_sources[name] == "hl93"


def test_paper_terms_missing_from_the_nps_data_are_explicit_zeros_with_notes():
    veh = nps()
    paper_only = [n for n, s in veh.coeff_sources.items() if s == "paper"]
    assert set(paper_only) == {"Xuu", "Yr|r|", "Yv|r|", "Yv|v|", "Zq|q|", "Zw|q|", "Zw|w|", "Kdr", "Kp|p|",
                               "Kv|v|", "Mq|q|", "Mw|q|", "Mw|w|", "Nr|r|", "Nv|r|", "Nv|v|"}
    for name in paper_only:
        assert veh.coeff[name] == 0.0
        assert veh.coeff_notes[name]


def test_particulars_actuators_and_propeller_are_in_si():
    veh = nps()
    assert veh.name == "nps_auv"
    assert veh.mass_kg == pytest.approx(53400 / 9.81)
    assert veh.cg_m == (0.0, 0.0, 0.061) and veh.cb_m == (0.0, 0.0, 0.0)
    assert veh.inertia_kg_m2 == (2038.0, 13587.0, 13587.0, -13.58, -13.58, -13.58)
    assert veh.rudder_max_rad == pytest.approx(math.radians(20.0))
    assert veh.stern_max_rad == pytest.approx(math.radians(20.0))
    assert veh.rpm_max == 1500.0 and veh.actuator_tau_s == 0.1
    assert veh.prop_speed_per_rad_s == 0.012
    assert veh.steady_speed_m_s(1500.0) == pytest.approx(1.885, abs=5e-4)
    assert veh.rpm_for_speed(veh.steady_speed_m_s(1234.0)) == pytest.approx(1234.0)


def test_every_known_coefficient_is_in_the_file():
    assert set(nps().coeff) == {n for names in COEFFICIENT_GROUPS.values() for n in names}


def _load_variant(tmp_path: Path, text: str):
    path = tmp_path / "variant.toml"
    path.write_text(text)
    return path, lambda: load_vehicle(path)


# (what is changed, replacement applied to the file text, words the message must contain)
BAD_FILES = [
    ("unknown coefficient", ("Yvdot  = {", 'Yvv = { value = 1.0, source = "hl93" }\nYvdot  = {'), ["'Yvv'", "unknown"]),
    ("coefficient in the wrong group", ("Yvdot  = {", 'Nr = { value = 1.0, source = "hl93" }\nYvdot  = {'),
     ["[coefficients.Y] 'Nr'", "belongs in [coefficients.N]"]),
    ("missing coefficient", (re.compile(r'^Nr +=.*\n', re.M), ""), ["'Nr'", "missing"]),
    ("wrong type", ("Ydr    = { value = 2.7e-2,", 'Ydr    = { value = "0.027",'), ["'value'", "Ydr", "number"]),
    ("boolean value", ("Ydr    = { value = 2.7e-2,", "Ydr    = { value = true,"), ["Ydr", "number"]),
    ("not finite", ("Mds    = { value = -4.1e-2,", "Mds    = { value = nan,"), ["Mds", "finite"]),
    ("infinite", ("length_m = 5.3", "length_m = inf"), ["'length_m'", "finite"]),
    ("unknown source", ('Zds    = { value = -7.3e-2, source = "hl93" }',
                        'Zds    = { value = -7.3e-2, source = "hl94" }'),
     ["Zds", "hl94"]),
    ("unknown section", ("[actuators]", "[actuator_limits]\nx = 1\n[actuators]"), ["'actuator_limits'"]),
    ("missing particular", ("g_m_s2 = 9.81\n", ""), ["'g_m_s2'", "missing"]),
    ("negative length", ("length_m = 5.3", "length_m = -5.3"), ["'length_m'", "> 0"]),
    ("unknown particular", ("g_m_s2 = 9.81", "g_m_s2 = 9.81\ngravity = 9.8"), ["'gravity'"]),
    ("bad vector", ("cg_m = [0.0, 0.0, 0.061]", "cg_m = [0.0, 0.061]"), ["'cg_m'"]),
    ("bad strips", ("strips = 11", "strips = 2"), ["'strips'"]),
    ("extra key in a coefficient", ('Kp     = { value = -1.1e-2, source = "hl93" }',
                                    'Kp     = { value = -1.1e-2, source = "hl93", unit = "-" }'), ["'unit'", "Kp"]),
]


@pytest.mark.parametrize("what, change, words", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_vehicle_files_are_refused_naming_the_key_and_the_file(tmp_path, what, change, words):
    old, new = change
    text = old.sub(new, NPS_TEXT, count=1) if isinstance(old, re.Pattern) else NPS_TEXT.replace(old, new, 1)
    assert text != NPS_TEXT, f"the test's edit did not apply: {what}"
    path, load = _load_variant(tmp_path, text)
    with pytest.raises(VehicleFileError) as info:
        load()
    message = str(info.value)
    assert str(path) in message
    for word in words:
        assert word in message, (word, message)


def test_vehicle_file_error_is_a_value_error():
    assert issubclass(VehicleFileError, ValueError)


def test_a_missing_vehicle_names_the_file_and_the_shipped_ones():
    with pytest.raises(VehicleFileError, match="no_such_boat.toml.*nps_auv"):
        load_vehicle("no_such_boat")


def test_invalid_toml_names_the_file(tmp_path):
    path, load = _load_variant(tmp_path, NPS_TEXT + "\n[[broken\n")
    with pytest.raises(VehicleFileError, match="variant.toml.*TOML"):
        load()


def test_the_shipped_file_is_plain_toml_data():
    data = tomllib.loads(NPS_TEXT)
    assert set(data) == {"vehicle", "sources", "particulars", "crossflow", "propeller", "actuators", "coefficients"}
