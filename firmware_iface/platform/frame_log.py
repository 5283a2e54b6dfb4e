"""The per-frame record of what the autopilot commanded and reported: frames.csv.

A platform service: the autopilot process writes it in a two-process run and the in-process bench writes
it too, so both use this one class and write exactly the same columns.
"""
from __future__ import annotations

import csv
from pathlib import Path

FRAME_COLUMNS = (
    "t_s", "frame_index", "leg_index", "d1_m", "d2_m", "along_m", "psi0_rad", "theta0_rad",
    "psi_corr_rad", "theta_corr_rad", "psi_com_rad", "theta_com_rad", "psi_crab_rad", "current_n_m_s",
    "current_e_m_s", "sigma_heading", "sigma_pitch",
    "guid_h_mode", "guid_v_mode", "rudder_cmd_rad", "stern_cmd_rad", "rpm_cmd", "reached_index",
    "compute_us",
    # what the laws flew on (the latched NavInput) and the navigation filter's uncertainty and health
    "nav_north_m", "nav_east_m", "nav_depth_m", "nav_heading_rad", "nav_pos_sigma_m", "nav_flags",
)
_INT_COLUMNS = frozenset({"frame_index", "leg_index", "reached_index"})
_NAN = float("nan")
_TEXT_COLUMNS = frozenset({"guid_h_mode", "guid_v_mode"})


class FrameLogFileError(ValueError):
    """A frames.csv that cannot be read back; the message names the file and the line."""


class FrameLog:
    """One row per control frame; columns FRAME_COLUMNS."""

    def __init__(self) -> None:
        self._rows: list[tuple] = []

    def append(self, info, cmd, compute_us: float, t_us: int | None = None, nav=None, estimate=None) -> None:
        """Add the row of one frame: its FrameInfo, its ActuatorCommand and its compute time (µs).

        nav: the NavInput the frame used (its position and heading are logged; NaN without one);
        estimate: the navigation filter's NavEstimate (position 1-sigma and health flags; 0 / 0 without: the
        navigation solution is taken as exact).

        t_us: the time stamp to log (µs); default info.t_us. A real-time HIL autopilot passes the
        simulator's stamp of the sample it used, because its NavInput carries the local receive time.
        """
        t = info.t_us if t_us is None else t_us
        self._rows.append((
            t * 1e-6, info.frame_index, info.leg_index, info.d1_m, info.d2_m, info.along_m,
            info.psi0_rad, info.theta0_rad, info.psi_corr_rad, info.theta_corr_rad, info.psi_com_rad,
            info.theta_com_rad, info.psi_crab_rad, info.current_n_m_s, info.current_e_m_s,
            info.sigma_heading, info.sigma_pitch, info.guid_h_mode, info.guid_v_mode,
            cmd.rudder_rad, cmd.stern_plane_rad, cmd.propeller_rpm, info.reached_index, compute_us,
            *((nav.north_m, nav.east_m, nav.depth_m, nav.heading_rad) if nav is not None else (_NAN,) * 4),
            *((estimate.pos_var_m2 ** 0.5, estimate.flags) if estimate is not None else (0.0, 0)),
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

    @classmethod
    def from_csv(cls, path: Path) -> FrameLog:
        """Read a frames.csv written by `write_csv` back (numbers as float, indices as int, modes as text).
        FrameLogFileError names the file and line of a wrong header or a bad value."""
        log = cls()
        with open(path, newline="") as fh:
            reader = csv.reader(fh)
            header = next(reader, None)
            if tuple(header or ()) != FRAME_COLUMNS:
                raise FrameLogFileError(f"{path}: header is not the frame log's columns {FRAME_COLUMNS}")
            for line_no, row in enumerate(reader, start=2):
                if len(row) != len(FRAME_COLUMNS):
                    raise FrameLogFileError(f"{path}:{line_no}: {len(row)} fields, expected {len(FRAME_COLUMNS)}")
                try:
                    log._rows.append(tuple(_convert(name, text) for name, text in zip(FRAME_COLUMNS, row)))
                except ValueError as exc:
                    raise FrameLogFileError(f"{path}:{line_no}: {exc}") from exc
        return log


def _convert(name: str, text: str):
    if name in _TEXT_COLUMNS:
        return text
    if name in _INT_COLUMNS:
        return int(text)
    return float(text)
