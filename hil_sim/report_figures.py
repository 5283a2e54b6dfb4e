"""The report's figures, in the manner of the paper's Figs. 4-10, plus track errors and actuators.

Every figure is `draw(plt, runs) -> Figure` over one or more loaded runs (hil_sim.report.RunData); runs are
overlaid solid, dashed, ... in that order, as the paper overlays the runs without and with current.
matplotlib is an optional extra: it is imported only by `load_pyplot`, with the Agg backend (no display).
Degrees appear here, at the edge; the data stay in SI radians and metres.
"""
from __future__ import annotations

import math

import numpy as np

from hil_sim.metrics import SETTLE_AFTER_S
from hil_sim.report import (
    INSTALL_HINT, ReportError, along_path_m, expected_crab_deg, leg_errors, near_deg, planned_along_m,
    reached_times, unwrap_deg,
)

DPI = 120
LINESTYLES = ("-", "--", ":", "-.")
COLORS = ("C0", "C3", "C2", "C4", "C1", "C5")
PLANNED = {"color": "0.55", "lw": 5.0, "alpha": 0.35, "solid_capstyle": "round", "zorder": 1}
KNOT_M_S = 1852.0 / 3600.0


def load_pyplot():
    """matplotlib.pyplot on the Agg backend; ReportError(INSTALL_HINT) when matplotlib is not installed."""
    try:
        import matplotlib
        matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt
    except ImportError:
        raise ReportError(INSTALL_HINT) from None
    plt.rcParams.update({"axes.grid": True, "grid.alpha": 0.3, "legend.fontsize": 8, "legend.framealpha": 0.85,
                         "axes.titlesize": 11, "figure.titlesize": 13})
    return plt


def _style(i: int) -> dict:
    return {"color": COLORS[i % len(COLORS)], "ls": LINESTYLES[i % len(LINESTYLES)]}


def _rad2deg(x) -> np.ndarray:
    return np.degrees(np.asarray(x, dtype=float))


def _outward_offsets(xy: np.ndarray, points: float = 16.0) -> list[tuple[float, float]]:
    """Label offset (points) for each vertex of a polyline, pointing away from its neighbouring legs,
    so a waypoint's label does not sit on the track through it."""
    out = []
    for i in range(len(xy)):
        pull = np.zeros(2)
        for j in (i - 1, i + 1):
            if 0 <= j < len(xy):
                step = xy[j] - xy[i]
                norm = float(np.hypot(*step))
                pull += step / norm if norm > 0 else 0.0
        norm = float(np.hypot(*pull))
        away = -pull / norm if norm > 1e-9 else np.array([1.0, 1.0]) / math.sqrt(2.0)
        out.append((points * away[0], points * away[1]))
    return out


def _label_waypoint(ax, xy, text, offset):
    ax.annotate(text, xy, xytext=offset, textcoords="offset points", fontsize=10, fontweight="bold",
                ha="left" if offset[0] > 1 else ("right" if offset[0] < -1 else "center"),
                va="bottom" if offset[1] > 1 else ("top" if offset[1] < -1 else "center"), zorder=6,
                bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.8})


def _mark_waypoints_2d(ax, waypoints_ned, names, radius_m=None):
    ax.plot(waypoints_ned[:, 1], waypoints_ned[:, 0], **PLANNED, label="planned legs")
    offsets = _outward_offsets(waypoints_ned[:, [1, 0]])
    for (n, e, d), name, offset in zip(waypoints_ned, names, offsets):
        ax.plot(e, n, "o", color="k", ms=6, zorder=5)
        _label_waypoint(ax, (e, n), f"{name}  {d:.0f} m deep", offset)
        if radius_m:
            ax.add_patch(_circle(e, n, radius_m))


def _circle(e, n, radius_m):
    from matplotlib.patches import Circle
    return Circle((e, n), radius_m, fill=False, ls=":", lw=0.8, color="0.4", zorder=2)


def _mark_reached(ax, run, style, label_top: bool):
    """Thin vertical lines at the times the scorecard saw each waypoint reached."""
    for name, t_s in reached_times(run):
        ax.axvline(t_s, color=style["color"], ls=style["ls"], lw=0.8, alpha=0.5, zorder=1)
        if label_top:
            ax.annotate(name, (t_s, 1.0), xycoords=("data", "axes fraction"), xytext=(2, -12),
                        textcoords="offset points", fontsize=9, color=style["color"], fontweight="bold")


