"""Robustness of a designed sliding-mode loop as the firmware runs it: sampled, held and late.

Inside its boundary layer the law is linear, delta = -(k + hb_inv eta / phi h) . x = -K x. The loop analysed is
    continuous plant x_dot = A x + b delta_act, actuator lag delta_act_dot = (delta_c - delta_act) / tau,
    delta_c held over each frame of T seconds (zero-order hold), optionally one frame late (z^-1),
discretised exactly (matrix exponential). Margins are read at the rudder/stern-plane command:
  * gain margin: the range [g_low, g_high] of a loop-gain factor g (u = -g K x) that keeps the sampled loop
    stable (spectral radius < 1); g_low > 0 when the open loop is unstable;
  * phase margin: 180 deg + arg L(e^{j w T}) at each crossing |L| = 1 of L(z) = K (zI - Phi)^-1 Gamma, the
    smallest one.
The model-error tolerance is the largest fraction e such that every corner of the box "each hydrodynamic and
control derivative of the linear model times 1 +- e" (added mass untouched; the quadratic terms' describing-function
gains added after scaling, at the design's amplitudes) keeps the sampled loop stable.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from hil_sim.design.linear_models import diving_model, steering_model

# The derivatives scaled in the model-error box, per subsystem (the same names a model-error campaign scales).
STEERING_DERIVATIVES = ("Yv", "Yr", "Nv", "Nr", "Ydr", "Ndr")
DIVING_DERIVATIVES = ("Zw", "Zq", "Muw", "Muq", "Zds", "Mds")


@dataclass(frozen=True)
class LoopMargins:
    """Margins of one sampled loop (see the module docstring)."""

    delay_frames: int
    spectral_radius: float
    gain_margin_low: float        # loop-gain factor below which the loop goes unstable (0 if none)
    gain_margin_high: float       # ... above which it goes unstable (inf if none up to the search limit)
    phase_margin_deg: float       # smallest over the gain crossings (inf if |L| never crosses 1)
    crossover_rad_s: float | None

    def as_dict(self) -> dict:
        def db(g):
            return None if g <= 0 or not math.isfinite(g) else round(20 * math.log10(g), 2)
        def num(x):
            return round(x, 4) if math.isfinite(x) else None
        return {"delay_frames": self.delay_frames, "spectral_radius": round(self.spectral_radius, 4),
                "stable": self.spectral_radius < 1.0,
                "gain_margin_low": num(self.gain_margin_low), "gain_margin_low_db": db(self.gain_margin_low),
                "gain_margin_high": num(self.gain_margin_high),
                "gain_margin_high_db": db(self.gain_margin_high),
                "phase_margin_deg": (None if not math.isfinite(self.phase_margin_deg)
                                     else round(self.phase_margin_deg, 2)),
                "crossover_rad_s": None if self.crossover_rad_s is None else round(self.crossover_rad_s, 4)}


def expm(m: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring of a Taylor series (small, well-scaled matrices only)."""
    norm = float(np.max(np.sum(np.abs(m), axis=1))) if m.size else 0.0
    squarings = max(0, int(math.ceil(math.log2(norm))) + 1) if norm > 0.5 else 0
    a = m / (2.0 ** squarings)
    result = np.eye(m.shape[0])
    term = np.eye(m.shape[0])
    for i in range(1, 20):
        term = term @ a / i
        result = result + term
    for _ in range(squarings):
        result = result @ result
    return result


def sampled_plant(a: np.ndarray, b: np.ndarray, frame_s: float, actuator_tau_s: float, delay_frames: int):
    """(Phi, Gamma, n_plant): the held, lagged, optionally delayed plant over one frame;
    state [x, delta_act, (u_prev)]."""
    n = a.shape[0]
    ac = np.zeros((n + 1, n + 1))
    ac[:n, :n] = a
    ac[:n, n] = b
    ac[n, n] = -1.0 / actuator_tau_s
    bc = np.zeros(n + 1)
    bc[n] = 1.0 / actuator_tau_s
    big = np.zeros((n + 2, n + 2))
    big[:n + 1, :n + 1] = ac * frame_s
    big[:n + 1, n + 1] = bc * frame_s
    e = expm(big)
    phi, gamma = e[:n + 1, :n + 1], e[:n + 1, n + 1]
    if delay_frames == 0:
        return phi, gamma, n
    if delay_frames != 1:
        raise ValueError("delay_frames must be 0 or 1")
    phi_d = np.zeros((n + 2, n + 2))
    phi_d[:n + 1, :n + 1] = phi
    phi_d[:n + 1, n + 1] = gamma
    gamma_d = np.zeros(n + 2)
    gamma_d[n + 1] = 1.0
    return phi_d, gamma_d, n


def linear_gain(design) -> np.ndarray:
    """K of the law inside its boundary layer: delta = -K x."""
    return np.asarray(design.k, dtype=float) + design.hb_inv * design.eta / design.boundary_layer * np.asarray(design.h)


def _feedback_row(k_vec: np.ndarray, size: int) -> np.ndarray:
    row = np.zeros(size)
    row[:len(k_vec)] = k_vec
    return row


def spectral_radius(phi: np.ndarray, gamma: np.ndarray, k_row: np.ndarray, gain: float = 1.0) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(phi - gain * np.outer(gamma, k_row)))))


