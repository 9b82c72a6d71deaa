"""Which corners support the robot this cycle, and the bounds on their vertical forces.

Smooth allocation (no torque spikes): a foot about to lift has its corner-force bounds
ramped to zero over the last ``ramp_s`` of double support, and a foot that just landed
has them ramped up over the first ``ramp_s``. Every supporting corner keeps a floor of
``floor_n`` (scaled by the landing ramp), so a landed foot is never left at 0 N while the
CoM law moves its leg (DESIGN.md section 10).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from compliant_walk.controller.gait_sequencer import DOUBLE, Phase

UNBOUNDED_N = 1e7


@dataclass(frozen=True)
class CornerBounds:
    """(8,) lower and upper vertical force per corner [N], and which feet support."""

    lower: np.ndarray
    upper: np.ndarray
    feet: tuple[bool, bool]

    @property
    def supporting(self) -> np.ndarray:
        """(8,) True for corners of supporting feet."""
        return np.repeat(np.array(self.feet), 4)


def corner_bounds(phase: Phase, elapsed_s: float, weight_n: float, floor_n: float, ramp_s: float,
                  landed: int = -1) -> CornerBounds:
    """Bounds for the phase. ``landed`` is the foot that touched down at this phase's start."""
    lower = np.zeros(8)
    upper = np.zeros(8)
    if phase.kind == DOUBLE:
        feet = (True, True)
        for foot in (0, 1):
            scale = 1.0
            if foot == landed:
                scale = min(1.0, elapsed_s / ramp_s) if ramp_s > 0 else 1.0
            if foot == phase.lifts_next and phase.duration_s < np.inf:
                remaining = phase.duration_s - elapsed_s
                scale = min(scale, max(0.0, remaining / ramp_s) if ramp_s > 0 else 1.0)
            sl = slice(4 * foot, 4 * foot + 4)
            lower[sl] = floor_n * scale
            upper[sl] = UNBOUNDED_N if scale >= 1.0 else floor_n * scale + scale * weight_n
    else:
        feet = (phase.stance == 0, phase.stance == 1)
        sl = slice(4 * phase.stance, 4 * phase.stance + 4)
        lower[sl] = floor_n
        upper[sl] = UNBOUNDED_N
    return CornerBounds(lower=lower, upper=upper, feet=feet)