def _current_note(run) -> str:
    if run.current_speed_m_s <= 0:
        return "no current"
    c = run.metrics["current"]
    return f"current {c['speed_m_s'] / KNOT_M_S:.1f} kn toward {c['toward_deg']:03.0f}°"


def _run_label(run) -> str:
    return f"{run.label} ({_current_note(run)})"


# ------------------------------------------------------------------------------------ Figs. 4-6: tracks

def horizontal_track(plt, runs):
    fig, ax = plt.subplots(figsize=(8.5, 7.5), layout="constrained")
    first = runs[0]
    radius = first.params["WP_RADIUS_M"] if "WP_RADIUS_M" in first.params else None
    _mark_waypoints_2d(ax, first.waypoints_ned, first.waypoint_names, radius)
    for i, run in enumerate(runs):
        st = _style(i)
        ax.plot(run.truth["east_m"], run.truth["north_m"], lw=1.6, **st, label=_run_label(run), zorder=3)
        ax.plot(run.truth["east_m"][0], run.truth["north_m"][0], marker="^", mfc="none", mec=st["color"],
                ms=9 + 3 * i, mew=1.5, zorder=4)
    ax.annotate("start", (first.truth["east_m"][0], first.truth["north_m"][0]), xytext=(8, -12),
                textcoords="offset points", fontsize=9)
    if radius:
        ax.plot([], [], ls=":", color="0.4", lw=0.8, label=f"capture radius {radius:.0f} m")
    for i, run in enumerate(runs):
        if run.current_speed_m_s > 0:
            _current_arrow(ax, run, _style(i)["color"], slot=i)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title("Horizontal track (true position, north up)")
    ax.legend(loc="lower right")
    return fig


def _current_arrow(ax, run, color, slot):
    toward = math.radians(run.metrics["current"]["toward_deg"])
    x0, y0 = 0.06, 0.90 - 0.12 * slot
    ax.annotate("", xy=(x0 + 0.07 * math.sin(toward), y0 + 0.07 * math.cos(toward)), xytext=(x0, y0),
                xycoords="axes fraction", arrowprops={"arrowstyle": "-|>", "color": color, "lw": 2})
    ax.annotate(_current_note(run), (x0 + 0.04, y0 + 0.03), xycoords="axes fraction", fontsize=9, color=color,
                va="center")


def vertical_track(plt, runs):
    fig, ax = plt.subplots(figsize=(10, 5), layout="constrained")
    first = runs[0]
    s_wp = planned_along_m(first.waypoints_ned)
    ax.plot(s_wp, first.waypoints_ned[:, 2], **PLANNED, label="planned legs")
    depth_wp = first.waypoints_ned[:, 2]
    # Offsets worked out on axis-normalised coordinates (depth drawn downward), as the eye sees them.
    shown = np.column_stack([s_wp / (np.ptp(s_wp) or 1.0), -depth_wp / (np.ptp(depth_wp) or 1.0) * 0.5])
    for s, d, name, offset in zip(s_wp, depth_wp, first.waypoint_names, _outward_offsets(shown)):
        ax.plot(s, d, "o", color="k", ms=6, zorder=5)
        _label_waypoint(ax, (s, d), f"{name}  {d:.0f} m", offset)
    for i, run in enumerate(runs):
        ax.plot(along_path_m(run), run.truth["depth_m"], lw=1.6, **_style(i), label=_run_label(run), zorder=3)
    ax.invert_yaxis()
    ax.margins(x=0.1, y=0.15)
    ax.set_xlabel("distance along the planned path, horizontal (m)")
    ax.set_ylabel("depth (m)")
    ax.set_title("Vertical track: depth along the planned path (vertical scale exaggerated; "
                 "gaps where a waypoint was captured)")
    ax.legend(loc="upper right")
    return fig


