"""Campaign plots (when matplotlib is installed): tracks per mission overlaid, and RMS distributions."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from hil_sim.campaign.results import number


def save_track(tracks_dir: Path, case_id: str, track) -> None:
    """Keep a case's 1 Hz track (north, east, depth rows) for the plots."""
    tracks_dir.mkdir(parents=True, exist_ok=True)
    np.save(tracks_dir / f"{case_id}.npy", np.asarray(track, dtype=float))


def write_plots(out_dir: Path, rows: list[dict]) -> list[Path]:
    """PNG files in out_dir/plots; [] when matplotlib is not installed."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    plots = out_dir / "plots"
    plots.mkdir(parents=True, exist_ok=True)
    written = []
    for mission in sorted({r["mission"] for r in rows}):
        fig, (plan, depth) = plt.subplots(1, 2, figsize=(12, 5))
        for r in rows:
            path = out_dir / "tracks" / f"{r['case']}.npy"
            if r["mission"] != mission or not path.exists():
                continue
            north, east, down = np.load(path)
            colour = "tab:blue" if r["bars_pass"] == "True" else "tab:red"
            plan.plot(east, north, color=colour, lw=0.6, alpha=0.5)
            depth.plot(np.arange(len(down)), down, color=colour, lw=0.6, alpha=0.5)
        plan.set_xlabel("east m")
        plan.set_ylabel("north m")
        plan.set_aspect("equal", adjustable="datalim")
        plan.set_title(f"{mission}: tracks (blue pass, red fail)")
        depth.invert_yaxis()
        depth.set_xlabel("time s")
        depth.set_ylabel("depth m")
        name = plots / f"tracks_{Path(mission).stem}.png"
        fig.tight_layout()
        fig.savefig(name, dpi=110)
        plt.close(fig)
        written.append(name)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for ax, column, label in ((axes[0], "worst_settled_xtrack_rms_m", "worst-leg settled cross-track RMS m"),
                              (axes[1], "worst_settled_vtrack_rms_m", "worst-leg settled vertical-track RMS m")):
        values = [v for v in (number(r[column]) for r in rows) if v is not None]
        if values:
            ax.hist(values, bins=min(40, max(5, len(values) // 3)))
        ax.set_xlabel(label)
        ax.set_ylabel("cases")
    fig.tight_layout()
    name = plots / "rms_distribution.png"
    fig.savefig(name, dpi=110)
    plt.close(fig)
    written.append(name)
    return written
