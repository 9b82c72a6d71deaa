"""A per-control-cycle log of a run, allocated in chunks as rows arrive, turned into named numpy arrays.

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
    "controller_mode": ((), np.int8),
    "sensor_fault": ((), np.bool_),
    "com_odometry": ((3,), np.float64),
}
# logged on uneven terrain only: true sole roll, pitch, yaw [deg] (the foot-adaptation figure), and
# the controller's ground estimate per foot (controller/swing/ground_estimate.py: height [m], slope
# along x and y [deg], its time [s])
TERRAIN_FIELDS: dict[str, tuple[tuple[int, ...], type]] = {"sole_rpy_deg": ((2, 3), np.float32),
                                                          "ground_estimate": ((2, 4), np.float64)}
# logged in the dynamic gait only (the DCM figure): the DCM reference and the measured DCM, in S [m]
DCM_FIELDS: dict[str, tuple[tuple[int, ...], type]] = {"dcm_desired": ((3,), np.float64),
                                                      "dcm_estimated": ((3,), np.float64)}


#: rows per chunk of a growing log: 60 s of a 2 ms loop (about 18 MB)
CHUNK_ROWS = 30_000


def row_bytes(fields: dict[str, tuple[tuple[int, ...], type]] | None = None) -> int:
    """Bytes of one row of ``fields`` (default :data:`ROW_FIELDS`)."""
    fields = ROW_FIELDS if fields is None else fields
    return sum(int(np.prod(shape, dtype=int)) * np.dtype(dt).itemsize for shape, dt in fields.values())


class RunLog:
    """One row per control cycle, written in place (loop_log.py); :meth:`arrays` returns what was filled.

    The rows live in chunks of ``chunk_rows`` (allocated as rows arrive), so a run's memory
    follows what ran, not what it might run. A writer asks :meth:`window` for the arrays that
    hold the next rows.
    """

    def __init__(self, chunk_rows: int = CHUNK_ROWS, extra_fields: dict[str, tuple[tuple[int, ...], type]] | None = None):
        if chunk_rows < 1:
            raise ValueError(f"chunk_rows must be at least 1, got {chunk_rows}")
        self.fields = dict(ROW_FIELDS)
        self.fields.update(extra_fields or {})
        self.chunk_rows = chunk_rows
        self.rows = 0
        self._chunks: list[tuple[int, dict[str, np.ndarray]]] = []  # (first row, arrays), in row order
        self.meta: dict[str, np.ndarray] = {}

    @property
    def allocated_rows(self) -> int:
        """Rows the chunks can hold, used or not."""
        return sum(len(c["time"]) for _, c in self._chunks)

    def window(self, rows: int) -> tuple[dict[str, np.ndarray], int]:
        """(arrays, base): arrays that hold rows ``self.rows`` to ``self.rows + rows - 1`` at
        their index minus ``base``; a new chunk starts at ``self.rows`` when the last has no room."""
        if self._chunks:
            base, arrays = self._chunks[-1]
            if self.rows + rows <= base + len(arrays["time"]):
                return arrays, base
        size = max(rows, self.chunk_rows)
        arrays = {k: np.zeros((size, *shape), dtype=dt) for k, (shape, dt) in self.fields.items()}
        self._chunks.append((self.rows, arrays))
        return arrays, self.rows

    def arrays(self) -> dict[str, np.ndarray]:
        """The filled rows plus metadata, as a dict of arrays (copies)."""
        parts = []
        for k, (base, arrays) in enumerate(self._chunks):
            end = self._chunks[k + 1][0] if k + 1 < len(self._chunks) else self.rows
            parts.append((arrays, min(end, self.rows) - base))
        out = {}
        for key, (shape, dt) in self.fields.items():
            pieces = [arrays[key][:n] for arrays, n in parts if n > 0]
            out[key] = np.concatenate(pieces) if pieces else np.zeros((0, *shape), dtype=dt)
        out.update(self.meta)
        return out
