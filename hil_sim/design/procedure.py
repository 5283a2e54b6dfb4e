"""The design procedure end to end for one vehicle and cruise speed, with its default choices."""
from __future__ import annotations

from dataclasses import dataclass

from hil_sim.design.linear_models import LinearModel, diving_model, steering_model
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
DEFAULT_FRAME_PERIOD_S = 0.5


@dataclass(frozen=True)
class DesignResult:
    u0_m_s: float
    steering: LinearModel
    diving: LinearModel
    heading: SlidingModeDesign
    pitch: SlidingModeDesign


def design_autopilot(vehicle, u0_m_s: float, heading_poles=DEFAULT_HEADING_POLES, pitch_poles=DEFAULT_PITCH_POLES,
                     heading_eta: float = DEFAULT_HEADING_ETA, pitch_eta: float = DEFAULT_PITCH_ETA,
                     frame_period_s: float = DEFAULT_FRAME_PERIOD_S) -> DesignResult:
    """Linearise at u0 and design both sliding-mode laws."""
    steering = steering_model(vehicle, u0_m_s)
    diving = diving_model(vehicle, u0_m_s)
    heading = design_sliding_mode(steering, heading_poles, heading_eta, frame_period_s)
    pitch = design_sliding_mode(diving, pitch_poles, pitch_eta, frame_period_s)
    return DesignResult(u0_m_s, steering, diving, heading, pitch)
