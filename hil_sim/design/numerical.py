"""Numerical linearisation of the full nonlinear plant at the cruise trim, to cross-check the analytic models.

Central differences of the plant's state derivative about straight, level flight at u0 with the propeller at
its self-propulsion rpm. The result contains everything the analytic model leaves out (the propeller-loading
terms, cross-flow drag's vanishing slope, couplings into roll), so small differences are expected; the test
bounds them.
"""
from __future__ import annotations

import numpy as np

from hil_sim.current import OceanCurrent
from hil_sim.plant import STATE_NAMES, Plant

_STEERING = {"states": ("heading_rad", "v_m_s", "r_rad_s"), "input": "rudder_rad",
             "rates": ("heading_rad", "v_m_s", "r_rad_s")}
_DIVING = {"states": ("pitch_rad", "w_m_s", "q_rad_s"), "input": "stern_plane_rad",
           "rates": ("pitch_rad", "w_m_s", "q_rad_s")}


def _trim(vehicle, u0_m_s: float):
    rpm = vehicle.rpm_for_speed(u0_m_s)
    x0 = [0.0] * len(STATE_NAMES)
    x0[STATE_NAMES.index("u_m_s")] = u0_m_s
    x0[STATE_NAMES.index("propeller_rpm")] = rpm
    commands = [0.0, 0.0, 0.0, 0.0, rpm]
    return x0, commands


def numerical_jacobian(vehicle, u0_m_s: float, spec: dict, eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """(A, b) over spec's states and input, from central differences of the full plant."""
    plant = Plant(vehicle, current=OceanCurrent.none(), dt_s=0.01)
    x0, commands = _trim(vehicle, u0_m_s)
    rows = [STATE_NAMES.index(n) for n in spec["rates"]]
    cols = [STATE_NAMES.index(n) for n in spec["states"]] + [STATE_NAMES.index(spec["input"])]
    jac = np.zeros((len(rows), len(cols)))
    for j, col in enumerate(cols):
        hi, lo = list(x0), list(x0)
        hi[col] += eps
        lo[col] -= eps
        f_hi = plant.state_derivative(hi, commands)
        f_lo = plant.state_derivative(lo, commands)
        for i, row in enumerate(rows):
            jac[i, j] = (f_hi[row] - f_lo[row]) / (2.0 * eps)
    return jac[:, :-1], jac[:, -1]


def linearisation_mismatch(vehicle, design) -> dict[str, float]:
    """Max |numerical - analytic| over the steering and diving A and b at the design speed."""
    u0 = design.u0_m_s
    a_s, b_s = numerical_jacobian(vehicle, u0, _STEERING)
    a_d, b_d = numerical_jacobian(vehicle, u0, _DIVING)
    # analytic steering state [psi, v, r]; diving [theta_I, theta, w, q] -> drop theta_I
    an_s_a, an_s_b = design.steering.a, design.steering.b
    an_d_a, an_d_b = design.diving.a[1:, 1:], design.diving.b[1:]
    return {
        "steering_A": float(np.max(np.abs(a_s - an_s_a))),
        "steering_b": float(np.max(np.abs(b_s - an_s_b))),
        "diving_A": float(np.max(np.abs(a_d - an_d_a))),
        "diving_b": float(np.max(np.abs(b_d - an_d_b))),
    }