def track_3d(plt, runs, elev_deg=15.0, azim_deg=-35.0):
    fig = plt.figure(figsize=(10, 8), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    first = runs[0]
    wp = first.waypoints_ned
    east = np.concatenate([wp[:, 1]] + [r.truth["east_m"] for r in runs])
    north = np.concatenate([wp[:, 0]] + [r.truth["north_m"] for r in runs])
    depth = np.concatenate([wp[:, 2]] + [r.truth["depth_m"] for r in runs] + [[0.0]])
    floor_m = float(depth.max()) * 1.05 or 1.0
    # Shadows on the floor and drop lines make the depth readable in a still picture.
    ax.plot(wp[:, 1], wp[:, 0], np.full(len(wp), floor_m), color="0.7", lw=1, ls="-")
    for i, run in enumerate(runs):
        ax.plot(run.truth["east_m"], run.truth["north_m"], np.full(len(run.truth["t_s"]), floor_m),
                color=_style(i)["color"], lw=0.9, alpha=0.45)
    ax.plot(wp[:, 1], wp[:, 0], wp[:, 2], color="0.55", lw=4, alpha=0.4, label="planned legs")
    for (n, e, d), name in zip(wp, first.waypoint_names):
        ax.plot([e, e], [n, n], [d, floor_m], color="0.5", lw=0.8, ls=":")
        ax.scatter([e], [n], [d], color="k", s=25, depthshade=False)
        ax.text(e, n, d - 0.04 * floor_m, f"  {name} {d:.0f} m", fontsize=10, fontweight="bold")
    for i, run in enumerate(runs):
        st = _style(i)
        ax.plot(run.truth["east_m"], run.truth["north_m"], run.truth["depth_m"], lw=1.6, color=st["color"],
                ls=st["ls"], label=_run_label(run))
    span_e, span_n = np.ptp(east) or 1.0, np.ptp(north) or 1.0
    box_d = 0.45 * max(span_e, span_n)
    ax.set_box_aspect((span_e, span_n, box_d))
    ax.set_zlim(floor_m, 0.0)  # depth grows downward
    ax.view_init(elev=elev_deg, azim=azim_deg)
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_zlabel(f"depth (m), ×{box_d / floor_m:.0f} vertical")
    ax.set_title("3D track (north and east to scale, depth exaggerated; floor: horizontal shadow)")
    ax.legend(loc="upper left")
    return fig


# ------------------------------------------------------------------------------- Figs. 7-10: responses

def _response(plt, runs, angle_col, com_col, ref_col, corr_col, limit_param, what, expected=None, feedforward_col=None):
    """Angle with its command and the leg reference (top); the correction ref − com with the guidance's limit
    (bottom). With `feedforward_col` (the heading's crab angle from the current observer) the correction is
    the guidance's own part minus it, and the guidance's part is drawn thin beside it."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(14, 8), sharex=True, layout="constrained",
                                      height_ratios=(3, 2))
    sym, ref_name = what
    for i, run in enumerate(runs):
        st = _style(i)
        angle = unwrap_deg(run.truth[angle_col])
        t_f = run.frames["t_s"]
        angle_at_frames = np.interp(t_f, run.truth["t_s"], angle)
        top.plot(run.truth["t_s"], angle, lw=1.6, **st, label=f"{sym} {run.label}")
        top.step(t_f, near_deg(run.frames[com_col], angle_at_frames), where="post", lw=0.8, alpha=0.8,
                 color=st["color"], ls=st["ls"], marker=".", ms=2, label=f"{sym}_com {run.label}")
        top.step(t_f, near_deg(run.frames[ref_col], angle_at_frames), where="post", lw=1.2, color="k",
                 ls=st["ls"], alpha=0.7, label=f"{ref_name} {run.label}")
        corr = np.asarray(run.frames[corr_col], dtype=float)
        ff = None if feedforward_col is None else np.asarray(run.frames[feedforward_col], dtype=float)
        if ff is not None and np.any(ff != 0.0):
            bottom.step(t_f, _rad2deg(corr - ff), where="post", lw=1.3, **st,
                        label=f"{ref_name.split()[0]} − {sym}_com = {sym}' − crab, {run.label}")
            bottom.step(t_f, _rad2deg(corr), where="post", lw=0.7, alpha=0.7, color=st["color"], ls=":",
                        label=f"{sym}' of the guidance law, {run.label}")
        else:
            bottom.step(t_f, _rad2deg(corr), where="post", lw=1.3, **st,
                        label=f"{sym}' commanded, {run.label}")
        _mark_reached(top, run, st, label_top=True)
        _mark_reached(bottom, run, st, label_top=False)
        if expected is not None and run.current_speed_m_s > 0:
            for span, crab in zip(run.legs, expected(run)):
                if crab is not None:
                    bottom.hlines(crab, span.t_start_s, span.t_end_s, color=st["color"], lw=3, alpha=0.45,
                                  ls=(0, (1, 1)))
            bottom.plot([], [], color=st["color"], lw=3, alpha=0.45, ls=(0, (1, 1)),
                        label=f"expected steady correction (crab angle), {run.label}")
    limit = runs[0].params[limit_param] if limit_param in runs[0].params else None
    if limit is not None:
        for sign in (1, -1):
            bottom.axhline(sign * limit, color="0.3", lw=0.8, ls="-.")
        bottom.plot([], [], color="0.3", lw=0.8, ls="-.", label=f"limit ±{limit:.0f}° ({limit_param})")
    top.set_ylabel(f"{sym} (deg)")
    bottom.set_ylabel(f"{sym}0 − {sym}_com (deg)")
    bottom.set_xlabel("time (s); thin vertical lines: waypoint reached")
    top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    bottom.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig, top, bottom


def heading_response(plt, runs):
    fig, top, bottom = _response(plt, runs, "heading_rad", "psi_com_rad", "psi0_rad", "psi_corr_rad",
                                 "GUID_H_LIM_DEG", ("ψ", "ψ0 leg course"), expected=expected_crab_deg,
                                 feedforward_col="psi_crab_rad")
    top.set_title("Heading response ψ (true) with its command ψ_com and the leg course ψ0")
    bottom.set_title("Heading correction ψ0 − ψ_com; in a current it settles near the crab angle "
                     "asin(Vc·sin(β−χ)/U), from the current observer's crab\n(or, with GUID_CUR_FF = 0, from the "
                     "guidance integral). Vc, β current speed and direction; χ leg course; U cruise speed;"
                     " the limit applies to ψ'", fontsize=10)
    return fig


def pitch_response(plt, runs):
    fig, top, bottom = _response(plt, runs, "pitch_rad", "theta_com_rad", "theta0_rad", "theta_corr_rad",
                                 "GUID_V_LIM_DEG", ("θ", "θ0 path angle"))
    top.set_title("Pitch response θ (true, + nose up) with its command θ_com and the leg path angle θ0")
    bottom.set_title("Pitch correction θ' from the vertical track-keeping guidance")
    return fig


# ----------------------------------------------------------------------------- track errors per leg

RMS_BAR_M = 0.5  # DESIGN.md quality bar: settled cross-track and vertical RMS <= 0.5 m on every leg


def _error_figure(plt, runs, key, sym, meaning, dmax_param, rms_key):
    """Whole leg on top (one y-scale for all legs); the settled part below, each leg on its own y-scale
    with the 0.5 m band of the quality bar drawn, so a small settled error stays readable."""
    n_legs = max(len(r.legs) for r in runs)
    fig, axes = plt.subplots(2, n_legs, figsize=(max(8.0, 4.4 * n_legs + 1), 7.5), layout="constrained", squeeze=False)
    for k in range(1, n_legs):
        axes[0, k].sharey(axes[0, 0])
    errors = [leg_errors(r) for r in runs]
    for k in range(n_legs):
        full, zoom = axes[0, k], axes[1, k]
        t_end, zmax = SETTLE_AFTER_S + 1.0, 1.2 * RMS_BAR_M
        for i, (run, legs) in enumerate(zip(runs, errors)):
            if k >= len(legs):
                continue
            st, leg = _style(i), legs[k]
            rms = run.metrics["legs"][k][rms_key]
            rms_text = "–" if rms is None else f"{rms:.2f} m"
            full.plot(leg["t_leg_s"], leg[key], lw=1.4, **st, label=run.label)
            settled = leg["settled"]
            zoom.plot(leg["t_leg_s"][settled], leg[key][settled], lw=1.3, **st,
                      label=f"{run.label}: settled RMS {rms_text}")
            if np.any(settled):
                zmax = max(zmax, 1.15 * float(np.max(np.abs(leg[key][settled]))))
            if len(leg["t_leg_s"]):
                t_end = max(t_end, float(leg["t_leg_s"][-1]))
        name = next(legs[k]["name"] for legs in errors if k < len(legs))
        full.axvspan(SETTLE_AFTER_S, t_end, color="0.85", alpha=0.5, zorder=0)
        if dmax_param in runs[0].params:
            dmax = runs[0].params[dmax_param]
            for sign in (1, -1):
                full.axhline(sign * dmax, color="0.3", lw=0.8, ls="-.")
            full.plot([], [], color="0.3", lw=0.8, ls="-.", label=f"±{dmax:g} m: P outside, PID inside")
        zoom.axhspan(-RMS_BAR_M, RMS_BAR_M, color="C2", alpha=0.12, zorder=0, label=f"±{RMS_BAR_M} m (RMS bar)")
        for ax in (full, zoom):
            ax.axhline(0.0, color="k", lw=0.6)
        zoom.set_ylim(-zmax, zmax)
        zoom.set_xlim(SETTLE_AFTER_S, t_end)
        full.set_title(f"leg {name}: whole leg")
        zoom.set_title(f"leg {name}: settled part (≥ {SETTLE_AFTER_S:.0f} s), own scale")
        zoom.set_xlabel("time since the leg began (s)")
        if k == 0:
            full.legend(loc="upper right")
        zoom.legend(loc="upper right")
    axes[0, 0].set_ylabel(f"{sym} (m)")
    axes[1, 0].set_ylabel(f"{sym} (m)")
    fig.suptitle(f"{sym}: {meaning}, from the true position\n(shaded: the settled part that metrics.json scores)",
                 fontsize=12)
    return fig


def errors_d1(plt, runs):
    return _error_figure(plt, runs, "d1_m", "d1", "cross-track error, + right of the leg", "GUID_H_DMAX_M",
                         "settled_xtrack_rms_m")


def errors_d2(plt, runs):
    return _error_figure(plt, runs, "d2_m", "d2", "vertical track error, + above the leg", "GUID_V_DMAX_M",
                         "settled_vtrack_rms_m")


# ----------------------------------------------------------------------------------------- actuators

ACTUATORS = (
    ("rudder_cmd_rad", "rudder_rad", "rudder δr (deg)", "SMC_RUD_MAX_DEG", True),
    ("stern_cmd_rad", "stern_plane_rad", "stern plane δs (deg)", "SMC_STN_MAX_DEG", True),
    ("rpm_cmd", "propeller_rpm", "propeller (rpm)", "SPD_RPM_MAX", False),
)


def actuators(plt, runs):
    fig, axes = plt.subplots(3, len(runs), figsize=(6.5 * len(runs) + 1, 8.5), sharex="col", sharey="row",
                             layout="constrained", squeeze=False)
    for j, run in enumerate(runs):
        for row, (cmd_col, act_col, ylabel, limit_param, angle) in enumerate(ACTUATORS):
            ax = axes[row, j]
            conv = _rad2deg if angle else (lambda x: np.asarray(x, dtype=float))
            # Actual drawn wide and pale under the thin command, so both show where they coincide.
            ax.plot(run.truth["t_s"], conv(run.truth[act_col]), color="C0", lw=3.0, alpha=0.45,
                    label="actual (plant, 100 Hz)", zorder=2)
            ax.step(run.frames["t_s"], conv(run.frames[cmd_col]), where="post", color="C1", lw=0.9,
                    label="commanded (2 Hz frames)", zorder=3)
            if limit_param in run.params:
                lim = run.params[limit_param]
                for sign in ((1, -1) if angle else (1,)):
                    ax.axhline(sign * lim, color="0.3", lw=0.8, ls="-.")
                ax.plot([], [], color="0.3", lw=0.8, ls="-.", label=f"limit ({limit_param} = {lim:g})")
            _mark_reached(ax, run, {"color": "0.4", "ls": ":"}, label_top=row == 0)
            if j == 0:
                ax.set_ylabel(ylabel)
            if row == 0:
                ax.set_title(_run_label(run))
            if row == len(ACTUATORS) - 1:
                ax.set_xlabel("time (s)")
            ax.legend(loc="lower right", fontsize=7)
    fig.suptitle("Actuators: commanded vs actual")
    return fig


def _navigation_figure(plt, runs):
    from hil_sim.report_navigation import navigation
    return navigation(plt, runs)


FIGURES = (
    ("fig4_horizontal_track.png", "Fig. 4 style: horizontal track through the waypoints", horizontal_track),
    ("fig5_vertical_track.png", "Fig. 5 style: vertical track, depth along the planned path", vertical_track),
    ("fig6_track_3d.png", "Fig. 6 style: 3D track", track_3d),
    ("fig7_8_heading.png", "Figs. 7-8 style: heading response, command, leg course and ψ'", heading_response),
    ("fig9_10_pitch.png", "Figs. 9-10 style: pitch response, command, path angle and θ'", pitch_response),
    ("errors_d1_per_leg.png", "Cross-track error d1 per leg", errors_d1),
    ("errors_d2_per_leg.png", "Vertical track error d2 per leg", errors_d2),
    ("actuators.png", "Actuators: rudder, stern plane and propeller, commanded vs actual", actuators),
    ("navigation.png", "Navigation: estimate minus truth (position with the filter's sigma, depth, heading)",
     _navigation_figure),
)
