"""The navigation figure of `auv-hil report`: the estimate the laws flew on against the truth, per run.

Drawn from frames.csv (nav_* columns: the latched estimate and the filter's position sigma) and the 100 Hz
truth at the frames' times. An `ideal` run shows zero error (the laws flew on the truth) and sigma 0.
"""
from __future__ import annotations

import numpy as np

from hil_sim.metrics import wrap_pi


def _errors(run):
    t = np.asarray(run.frames["t_s"], dtype=float)
    tt = np.asarray(run.truth["t_s"], dtype=float)
    idx = np.clip(np.searchsorted(tt, t - 1e-6), 0, len(tt) - 1)
    dn = np.asarray(run.frames["nav_north_m"], dtype=float) - np.asarray(run.truth["north_m"])[idx]
    de = np.asarray(run.frames["nav_east_m"], dtype=float) - np.asarray(run.truth["east_m"])[idx]
    dd = np.asarray(run.frames["nav_depth_m"], dtype=float) - np.asarray(run.truth["depth_m"])[idx]
    dh = np.degrees(wrap_pi(np.asarray(run.frames["nav_heading_rad"], dtype=float)
                            - np.asarray(run.truth["heading_rad"])[idx]))
    return t, dn, de, dd, dh, np.asarray(run.frames["nav_pos_sigma_m"], dtype=float)


def navigation(plt, runs):
    """Per run: north / east error with the filter's ±1 sigma, depth error, heading error."""
    fig, axes = plt.subplots(3, len(runs), figsize=(6.5 * len(runs) + 1, 8.5), sharex="col", layout="constrained",
                             squeeze=False)
    for j, run in enumerate(runs):
        if "nav_north_m" not in run.frames:
            axes[0, j].set_title("no navigation columns in frames.csv")
            continue
        t, dn, de, dd, dh, sigma = _errors(run)
        ax = axes[0, j]
        ax.plot(t, dn, lw=0.9, label="north error")
        ax.plot(t, de, lw=0.9, label="east error")
        if np.any(sigma > 0):
            ax.fill_between(t, -sigma, sigma, color="0.8", label="filter ±1σ (per axis)", zorder=0)
        ax.set_ylabel("estimate − truth (m)")
        ax.set_title(f"{run.metrics.get('scenario', '')}  sensors {run.metrics.get('sensors', 'ideal')}")
        ax.legend(loc="upper right", fontsize=7)
        axes[1, j].plot(t, dd, color="C2", lw=0.9)
        axes[1, j].set_ylabel("depth error (m)")
        axes[2, j].plot(t, dh, color="C3", lw=0.9)
        axes[2, j].set_ylabel("heading error (deg)")
        axes[2, j].set_xlabel("time (s)")
    fig.suptitle("Navigation: the estimate the laws flew on, against the truth")
    return fig