def loop_margins(a, b, k_vec, frame_s: float, actuator_tau_s: float, delay_frames: int,
                 gain_limit: float = 100.0) -> LoopMargins:
    """Margins of u = -K x around the sampled plant (A, b) (see the module docstring)."""
    phi, gamma, _n = sampled_plant(a, b, frame_s, actuator_tau_s, delay_frames)
    k_row = _feedback_row(np.asarray(k_vec, dtype=float), phi.shape[0])
    rho1 = spectral_radius(phi, gamma, k_row)
    stable = rho1 < 1.0

    def unstable(g):
        return spectral_radius(phi, gamma, k_row, g) >= 1.0

    def edge(lo, hi):   # lo stable, hi unstable (or the reverse): bisect on the boundary
        lo_state = unstable(lo)
        for _ in range(60):
            mid = math.sqrt(lo * hi) if lo > 0 else 0.5 * (lo + hi)
            if unstable(mid) == lo_state:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    if not stable:
        return LoopMargins(delay_frames, rho1, float("nan"), float("nan"), float("nan"), None)
    g_high = float("inf")
    g = 1.0
    while g < gain_limit:
        g_next = g * 1.1
        if unstable(g_next):
            g_high = edge(g, g_next)
            break
        g = g_next
    g_low = 0.0
    g = 1.0
    while g > 1e-3:
        g_next = g / 1.1
        if unstable(g_next):
            g_low = edge(g, g_next)
            break
        g = g_next
    # phase margin from the frequency response of L(z) = K (zI - Phi)^-1 Gamma
    w = np.linspace(1e-4, math.pi / frame_s * 0.999, 4000)
    eye = np.eye(phi.shape[0])
    mags, phases = [], []
    for wi in w:
        z = np.exp(1j * wi * frame_s)
        val = k_row @ np.linalg.solve(z * eye - phi, gamma)
        mags.append(abs(val))
        phases.append(np.angle(val))
    pm = float("inf")
    wc = None
    for i in range(1, len(w)):
        if (mags[i - 1] - 1.0) * (mags[i] - 1.0) <= 0.0 and mags[i - 1] != mags[i]:
            f = (1.0 - mags[i - 1]) / (mags[i] - mags[i - 1])
            ph = phases[i - 1] + f * (np.angle(np.exp(1j * (phases[i] - phases[i - 1]))))
            margin = abs(math.degrees(math.remainder(ph + math.pi, 2 * math.pi)))
            if margin < pm:
                pm, wc = margin, float(w[i - 1] + f * (w[i] - w[i - 1]))
    return LoopMargins(delay_frames, rho1, g_low, g_high, pm, wc)


def _scaled_vehicle_coeff(vehicle, names, factors):
    coeff = dict(vehicle.coeff)
    for name, f in zip(names, factors):
        coeff[name] = coeff[name] * f
    return coeff


class _CoeffView:
    """The vehicle with a replaced coefficient table, for the linear models (which read only these fields)."""

    def __init__(self, vehicle, coeff):
        self._vehicle = vehicle
        self.coeff = coeff

    def __getattr__(self, name):
        return getattr(self._vehicle, name)


def _stable_under_error(vehicle, u0, model_fn, names, k_vec, frame_s, tau_s, delay_frames, amplitudes,
                        fraction) -> bool:
    for signs in itertools.product((-1.0, 1.0), repeat=len(names)):
        factors = [1.0 + s * fraction for s in signs]
        model = model_fn(_CoeffView(vehicle, _scaled_vehicle_coeff(vehicle, names, factors)), u0, amplitudes)
        phi, gamma, _ = sampled_plant(model.a, model.b, frame_s, tau_s, delay_frames)
        if spectral_radius(phi, gamma, _feedback_row(k_vec, phi.shape[0])) >= 1.0:
            return False
    return True


def model_error_tolerance(vehicle, u0_m_s: float, plane: str, design, frame_s: float, delay_frames: int,
                          amplitudes=None, limit: float = 0.9) -> float:
    """Largest e (<= limit) with the sampled loop stable at every corner of the +-e box of the plane's derivatives."""
    model_fn, names = ((steering_model, STEERING_DERIVATIVES) if plane == "heading"
                       else (diving_model, DIVING_DERIVATIVES))
    k_vec = linear_gain(design)
    args = (vehicle, u0_m_s, model_fn, names, k_vec, frame_s, vehicle.actuator_tau_s, delay_frames, amplitudes)
    if not _stable_under_error(*args, 0.0):
        return 0.0
    if _stable_under_error(*args, limit):
        return limit
    lo, hi = 0.0, limit
    for _ in range(14):
        mid = 0.5 * (lo + hi)
        if _stable_under_error(*args, mid):
            lo = mid
        else:
            hi = mid
    return lo


def robustness_report(vehicle, result, frame_s: float) -> dict:
    """Margins (no delay and one frame of delay) and model-error tolerance of both designed loops."""
    out = {}
    for plane, model, design in (("heading", result.steering, result.heading), ("pitch", result.diving, result.pitch)):
        k_vec = linear_gain(design)
        entry = {"linear_gain_K": [round(float(x), 6) for x in k_vec],
                 "open_loop_eigenvalues": sorted((complex(e) for e in np.linalg.eigvals(model.a)),
                                                 key=lambda c: (c.real, c.imag))}
        entry["open_loop_eigenvalues"] = [[round(e.real, 4), round(e.imag, 4)] for e in entry["open_loop_eigenvalues"]]
        for delay in (0, 1):
            margins = loop_margins(model.a, model.b, k_vec, frame_s, vehicle.actuator_tau_s, delay)
            entry[f"margins_delay{delay}"] = margins.as_dict()
            entry[f"model_error_tolerance_delay{delay}"] = round(
                model_error_tolerance(vehicle, result.u0_m_s, plane, design, frame_s, delay, result.amplitudes), 3)
        out[plane] = entry
    return out
