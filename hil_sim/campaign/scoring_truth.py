"""The part of the truth log that scoring reads, recorded straight from the plant's state vector.

metrics.score_tracking reads t_s, north, east, depth, pitch and heading of the 100 Hz truth; a campaign
keeps only those (6 of 22 columns) and skips building a PlantSnapshot per step. The values are the same
floats a TruthLog holds (heading is wrapped by the RK4 step exactly as the snapshot wraps it), so the
scores are bit-identical to `auv-hil run`'s (tests/campaign/test_scoring_truth.py).
"""
from __future__ import annotations

import numpy as np

SCORED_COLUMNS = ("t_s", "north_m", "east_m", "depth_m", "pitch_rad", "heading_rad")
_STATE_INDEX = (6, 7, 8, 10, 11)      # north, east, depth, pitch, heading in Plant.STATE_NAMES order


class ScoringTruthLog:
    """Rows of (t_s, north, east, depth, pitch, heading), appended per plant step; numpy on demand."""

    def __init__(self, capacity_rows: int):
        self._capacity = capacity_rows
        self._rows: list[tuple] = []
        self._cache: np.ndarray | None = None

    def append_plant(self, plant) -> None:
        if len(self._rows) >= self._capacity:
            raise OverflowError("truth log capacity exceeded")
        x = plant.state_vector()
        self._rows.append((plant.t_us * 1e-6, x[6], x[7], x[8], x[10], x[11]))   # t_s as TruthLog makes it
        self._cache = None

    def __len__(self) -> int:
        return len(self._rows)

    def _table(self) -> np.ndarray:
        if self._cache is None:
            self._cache = np.array(self._rows, dtype=float).reshape(len(self._rows), len(SCORED_COLUMNS))
        return self._cache

    def column(self, name: str) -> np.ndarray:
        return self._table()[:, SCORED_COLUMNS.index(name)]

    def as_dict(self) -> dict[str, np.ndarray]:
        return {name: self.column(name) for name in SCORED_COLUMNS}
