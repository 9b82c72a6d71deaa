"""A preallocated, per-control-cycle log of a run, turned into named numpy arrays.

The keys and shapes are the contract documented in ``compliant_walk.analysis.log_format``.
"""

from __future__ import annotations

import numpy as np

# key: (shape per row, dtype). Bulky series are float32 (7 significant digits: 0.1 um at
# 2 m, 1e-5 N m at 100 N m), so a 10-minute walk logs in under 200 MB.
ROW_FIELDS: dict[str, tuple[tuple[int, ...], type]] = {
    "time": ((), np.float64),
    "support": ((), np.int8),
    "step_index": ((), np.int32),
    "com_desired": ((3,), np.float64),
    "com_estimated": ((3,), np.float64),
    "com_true_world": ((3,), np.float64),
    "support_origin_world": ((3,), np.float64),
    "cop_desired": ((3,), np.float64),
    "cop_true_world": ((3,), np.float32),
    "tau_desired": ((12,), np.float32),
    "tau_applied": ((12,), np.float32),
    "corner_force_desired": ((8,), np.float32),
    "corner_force_true": ((8,), np.float32),
    "corner_pos_world": ((8, 3), np.float32),
    "supporting_corners": ((8,), np.bool_),
    "q": ((12,), np.float32),
    "qd": ((12,), np.float32),
    "base_pos": ((3,), np.float64),
    "base_quat": ((4,), np.float64),
    "controller_time_us": ((), np.float32),
    "controller_block_us": ((7,), np.float32),
    "physics_step_us": ((), np.float32),
}
# logged on uneven terrain only (the foot-adaptation figure): true sole roll, pitch, yaw [deg]
TERRAIN_FIELDS: dict[str, tuple[tuple[int, ...], type]] = {"sole_rpy_deg": ((2, 3), np.float32)}


class RunLog:
    """One row per control cycle, written in place (loop_log.py); :meth:`arrays` returns what was filled."""

    def __init__(self, capacity: int, extra_fields: dict[str, tuple[tuple[int, ...], type]] | None = None):
        self.fields = dict(ROW_FIELDS)
        self.fields.update(extra_fields or {})
        self.capacity = capacity
        self.rows = 0
        self._data = {k: np.zeros((capacity, *shape), dtype=dt) for k, (shape, dt) in self.fields.items()}
        self.meta: dict[str, np.ndarray] = {}

    @property
    def columns(self) -> dict[str, np.ndarray]:
        """The preallocated arrays, ``capacity`` rows each, for writing rows in place: fill
        row ``rows`` field by field, then count it by raising ``rows``. Rows from ``rows`` on
        are not part of the log; ``capacity`` is fixed, so size it for the whole run."""
        return self._data

    def arrays(self) -> dict[str, np.ndarray]:
        """The filled rows plus metadata, as a dict of arrays (copies)."""
        out = {k: v[: self.rows].copy() for k, v in self._data.items()}
        out.update(self.meta)
        return out
