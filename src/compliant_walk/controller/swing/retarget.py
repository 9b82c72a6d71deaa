"""(2a) A swing's goal moved mid-swing, smoothly (stepping to recover, docs/design.md, "Stepping to recover").

The swing reference of :mod:`compliant_walk.controller.swing.swing_trajectory` runs to its
lift-off goal unchanged; a retarget adds a horizontal shift s(t) on top of it. Each
retarget at elapsed time t_0 starts a cubic Hermite segment from the shift and its rate
at t_0 (so the reference's position and velocity stay continuous) to the new total shift
with zero rate at t_1, and holds it after t_1. The shift is packed in the swing's path
rows ``PATH_SHIFT0`` (shift at t_0 [m]), ``PATH_SHIFT_V`` (its rate [m/s]) and
``PATH_SHIFT1`` (the shift held from t_1 [m]), and t_0, t_1 [s] after lift-off in the
(2,) ``times``. A swing that never retargets has a zero shift.
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.kernels.jit import kernel

PATH_SHIFT0, PATH_SHIFT_V, PATH_SHIFT1 = 3, 4, 5  # rows of the swing's (6, 3) path after start, goal, roll/pitch
N_PATH_ROWS = 6
T_FROM, T_TO = 0, 1  # entries of the (2,) times [s after lift-off]
SW_POS, SW_VEL = 0, 1  # rows of the swing reference (swing_trajectory.SW_POS, SW_VEL)


@kernel("void(f8, f8[:, :], f8[:], f8[:, :])", writes=("ref",))
def add_shift(elapsed_s, path, times, ref):
    """Add the shift at ``elapsed_s`` [s] after lift-off to the x, y of rows SW_POS [m] and
    SW_VEL [m/s] of the swing reference ``ref``."""
    t0, t1 = times[T_FROM], times[T_TO]
    d = t1 - t0
    if elapsed_s >= t1 or d <= 0.0:
        for i in range(2):
            ref[SW_POS, i] += path[PATH_SHIFT1, i]
        return
    u = max(elapsed_s - t0, 0.0)
    for i in range(2):
        p0, v0, p1 = path[PATH_SHIFT0, i], path[PATH_SHIFT_V, i], path[PATH_SHIFT1, i]
        c2 = (3.0 * (p1 - p0) - 2.0 * v0 * d) / (d * d)
        c3 = (2.0 * (p0 - p1) + v0 * d) / (d * d * d)
        ref[SW_POS, i] += p0 + u * (v0 + u * (c2 + u * c3))
        ref[SW_VEL, i] += v0 + u * (2.0 * c2 + 3.0 * u * c3)


def retarget(path: np.ndarray, times: np.ndarray, elapsed_s: float, end_s: float, shift: np.ndarray) -> None:
    """From ``elapsed_s`` [s] after lift-off, move the total shift to ``shift`` (2,) [m] by
    ``end_s`` [s] after lift-off (at least one cycle later), continuing from where the shift
    is now and how fast it moves."""
    now = np.zeros((2, 3))
    add_shift(float(elapsed_s), path, times, now)
    path[PATH_SHIFT0, :2], path[PATH_SHIFT_V, :2] = now[SW_POS, :2], now[SW_VEL, :2]
    path[PATH_SHIFT1, :2] = shift[:2]
    times[T_FROM], times[T_TO] = elapsed_s, max(end_s, elapsed_s + 1e-3)


def clear_shift(path: np.ndarray, times: np.ndarray) -> None:
    """No shift (a new swing)."""
    path[PATH_SHIFT0:PATH_SHIFT1 + 1] = 0.0
    times[:] = 0.0
