"""The navigation filter's NAV_M_* defaults are the design tool's linear models of the NPS AUV at 1.5 m/s."""
import pytest

from autopilot.params import PARAM_DEFS
from hil_sim.design.linear_models import diving_model, steering_model
from hil_sim.vehicle import load_vehicle


def test_model_defaults_are_the_rows_of_the_design_tools_models():
    vehicle = load_vehicle("nps_auv")
    st, dv = steering_model(vehicle, 1.5), diving_model(vehicle, 1.5)
    expected = {
        "NAV_M_VV": st.a[1][1], "NAV_M_VR": st.a[1][2], "NAV_M_VD": st.b[1],
        "NAV_M_RV": st.a[2][1], "NAV_M_RR": st.a[2][2], "NAV_M_RD": st.b[2],
        "NAV_M_WT": dv.a[2][1], "NAV_M_WW": dv.a[2][2], "NAV_M_WQ": dv.a[2][3], "NAV_M_WD": dv.b[2],
        "NAV_M_QT": dv.a[3][1], "NAV_M_QW": dv.a[3][2], "NAV_M_QQ": dv.a[3][3], "NAV_M_QD": dv.b[3],
    }
    for name, value in expected.items():
        assert PARAM_DEFS[name].default == pytest.approx(float(value), rel=1e-8), name
