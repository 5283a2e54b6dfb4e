"""REMUS 100 file: Prestero's dimensional coefficients land in the prime system the plant reads."""
import math

import pytest

from hil_sim.vehicle import load_vehicle

R = {2: 0.5 * 1030.0 * 1.33 ** 2}
for _k in (3, 4, 5):
    R[_k] = R[_k - 1] * 1.33

# (prime name, Prestero's dimensional value, power of L in the scale)
PRESTERO = [("Yv", -28.6, 2), ("Yr", 5.22, 3), ("Nv", -24.0, 3), ("Nr", -2.0, 4), ("Ydr", 9.64, 2),
            ("Ndr", -6.15, 3), ("Zw", -28.6, 2), ("Muw", 24.0, 3), ("Mds", -6.15, 3), ("Zds", -9.64, 2),
            ("Yv|v|", -1310.0, 2), ("Nr|r|", -94.0, 5), ("Mq|q|", -188.0, 5), ("Xudot", -0.93, 3),
            ("Yvdot", -35.5, 3), ("Mqdot", -4.88, 5), ("Nvdot", 1.93, 4)]


@pytest.fixture(scope="module")
def remus():
    return load_vehicle("remus100")


@pytest.mark.parametrize("name,value,power", PRESTERO)
def test_prime_coefficient_times_scale_is_prestero_value(remus, name, value, power):
    assert remus.coeff[name] * R[power] == pytest.approx(value, rel=1e-5)


def test_particulars_and_propeller(remus):
    assert remus.mass_kg == pytest.approx(30.48, abs=0.01)
    assert remus.cg_m[2] == 0.0196
    assert remus.steady_speed_m_s(1500.0) == pytest.approx(math.sqrt(3.86 / 1.62), rel=1e-4)
    assert remus.prop_cd0 * R[2] == pytest.approx(1.62, rel=1e-4)
    assert (remus.crossflow_cdy, remus.crossflow_cdz) == (0.0, 0.0)
    assert math.degrees(remus.rudder_max_rad) == pytest.approx(15.0) and remus.rpm_max == 1525.0


def test_every_coefficient_names_its_source(remus):
    assert set(remus.coeff_sources.values()) <= set(remus.sources)
    nonzero = [n for n, v in remus.coeff.items() if v != 0.0]
    assert all("/ r" in remus.coeff_notes[n] or "Kprop" in n for n in nonzero)
