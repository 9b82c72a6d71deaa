"""Cubic polynomials in time with zero end velocities, used by (1a) and (2a)."""

from __future__ import annotations

import numpy as np


def cubic_blend(t_s: float, duration_s: float) -> tuple[float, float, float]:
    """Blend h(t) from 0 to 1 over ``duration_s`` with h' = 0 at both ends.

    Returns (h, dh/dt [1/s], d2h/dt2 [1/s^2]); clamped outside [0, duration_s].
    """
    if duration_s <= 0.0 or t_s >= duration_s:
        return 1.0, 0.0, 0.0
    if t_s <= 0.0:
        return 0.0, 0.0, 0.0
    s = t_s / duration_s
    return 3.0 * s * s - 2.0 * s**3, 6.0 * s * (1.0 - s) / duration_s, (6.0 - 12.0 * s) / duration_s**2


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
