"""NAV_LOITER_TIME in a current, closed loop in simulated time (hil_sim.run_inproc), scored from the plant's TRUE
state: once on its circle the vehicle stays within a few metres of it for the loiter time, and the circle does
not drift with the current (it drifted c x T, about 150 m in 1 kn over 300 s, with the old full-rudder circle)."""
import dataclasses
import math

import numpy as np
import pytest

from autopilot.geo import make_origin
from autopilot.loiter import LOITER_RADIUS_FACTOR
from autopilot.mission import Mission, Waypoint
from autopilot.mission_file import format_qgc_wpl
from autopilot.params import ParamSet
from hil_sim.run_inproc import AutopilotSetup, run_inproc
from hil_sim.scenario import KNOT_M_S, load_scenario

pytestmark = pytest.mark.slow

HOME = make_origin(36.80, -121.90, 0.0)
B = (100.0, 0.0, 10.0)
LOITER_S = 300.0
RADIUS_M = LOITER_RADIUS_FACTOR * ParamSet.default()["WP_TURN_R_M"]
JOIN_WITHIN_S = 150.0      # the entry from the centre (measured 101 s in 1 kn across the entry)
HELD_BAND_M = 3.0          # "a few metres" (measured 1.3 m)
CENTRE_TOLERANCE_M = 2.0   # measured 0.4 m


def circle_fit(n, e):
    """Least-squares circle (Kasa): centre and radius."""
    a = np.column_stack([n, e, np.ones_like(n)])
    c = np.linalg.lstsq(a, n * n + e * e, rcond=None)[0]
    cn, ce = c[0] / 2.0, c[1] / 2.0
    return cn, ce, math.sqrt(c[2] + cn * cn + ce * ce)


def test_a_loiter_in_one_knot_across_holds_its_circle_about_the_waypoint(tmp_path):
    path = tmp_path / "loiter.waypoints"
    wps = (Waypoint(0.0, 0.0, 10.0), Waypoint(*B, loiter_s=LOITER_S), Waypoint(100.0, 150.0, 10.0))
    path.write_text(format_qgc_wpl(Mission(waypoints=wps), HOME))
    scenario = dataclasses.replace(load_scenario("paper"), mission_path=path, current_speed_m_s=1.0 * KNOT_M_S,
                                   current_toward_rad=math.radians(90.0), time_limit_s=900.0, start_north_m=0.0,
                                   start_east_m=0.0, start_depth_m=10.0)
    record = run_inproc(scenario, AutopilotSetup())
    assert record.mission_complete                      # the loiter ended after its time and C was reached
    reached = np.asarray(record.frames.column("reached_index"))
    t_frames = np.asarray(record.frames.column("t_s"))
    t_cap = float(t_frames[np.nonzero(reached == 1)[0][0]])
    t_c = float(t_frames[np.nonzero(reached == 2)[0][0]])
    assert t_c - t_cap > LOITER_S                       # it circled for the whole time before going on

    truth = record.truth
    t, n, e, d = (truth.column(c) for c in ("t_s", "north_m", "east_m", "depth_m"))
    window = (t >= t_cap) & (t <= t_cap + LOITER_S)
    t_w, n_w, e_w = t[window], n[window], e[window]
    err = np.hypot(n_w - B[0], e_w - B[1]) - RADIUS_M
    peak = int(np.argmax(np.where(t_w < t_w[0] + 200.0, err, -np.inf)))     # the entry's outward overshoot
    joined = np.nonzero((np.arange(err.size) > peak) & (np.abs(err) <= 1.0))[0]
    assert joined.size, f"never within 1 m of the circle after the entry (overshoot {err[peak]:.1f} m)"
    j = int(joined[0])
    assert t_w[j] - t_cap <= JOIN_WITHIN_S
    held = err[j:]
    assert np.abs(held).max() <= HELD_BAND_M, f"radial error up to {np.abs(held).max():.2f} m on the circle"
    cn, ce, r = circle_fit(n_w[j:], e_w[j:])
    assert math.hypot(cn - B[0], ce - B[1]) <= CENTRE_TOLERANCE_M and abs(r - RADIUS_M) <= HELD_BAND_M
    assert np.abs(d[window][j:] - B[2]).max() <= 0.5
    print(f"joined {t_w[j] - t_cap:.0f} s after capture (entry overshoot {err[peak]:.1f} m); then radial error max "
          f"{np.abs(held).max():.2f} m, rms {np.sqrt((held ** 2).mean()):.2f} m; fitted centre "
          f"{math.hypot(cn - B[0], ce - B[1]):.2f} m from B, radius {r:.2f} m")
