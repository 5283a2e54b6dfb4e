"""Waypoint sequencing: when the end B of the active leg is captured, make the next leg active.

Capture modes (parameter WP_CAPTURE):
- "sphere": the vehicle is inside the acceptance sphere of radius R around B. Squared distances are
  compared (no sqrt); a per-axis box test first keeps the squares inside the Q16.16 range far from B.
- "plane": the vehicle has passed the plane through B normal to the leg (along-track >= leg length),
  which catches a pass outside the sphere (a current, a large cross-track error).
- "either" (default): whichever comes first.
Waypoint 0 is the start of the first leg and is never "reached"; leg i ends at waypoint i + 1. At most one
waypoint is captured per frame. Capturing the last waypoint sets `mission_complete`: the frame then holds
the extension of the final leg at the final depth, at the cruise speed, and captures nothing more.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from autopilot.arith import Arith
from autopilot.params import WP_CAPTURE_EITHER, WP_CAPTURE_PLANE, WP_CAPTURE_SPHERE
from autopilot.track_geometry import LegGeometry, TrackErrors

CAPTURE_MODES = {"sphere": WP_CAPTURE_SPHERE, "plane": WP_CAPTURE_PLANE, "either": WP_CAPTURE_EITHER}


@dataclass(frozen=True)
class SequencerParams:
    ar: Arith
    radius_m: Any
    radius_sq_m2: Any
    capture: int
    leg_count: int


@dataclass(frozen=True)
class SequencerState:
    leg_index: int
    mission_complete: bool


@dataclass(frozen=True)
class SequencerInfo:
    reached_index: int  # waypoint captured this frame, or -1
    by_sphere: bool
    by_plane: bool


def make_sequencer_params(ar: Arith, radius_m: float, capture, leg_count: int) -> SequencerParams:
    """capture: "sphere" | "plane" | "either" or the WP_CAPTURE number; leg_count >= 1."""
    if isinstance(capture, str):
        if capture not in CAPTURE_MODES:
            raise ValueError(f"unknown capture mode {capture!r}: expected sphere, plane or either")
        mode = CAPTURE_MODES[capture]
    elif capture in CAPTURE_MODES.values():
        mode = capture
    else:
        raise ValueError(f"unknown capture mode {capture!r}: expected sphere, plane or either")
    if not radius_m > 0.0 or leg_count < 1:
        raise ValueError("sequencer: radius_m must be > 0 and leg_count >= 1")
    return SequencerParams(ar=ar, radius_m=ar.num(radius_m), radius_sq_m2=ar.num(radius_m * radius_m),
                           capture=mode, leg_count=leg_count)


def initial_sequencer_state() -> SequencerState:
    return SequencerState(leg_index=0, mission_complete=False)


def inside_sphere(p: SequencerParams, leg: LegGeometry, north_m, east_m, depth_m) -> bool:
    """True when the point is within radius_m of the leg's end B."""
    dn = north_m - leg.b_n
    de = east_m - leg.b_e
    dd = depth_m - leg.b_d
    r = p.radius_m
    if abs(dn) > r or abs(de) > r or abs(dd) > r:
        return False
    return dn * dn + de * de + dd * dd <= p.radius_sq_m2


def sequencer_step(p: SequencerParams, s: SequencerState, leg: LegGeometry, errors: TrackErrors,
                   north_m, east_m, depth_m):
    """Test the active leg's end for capture. Returns (new_state, info)."""
    if s.mission_complete:
        return s, SequencerInfo(reached_index=-1, by_sphere=False, by_plane=False)
    by_sphere = p.capture != WP_CAPTURE_PLANE and inside_sphere(p, leg, north_m, east_m, depth_m)
    by_plane = p.capture != WP_CAPTURE_SPHERE and errors.along_m >= leg.length_m
    if not (by_sphere or by_plane):
        return s, SequencerInfo(reached_index=-1, by_sphere=False, by_plane=False)
    reached = s.leg_index + 1
    if reached >= p.leg_count:
        state = SequencerState(leg_index=s.leg_index, mission_complete=True)
    else:
        state = SequencerState(leg_index=reached, mission_complete=False)
    return state, SequencerInfo(reached_index=reached, by_sphere=by_sphere, by_plane=by_plane)
