"""Which corners support the robot this cycle, and the bounds on their vertical forces.

Smooth allocation (no torque spikes): a foot about to lift has its corner-force bounds
ramped to zero over the last ``ramp_s`` of double support, and a foot that just landed
has them ramped up over the first ``ramp_s``. Every supporting corner keeps a floor of
``floor_n`` (scaled by the landing ramp), so a landed foot is never left at 0 N while the
CoM law moves its leg (docs/design.md, "Smooth allocation").
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from compliant_walk.controller.enums import DOUBLE, FEET, LEFT, RIGHT, Foot
from compliant_walk.controller.gait_sequencer import Phase
from compliant_walk.controller.kernels.jit import kernel

UNBOUNDED_N = 1e7
# shared by every cycle and every controller: read-only
_SUPPORTING = {feet: np.repeat(np.array(feet), 4) for feet in ((True, True), (True, False), (False, True))}
for _mask in _SUPPORTING.values():
    _mask.flags.writeable = False


class CornerBounds(NamedTuple):
    """(8,) lower and upper vertical force per corner [N], and which feet support."""

    lower: np.ndarray
    upper: np.ndarray
    feet: tuple[bool, bool]
    supporting: np.ndarray  # (8,) True for corners of supporting feet


def corner_bounds(phase: Phase, elapsed_s: float, weight_n: float, floor_n: float, ramp_s: float,
                  landed: Foot | None = None) -> CornerBounds:
    """Bounds for the phase. ``landed`` is the foot that touched down at this phase's start (None: none)."""
    if phase.kind == DOUBLE:
        feet = (True, True)
        scales = [1.0, 1.0]
        for foot in FEET:
            if foot == landed:
                scales[foot] = min(1.0, elapsed_s / ramp_s) if ramp_s > 0 else 1.0
            if foot == phase.lifts_next and phase.duration_s < math.inf:
                remaining = phase.duration_s - elapsed_s
                scales[foot] = min(scales[foot], max(0.0, remaining / ramp_s) if ramp_s > 0 else 1.0)
        lo = [floor_n * sc for sc in scales]
        hi = [UNBOUNDED_N if sc >= 1.0 else floor_n * sc + sc * weight_n for sc in scales]
        if scales == [1.0, 1.0]:
            return _constant_bounds(feet, floor_n)
        lower, upper = per_corner(lo[0], lo[1]), per_corner(hi[0], hi[1])
        return CornerBounds(lower, upper, feet, _SUPPORTING[feet])
    return _constant_bounds((phase.stance == LEFT, phase.stance == RIGHT), floor_n)


@functools.lru_cache(maxsize=16)
def _constant_bounds(feet: tuple[bool, bool], floor_n: float) -> CornerBounds:
    """Bounds outside the ramps: the same every cycle, so built once (read-only arrays)."""
    lower, upper = _SUPPORTING[feet] * floor_n, _SUPPORTING[feet] * UNBOUNDED_N
    lower.flags.writeable = upper.flags.writeable = False
    return CornerBounds(lower=lower, upper=upper, feet=feet, supporting=_SUPPORTING[feet])


@kernel("f8[:](f8, f8)")
def per_corner(left, right):
    """(8,) corner values from one value per foot (left corners first)."""
    values = np.empty(8)
    values[:4] = left
    values[4:] = right
    return values
