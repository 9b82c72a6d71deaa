"""Rest-to-rest polynomial blends in time, used by (1a) and (2a).

The paper uses cubics (zero end velocities). A cubic's acceleration steps at both ends,
and through the CoM regulator's feed-forward that step becomes a step in every joint
torque at each phase change; the quintic (zero end velocity and acceleration) avoids it.
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.kernels.jit import kernel


@kernel("UniTuple(f8, 3)(f8, f8)")
def cubic_blend(t_s: float, duration_s: float) -> tuple[float, float, float]:
    """Blend h(t) from 0 to 1 over ``duration_s`` with h' = 0 at both ends.

    Returns (h, dh/dt [1/s], d2h/dt2 [1/s^2]); clamped outside [0, duration_s].
    """
    if duration_s <= 0.0 or t_s >= duration_s:
        return 1.0, 0.0, 0.0
    if t_s <= 0.0:
        return 0.0, 0.0, 0.0
    s = t_s / duration_s
    return 3.0 * s * s - 2.0 * s * s * s, 6.0 * s * (1.0 - s) / duration_s, (6.0 - 12.0 * s) / (duration_s * duration_s)


@kernel("UniTuple(f8, 3)(f8, f8)")
def quintic_blend(t_s: float, duration_s: float) -> tuple[float, float, float]:
    """Like :func:`cubic_blend` with zero end accelerations too (10 s^3 - 15 s^4 + 6 s^5)."""
    if duration_s <= 0.0 or t_s >= duration_s:
        return 1.0, 0.0, 0.0
    if t_s <= 0.0:
        return 0.0, 0.0, 0.0
    s = t_s / duration_s
    s2 = s * s
    h = s2 * s * (10.0 - 15.0 * s + 6.0 * s2)
    dh = 30.0 * s2 * (1.0 - s) ** 2 / duration_s
    ddh = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (duration_s * duration_s)
    return h, dh, ddh


def cubic(t_s: float, duration_s: float, p0, p1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration of the cubic from p0 to p1 (rest to rest)."""
    h, dh, ddh = cubic_blend(t_s, duration_s)
    p0 = np.asarray(p0, dtype=float)
    delta = np.asarray(p1, dtype=float) - p0
    return p0 + h * delta, dh * delta, ddh * delta


def ramp(t_s: float, duration_s: float) -> float:
    """Linear ramp 0 -> 1 over ``duration_s``; a step when the duration is zero."""
    if duration_s <= 0.0:
        return 1.0 if t_s >= 0.0 else 0.0
    return min(1.0, max(0.0, t_s / duration_s))
