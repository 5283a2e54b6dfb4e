"""The design procedure end to end for one vehicle and cruise speed, with its default choices."""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from hil_sim.design.linear_models import LinearModel, QuadAmplitudes, diving_model, steering_model
from hil_sim.design.sliding_surface import SlidingModeDesign, design_sliding_mode

# Placed closed-loop poles (1/s). One at zero is the sliding mode; the others set the motion on the surface.
# Heading: a double pole near the open-loop yaw mode, as in the paper's design (about -0.46).
# Pitch: slower than heading, well inside the 2 Hz sampling, and not so fast that the planes saturate on a
# change of path angle.
DEFAULT_HEADING_POLES = (0.0, -0.45, -0.5)
DEFAULT_PITCH_POLES = (0.0, -0.25, -0.35, -0.45)
# Switching gains eta (units of sigma per second): the paper's values.
DEFAULT_HEADING_ETA = 0.48
DEFAULT_PITCH_ETA = 0.15
# ... raised, where needed, so that the switching term alone, (h^T b)^-1 eta, can command this fraction of the
# fin's limit: a vehicle with small (h^T b)^-1 (REMUS 100: 0.47) would otherwise reach its surface with a
# few degrees of plane (4 deg at the paper's 0.15) and not hold a steep path angle. Not binding on the NPS AUV.
SWITCH_AUTHORITY = 0.5
DEFAULT_FRAME_PERIOD_S = 0.5
DEFAULT_DISCRETE_POLE = 0.5
# Sensor noise the boundary layer is chosen against (1 sigma, SI): heading 1 deg and pitch 0.2 deg RMS (Xsens
# MTi-300 AHRS datasheet), body rates 0.05 deg/s (its 0.01 deg/s/sqrt(Hz) gyro noise over a 25 Hz band), water
# velocity 0.004 m/s (a survey DVL's 0.2 % +- 0.1 cm/s at 1.5 m/s). The layer is at least NOISE_MULTIPLE times the
# noise this puts on sigma = h.x, so noise alone never drives the law out of its linear band.
DEFAULT_NOISE = {"heading_rad": 0.01745, "pitch_rad": 0.00349, "rate_rad_s": 0.00087, "velocity_m_s": 0.004}
NOISE_MULTIPLE = 3.0
# A pole given as this word is the model's own fastest open-loop pole, left where it is: a vehicle whose heave
# or sway settles in a fraction of a frame (REMUS 100) is not made to move it, only the slow modes are placed.
OPEN_POLE = "open"


@dataclass(frozen=True)
class DesignResult:
    u0_m_s: float
    steering: LinearModel
    diving: LinearModel
    heading: SlidingModeDesign
    pitch: SlidingModeDesign
    amplitudes: QuadAmplitudes | None = None
    heading_poles_asked: tuple = DEFAULT_HEADING_POLES
    pitch_poles_asked: tuple = DEFAULT_PITCH_POLES


def resolve_poles(model: LinearModel, poles) -> tuple[float, ...]:
    """The poles with each OPEN_POLE replaced by the model's fastest (most negative real) open-loop pole."""
    fastest = float(min(np.linalg.eigvals(model.a).real))
    out = []
    for p in poles:
        if isinstance(p, str):
            if p != OPEN_POLE:
                raise ValueError(f"pole {p!r}: a pole is a number or {OPEN_POLE!r}")
            if fastest >= 0.0:
                raise ValueError(f"pole {OPEN_POLE!r}: the {model.name} model has no stable open-loop pole to keep")
            out.append(fastest)
        else:
            out.append(float(p))
    return tuple(out)


def design_autopilot(vehicle, u0_m_s: float, heading_poles=DEFAULT_HEADING_POLES, pitch_poles=DEFAULT_PITCH_POLES,
                     heading_eta: float = DEFAULT_HEADING_ETA, pitch_eta: float = DEFAULT_PITCH_ETA,
                     frame_period_s: float = DEFAULT_FRAME_PERIOD_S, amplitudes: QuadAmplitudes | None = None,
                     heading_discrete_pole: float = DEFAULT_DISCRETE_POLE,
                     pitch_discrete_pole: float = DEFAULT_DISCRETE_POLE, noise=None) -> DesignResult:
    """Linearise at u0 (quadratic terms at `amplitudes`, if given) and design both sliding-mode laws.

    Each eta is at least what gives the switching term SWITCH_AUTHORITY of the fin's limit. Each boundary layer
    is the wider of the sampled-loop layer (discrete pole) and NOISE_MULTIPLE x the sensor
    noise on sigma (`noise`, default DEFAULT_NOISE)."""
    noise = DEFAULT_NOISE if noise is None else noise
    steering = steering_model(vehicle, u0_m_s, amplitudes)
    diving = diving_model(vehicle, u0_m_s, amplitudes)
    heading = _with_authority(steering, resolve_poles(steering, heading_poles), heading_eta, frame_period_s,
                              heading_discrete_pole, vehicle.rudder_max_rad)
    pitch = _with_authority(diving, resolve_poles(diving, pitch_poles), pitch_eta, frame_period_s,
                            pitch_discrete_pole, vehicle.stern_max_rad)
    heading = _noise_floor(heading, (noise["heading_rad"], noise["velocity_m_s"], noise["rate_rad_s"]), frame_period_s)
    pitch = _noise_floor(pitch, (0.0, noise["pitch_rad"], noise["velocity_m_s"], noise["rate_rad_s"]), frame_period_s)
    return DesignResult(u0_m_s, steering, diving, heading, pitch, amplitudes, tuple(heading_poles), tuple(pitch_poles))


def _with_authority(model, poles, eta, frame_period_s, discrete_pole, limit_rad) -> SlidingModeDesign:
    design = design_sliding_mode(model, poles, eta, frame_period_s, discrete_pole)
    needed = SWITCH_AUTHORITY * limit_rad / abs(design.hb_inv)
    if eta >= needed:
        return design
    return design_sliding_mode(model, poles, needed, frame_period_s, discrete_pole)


def sigma_noise(design: SlidingModeDesign, state_sigmas) -> float:
    """1-sigma noise on sigma = h.x from independent noise on each state (theta_I's is taken as 0)."""
    return float(np.sqrt(sum((hi * si) ** 2 for hi, si in zip(design.h, state_sigmas))))


def _noise_floor(design: SlidingModeDesign, state_sigmas, frame_period_s: float) -> SlidingModeDesign:
    floor = NOISE_MULTIPLE * sigma_noise(design, state_sigmas)
    if floor <= design.boundary_layer:
        return design
    return replace(design, boundary_layer=floor)
