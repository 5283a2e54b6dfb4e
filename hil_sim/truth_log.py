"""The bench's 100 Hz record of the plant's true state, preallocated, written as CSV at the end of a run."""
from __future__ import annotations

from pathlib import Path

import numpy as np

TRUTH_COLUMNS = (
    "t_s", "north_m", "east_m", "depth_m", "roll_rad", "pitch_rad", "heading_rad",
    "u_m_s", "v_m_s", "w_m_s", "p_rad_s", "q_rad_s", "r_rad_s",
    "u_water_m_s", "v_water_m_s", "w_water_m_s", "vn_m_s", "ve_m_s", "vd_m_s",
    "rudder_rad", "stern_plane_rad", "propeller_rpm",
)
_SNAPSHOT_FIELDS = TRUTH_COLUMNS[1:]


class TruthLog:
    """Fixed-capacity table of plant snapshots: no allocation per step (rows are preallocated)."""

    def __init__(self, capacity_rows: int):
        self._data = np.zeros((capacity_rows, len(TRUTH_COLUMNS)))
        self._n = 0

    def append(self, snapshot) -> None:
        if self._n >= self._data.shape[0]:
            raise OverflowError("truth log capacity exceeded")
        row = self._data[self._n]
        row[0] = snapshot.t_us * 1e-6
        for i, name in enumerate(_SNAPSHOT_FIELDS, start=1):
            row[i] = getattr(snapshot, name)
        self._n += 1

    def __len__(self) -> int:
        return self._n

    def column(self, name: str) -> np.ndarray:
        return self._data[: self._n, TRUTH_COLUMNS.index(name)]

    def as_dict(self) -> dict[str, np.ndarray]:
        return {name: self.column(name) for name in TRUTH_COLUMNS}

    def write_csv(self, path: Path) -> None:
        np.savetxt(path, self._data[: self._n], delimiter=",", header=",".join(TRUTH_COLUMNS), comments="",
                   fmt="%.7g")

    @classmethod
    def from_csv(cls, path: Path) -> TruthLog:
        """Read a truth.csv written by `write_csv` (by this process or the simulator process) back.
        ValueError names the file when the header is not TRUTH_COLUMNS or a value is not a number."""
        with open(path) as fh:
            header = fh.readline().strip()
            if tuple(header.split(",")) != TRUTH_COLUMNS:
                raise ValueError(f"{path}: header is not the truth log's columns {TRUTH_COLUMNS}")
            try:
                data = np.loadtxt(fh, delimiter=",", ndmin=2)
            except ValueError as exc:
                raise ValueError(f"{path}: {exc}") from exc
        if data.size == 0:
            data = np.zeros((0, len(TRUTH_COLUMNS)))
        if data.shape[1] != len(TRUTH_COLUMNS):
            raise ValueError(f"{path}: {data.shape[1]} columns, expected {len(TRUTH_COLUMNS)}")
        log = cls(len(data))
        log._data[:] = data
        log._n = len(data)
        return log
