"""The reference mission and a representative frame, for benchmarks and tests.

Waypoints (NED, metres): A (0, 0, 5), B (300, 0, 30), C (300, 300, 40), D (600, 300, 40); legs AB (descends
about 4.8 deg, runs north), BC (runs east, descends slightly), CD (runs north, keeps depth).
The representative NavInput is the scenario start: north 0, east 30 (30 m right of AB, so the heading
guidance is in its proportional mode), depth 1 m, heading 000, surge 1.5 m/s, all rates zero.
"""
from __future__ import annotations

from autopilot.frame import FrameConfig, FrameState, build_frame_config, initial_frame_state
from autopilot.mission import Mission
from autopilot.params import ParamSet
from autopilot.records import NavInput

REFERENCE_WAYPOINTS_NED = ((0.0, 0.0, 5.0), (300.0, 0.0, 30.0), (300.0, 300.0, 40.0), (600.0, 300.0, 40.0))


def reference_mission() -> Mission:
    return Mission.from_points(REFERENCE_WAYPOINTS_NED)


def reference_nav(t_us: int = 0) -> NavInput:
    """The scenario's start state as the autopilot sees it."""
    return NavInput(t_us=t_us, north_m=0.0, east_m=30.0, depth_m=1.0, roll_rad=0.0, pitch_rad=0.0,
                    heading_rad=0.0, u_m_s=1.5, v_m_s=0.0, w_m_s=0.0, p_rad_s=0.0, q_rad_s=0.0, r_rad_s=0.0)


def reference_frame_setup(arith: str = "float", gains="paper_bian_wang") -> tuple[FrameConfig, FrameState, NavInput]:
    """(cfg, state, nav) for the reference mission with default parameters and the given gains."""
    cfg = build_frame_config(reference_mission(), ParamSet.default(), gains, arith=arith)
    return cfg, initial_frame_state(cfg), reference_nav()
