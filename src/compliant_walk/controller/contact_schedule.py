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

from compliant_walk.controller.enums import DOUBLE, LEFT, RIGHT, Foot
from compliant_walk.controller.gait_sequencer import Phase
from compliant_walk.controller.kernels.jit import kernel

UNBOUNDED_N = 1e7
# the longest ramp, as a fraction of the double support, per gait mode: the static gait's CoM
# transfer ends with its double support, so a ramp may take all of it (the two ramps overlap);
# the quasi-dynamic transfer can outlast a short double support and its lift-off then waits
# where the landed foot's ramp ends, so there the lifting foot must still carry a third of
# its load (docs/design.md, "Gait values that walk")
MAX_RAMP_FRACTION = {"static": 1.0, "quasi-dynamic": 0.75}


def ramp_within(ramp_s: float, double_support_s: float, mode: str) -> float:
    """The ramp time [s] used in a double support of ``double_support_s`` [s] of gait ``mode``:
    ``ramp_s``, at most the mode's ``MAX_RAMP_FRACTION`` of the double support."""
    return min(ramp_s, MAX_RAMP_FRACTION.get(mode, 1.0) * double_support_s)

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
    if phase.kind != DOUBLE:
        return _constant_bounds((phase.stance == LEFT, phase.stance == RIGHT), floor_n)
    lifts = phase.lifts_next
    if ramp_s <= 0.0:  # no ramps: bounds switch at the phase change (the paper's allocation)
        return _constant_bounds(_BOTH, floor_n)
    landing = landed is not None and elapsed_s < ramp_s
    lifting = lifts is not None and phase.duration_s < math.inf and phase.duration_s - elapsed_s < ramp_s
    if not (landing or lifting):  # outside both ramps: the same every cycle
        return _constant_bounds(_BOTH, floor_n)
    bounds = ramped_bounds.unchecked(elapsed_s, phase.duration_s, ramp_s, floor_n, weight_n,
                           int(landed) if landing else -1, int(lifts) if lifting else -1)
    return CornerBounds(bounds[0], bounds[1], _BOTH, _SUPPORTING[_BOTH])


_BOTH = (True, True)


@kernel("f8[:, :](f8, f8, f8, f8, f8, i8, i8)")
def ramped_bounds(elapsed_s, duration_s, ramp_s, floor_n, weight_n, landed, lifting):
    """(2, 8) lower and upper corner bounds [N] of a double support inside a ramp: the
    ``landed`` foot's scale rises as elapsed / ramp, the ``lifting`` foot's falls as
    remaining / ramp (-1: no such foot; ``ramp_s`` > 0 here). A scale below 1 bounds a
    corner by floor * scale + scale * weight; at 1 it is unbounded."""
    scales = np.ones(2)
    if landed >= 0:
        scales[landed] = min(1.0, elapsed_s / ramp_s)
    if lifting >= 0:
        scales[lifting] = min(scales[lifting], max(0.0, (duration_s - elapsed_s) / ramp_s))
    out = np.empty((2, 8))
    for foot in range(2):
        sc = scales[foot]
        hi = UNBOUNDED_N if sc >= 1.0 else floor_n * sc + sc * weight_n
        for k in range(4):
            out[0, 4 * foot + k] = floor_n * sc
            out[1, 4 * foot + k] = hi
    return out


@functools.lru_cache(maxsize=16)
def _constant_bounds(feet: tuple[bool, bool], floor_n: float) -> CornerBounds:
    """Bounds outside the ramps: the same every cycle, so built once (read-only arrays)."""
    lower, upper = _SUPPORTING[feet] * floor_n, _SUPPORTING[feet] * UNBOUNDED_N
    lower.flags.writeable = upper.flags.writeable = False
    return CornerBounds(lower=lower, upper=upper, feet=feet, supporting=_SUPPORTING[feet])
