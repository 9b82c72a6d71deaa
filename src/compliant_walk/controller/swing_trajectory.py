"""(2a) Swing-foot trajectory: cubic in time from the lift-off pose to the planned foothold.

Horizontal motion is a rest-to-rest cubic finished by ``horizontal_fraction`` of the swing,
so the last part of the descent is vertical (DESIGN.md section 10). Height rises by a
cubic to ``lift_height_m`` above the higher of start and goal at mid-swing and falls by a
cubic to the goal. The sole's roll and pitch are blended from their lift-off values to
level over the first third of the swing. Positions are the sole centre relative to the
stance sole centre, in G axes [m].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from compliant_walk.controller.cubic import cubic_blend


@dataclass(frozen=True)
class SwingTrajectory:
    """One swing, from ``start`` at ``t0_s`` to ``goal`` after ``duration_s``."""

    t0_s: float
    duration_s: float
    start: np.ndarray
    goal: np.ndarray
    lift_height_m: float
    horizontal_fraction: float
    start_roll_pitch: np.ndarray

    def phase(self, t_s: float) -> float:
        """Fraction of the swing elapsed, clamped to [0, 1]."""
        return min(1.0, max(0.0, (t_s - self.t0_s) / self.duration_s))

    def at(self, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Desired sole position [m], velocity [m/s] and (roll, pitch) [rad] at ``t_s``."""
        tau = t_s - self.t0_s
        pos = np.empty(3)
        vel = np.empty(3)
        h, dh, _ = cubic_blend(tau, self.horizontal_fraction * self.duration_s)
        delta = self.goal[:2] - self.start[:2]
        pos[:2] = self.start[:2] + h * delta
        vel[:2] = dh * delta
        top = max(self.start[2], self.goal[2]) + self.lift_height_m
        half = 0.5 * self.duration_s
        if tau < half:
            h, dh, _ = cubic_blend(tau, half)
            pos[2] = self.start[2] + h * (top - self.start[2])
            vel[2] = dh * (top - self.start[2])
        else:
            h, dh, _ = cubic_blend(tau - half, half)
            pos[2] = top + h * (self.goal[2] - top)
            vel[2] = dh * (self.goal[2] - top)
        w, _, _ = cubic_blend(tau, self.duration_s / 3.0)
        return pos, vel, (1.0 - w) * self.start_roll_pitch
