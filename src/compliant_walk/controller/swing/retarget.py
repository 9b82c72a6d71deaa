"""(2a) A swing's goal moved mid-swing, smoothly (stepping to recover, docs/design.md, "Stepping to recover").

The swing reference of :mod:`compliant_walk.controller.swing.swing_trajectory` runs to its
lift-off goal unchanged; a retarget adds a horizontal shift s(t) on top of it. Each
retarget at elapsed time t_0 starts a cubic Hermite segment from the shift and its rate
at t_0 (so the reference's position and velocity stay continuous) to the new total shift
with zero rate at t_1, and holds it after t_1. The shift is a record, :data:`SHIFT`; a
swing that never retargets has a zero shift.
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import new_record, record_dtype
from compliant_walk.controller.swing.swing_trajectory import SOLE_REFERENCE, new_sole_reference

# the shift of one swing (kernels/records.py)
SHIFT = record_dtype(
    ("from_s", "f8"),    # t_0 [s after lift-off]
    ("to_s", "f8"),      # t_1 [s after lift-off]
    ("p0", "f8", 2),     # the shift at t_0 [m]
    ("v0", "f8", 2),     # its rate at t_0 [m/s]
    ("p1", "f8", 2),     # the shift held from t_1 [m]
)


def new_shift() -> np.recarray:
    """A zero :data:`SHIFT` (no retarget)."""
    return new_record(SHIFT)


@kernel("void(f8, shift, sole)", writes=("ref",), records={"shift": SHIFT, "sole": SOLE_REFERENCE})
def add_shift(elapsed_s, shift, ref):
    """Add the shift at ``elapsed_s`` [s] after lift-off to the x, y of the position [m] and the
    velocity [m/s] of the sole reference ``ref`` (swing_trajectory.SOLE_REFERENCE)."""
    r, o = shift[0], ref[0]
    pos, vel = o.pos, o.vel
    t0, t1 = r.from_s, r.to_s
    d = t1 - t0
    if elapsed_s >= t1 or d <= 0.0:
        for i in range(2):
            pos[i] += r.p1[i]
        return
    u = max(elapsed_s - t0, 0.0)
    for i in range(2):
        p0, v0, p1 = r.p0[i], r.v0[i], r.p1[i]
        c2 = (3.0 * (p1 - p0) - 2.0 * v0 * d) / (d * d)
        c3 = (2.0 * (p0 - p1) + v0 * d) / (d * d * d)
        pos[i] += p0 + u * (v0 + u * (c2 + u * c3))
        vel[i] += v0 + u * (2.0 * c2 + 3.0 * u * c3)


def retarget(shift: np.recarray, elapsed_s: float, end_s: float, target: np.ndarray) -> None:
    """From ``elapsed_s`` [s] after lift-off, move the total shift to ``target`` (2,) [m] by
    ``end_s`` [s] after lift-off (at least one cycle later), continuing from where the shift
    is now and how fast it moves."""
    now = new_sole_reference()
    add_shift(float(elapsed_s), shift, now)
    r, n = shift[0], now[0]
    r.p0, r.v0, r.p1 = n.pos[:2], n.vel[:2], target[:2]
    r.from_s, r.to_s = elapsed_s, max(end_s, elapsed_s + 1e-3)


def clear_shift(shift: np.recarray) -> None:
    """No shift (a new swing)."""
    shift[0] = np.zeros((), SHIFT)
