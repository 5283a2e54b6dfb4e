"""The bench's per-frame record of what the autopilot commanded and reported (for plots and chattering)."""
from __future__ import annotations

import csv
from pathlib import Path

FRAME_COLUMNS = (
    "t_s", "frame_index", "leg_index", "d1_m", "d2_m", "along_m", "psi0_rad", "theta0_rad",
    "psi_corr_rad", "theta_corr_rad", "psi_com_rad", "theta_com_rad", "sigma_heading", "sigma_pitch",
    "guid_h_mode", "guid_v_mode", "rudder_cmd_rad", "stern_cmd_rad", "rpm_cmd", "reached_index",
    "compute_us",
)


class FrameLog:
    """One row per control frame; columns FRAME_COLUMNS."""

    def __init__(self):
        self._rows: list[tuple] = []

    def append(self, info, cmd, compute_us: float) -> None:
        self._rows.append((
            info.t_us * 1e-6, info.frame_index, info.leg_index, info.d1_m, info.d2_m, info.along_m,
            info.psi0_rad, info.theta0_rad, info.psi_corr_rad, info.theta_corr_rad, info.psi_com_rad,
            info.theta_com_rad, info.sigma_heading, info.sigma_pitch, info.guid_h_mode, info.guid_v_mode,
            cmd.rudder_rad, cmd.stern_plane_rad, cmd.propeller_rpm, info.reached_index, compute_us,
        ))

    def __len__(self) -> int:
        return len(self._rows)

    def column(self, name: str) -> list:
        i = FRAME_COLUMNS.index(name)
        return [row[i] for row in self._rows]

    def as_dict(self) -> dict[str, list]:
        return {name: self.column(name) for name in FRAME_COLUMNS}

    def write_csv(self, path: Path) -> None:
        with open(path, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(FRAME_COLUMNS)
            writer.writerows(self._rows)
