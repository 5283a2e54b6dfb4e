"""Pole placement with one pole at zero, and the sliding surface from the zero pole's left eigenvector.

For x_dot = A x + b u with state feedback u = -k^T x, closed-loop A_c = A - b k^T. With one pole placed at
zero, the left eigenvector h of A_c for that pole satisfies h^T A_c = 0, so on sigma = h^T x the switching law
u = -k^T x - (h^T b)^-1 eta f(sigma/phi) gives sigma_dot = -eta f(sigma/phi) whatever the state: sigma is driven
to zero, where the remaining placed poles govern the motion (Healey & Lienard 1993).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SlidingModeDesign:
    """A designed law for one subsystem. Vectors are in the state order of the model."""

    poles: tuple[float, ...]
    k: np.ndarray
    h: np.ndarray
    hb_inv: float
    eta: float
    boundary_layer: float


def place_poles_single_input(a: np.ndarray, b: np.ndarray, poles) -> np.ndarray:
    """Ackermann's formula: k with eig(A - b k^T) = poles (real poles; single input)."""
    n = a.shape[0]
    ctrb = np.column_stack([np.linalg.matrix_power(a, i) @ b for i in range(n)])
    if np.linalg.matrix_rank(ctrb) < n:
        raise ValueError("the model is not controllable from this input")
    coeffs = np.poly(np.asarray(poles, dtype=float))
    phi_a = sum(c * np.linalg.matrix_power(a, n - i) for i, c in enumerate(coeffs))
    last_row = np.zeros(n)
    last_row[-1] = 1.0
    return last_row @ np.linalg.solve(ctrb, phi_a)


def zero_pole_left_eigenvector(a_closed: np.ndarray, normalise_index: int) -> np.ndarray:
    """h with h^T A_c = 0, scaled so that h[normalise_index] = 1 (the paper's form: r or q coefficient 1)."""
    values, vectors = np.linalg.eig(a_closed.T)
    idx = int(np.argmin(np.abs(values)))
    h = np.real(vectors[:, idx])
    return h / h[normalise_index]


def boundary_layer_for_sampling(eta: float, frame_period_s: float, discrete_pole: float = 0.5) -> float:
    """Width phi of the sat/tanh boundary layer that a sampled law can actually realise.

    Inside the layer sigma_dot = -(eta/phi) sigma; held over a frame of T seconds the sampled loop is
    sigma_{k+1} = (1 - eta T / phi) sigma_k, which rings or diverges when eta T / phi >= 1. Choosing the discrete
    pole z (0 < z < 1) gives phi = eta T / (1 - z).
    """
    if not 0.0 <= discrete_pole < 1.0:
        raise ValueError("discrete_pole must be in [0, 1)")
    return eta * frame_period_s / (1.0 - discrete_pole)


def design_sliding_mode(model, poles, eta: float, frame_period_s: float, discrete_pole: float = 0.5,
                        normalise_index: int | None = None) -> SlidingModeDesign:
    """Place `poles` (one must be zero), derive h, k, (h^T b)^-1 and the boundary layer."""
    poles = tuple(float(p) for p in poles)
    if min(abs(p) for p in poles) != 0.0:
        raise ValueError("one pole must be placed at zero (the sliding mode)")
    k = place_poles_single_input(model.a, model.b, poles)
    a_closed = model.a - np.outer(model.b, k)
    if normalise_index is None:
        normalise_index = len(poles) - 1
    h = zero_pole_left_eigenvector(a_closed, normalise_index)
    hb = float(h @ model.b)
    if hb == 0.0:
        raise ValueError("h^T b is zero: the surface is not reachable from this input")
    return SlidingModeDesign(poles, k, h, 1.0 / hb, eta,
                             boundary_layer_for_sampling(eta, frame_period_s, discrete_pole))
