"""Which corners support the robot this cycle, and the bounds on their vertical forces.

Smooth allocation (no torque spikes): a foot about to lift has its corner-force bounds
ramped to zero over the last ``ramp_s`` of double support, and a foot that just landed
has them ramped up over the first ``ramp_s``. Every supporting corner keeps a floor of
``floor_n`` (scaled by the landing ramp), so a landed foot is never left at 0 N while the
CoM law moves its leg (docs/design.md, "Smooth allocation").

Ramped from its load (``loads`` given to :func:`corner_bounds`): the leaving foot's corners are
bounded by what each carried when its ramp began, scaled down, so the foot's load falls
linearly to zero over the ramp (bounded by s m g per corner, a foot of four corners binds only
when 4 s m g falls below its load, and then drops 4 m g per ramp time). With a heel lead
(heel-to-toe roll), its heel corners reach zero ``heel_lead`` of the ramp before its toe
corners, which are bounded by their own start load plus half the heels' (docs/design.md,
"Where the dynamic gait's torque jumps come from").
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from compliant_walk.controller.interface.enums import DOUBLE, LEFT, RIGHT, Foot
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.controller.planning.gait_sequencer import Phase

UNBOUNDED_N = 1e7
# the longest ramp, as a fraction of the double support, per gait mode: the static gait's CoM
# transfer ends with its double support, so a ramp may take all of it (the two ramps overlap);
# the quasi-dynamic transfer can outlast a short double support and its lift-off then waits
# where the landed foot's ramp ends, so there the lifting foot must still carry a third of
# its load (docs/design.md, "Gait values that walk")
MAX_RAMP_FRACTION = {GaitMode.STATIC: 1.0, GaitMode.QUASI_DYNAMIC: 0.75}


def ramp_within(ramp_s: float, double_support_s: float, mode: GaitMode) -> float:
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
    start: np.ndarray | None = None  # ramp_buffer's: (8,) the corner loads when the leaving foot's ramp began [N]
    leaving: np.ndarray | None = None  # ramp_buffer's: (3,) [1 in a leaving foot's ramp from its load else 0, the
    # foot (0 left, 1 right), its toes' ramp scale]


def corner_bounds(phase: Phase, elapsed_s: float, weight_n: float, floor_n: float, ramp_s: float,
                  landed: Foot | None = None, out: CornerBounds | None = None, loads: np.ndarray | None = None,
                  heel_lead: float = 0.0) -> CornerBounds:
    """Bounds for the phase. ``landed`` is the foot that touched down at this phase's start (None: none).
    ``out`` (:func:`ramp_buffer`): where the bounds inside a ramp are written and returned
    (valid until the next call with it; a controller keeps one: no arrays are made per cycle),
    else fresh arrays. ``loads`` (8,) [N], last cycle's corner loads, with ``out``: the leaving
    foot ramps from its own load (module docstring), its heel ``heel_lead`` (share of the ramp,
    [0, 1)) ahead of its toe; None: from m g, all corners alike."""
    if out is not None and out.leaving is not None and (loads is None or phase.kind != DOUBLE
                                                        or phase.duration_s - elapsed_s >= ramp_s):
        out.leaving[0] = 0.0
    if phase.kind != DOUBLE:
        return _constant_bounds((phase.stance == LEFT, phase.stance == RIGHT), floor_n)
    lifts = phase.lifts_next
    if ramp_s <= 0.0:  # no ramps: bounds switch at the phase change (the paper's allocation)
        return _constant_bounds(_BOTH, floor_n)
    landing = landed is not None and elapsed_s < ramp_s
    lifting = lifts is not None and phase.duration_s < math.inf and phase.duration_s - elapsed_s < ramp_s
    if not (landing or lifting):  # outside both ramps: the same every cycle
        return _constant_bounds(_BOTH, floor_n)
    bounds = out if out is not None else ramp_buffer()
    ramped_bounds_into(bounds.lower, bounds.upper, elapsed_s, phase.duration_s, ramp_s, floor_n, weight_n,
                       _FOOT_INDEX[landed] if landing else -1, _FOOT_INDEX[lifts] if lifting else -1)
    if lifting and loads is not None and out is not None:
        leaving = out.leaving
        if leaving[0] == 0.0:  # the ramp's first cycle: the loads it starts from
            out.start[:] = loads
            leaving[0], leaving[1] = 1.0, _FOOT_INDEX[lifts]
        leaving[2] = min(1.0, max(0.0, (phase.duration_s - elapsed_s) / ramp_s))
        leaving_bounds_into(bounds.lower, bounds.upper, out.start, elapsed_s, phase.duration_s, ramp_s, floor_n,
                            _FOOT_INDEX[lifts], heel_lead)
    return bounds


_BOTH = (True, True)
_FOOT_INDEX = {LEFT: 0, RIGHT: 1}  # a foot as the kernel takes it (a dict look-up is cheaper than int() of an enum)


def leaving_top_up(bounds: CornerBounds) -> tuple[int, float]:
    """The leg leaving in a ramp from its load (-1 if none) and the share of the swing leg's
    gravity top-up (joint_torques.add_top_up) it gets now: 1 - its toes' ramp scale."""
    leaving = bounds.leaving
    if leaving is None or leaving[0] == 0.0:
        return -1, 0.0
    return int(leaving[1]), 1.0 - float(leaving[2])


def ramp_buffer() -> CornerBounds:
    """Bounds of a double support, both feet supporting, whose lower and upper arrays
    :func:`corner_bounds` fills inside a ramp."""
    return CornerBounds(np.zeros(8), np.zeros(8), _BOTH, _SUPPORTING[_BOTH], np.zeros(8), np.zeros(3))


@kernel("void(f8[:], f8[:], f8, f8, f8, f8, f8, i8, i8)", writes=("lower", "upper"))
def ramped_bounds_into(lower, upper, elapsed_s, duration_s, ramp_s, floor_n, weight_n, landed, lifting):
    """(8,) lower and upper corner bounds [N] of a double support inside a ramp: the
    ``landed`` foot's scale rises as elapsed / ramp, the ``lifting`` foot's falls as
    remaining / ramp (-1: no such foot; ``ramp_s`` > 0 here). A scale below 1 bounds a
    corner by floor * scale + scale * weight; at 1 it is unbounded."""
    for foot in range(2):
        sc = 1.0
        if foot == landed:
            sc = min(1.0, elapsed_s / ramp_s)
        if foot == lifting:
            sc = min(sc, max(0.0, (duration_s - elapsed_s) / ramp_s))
        hi = UNBOUNDED_N if sc >= 1.0 else floor_n * sc + sc * weight_n
        for k in range(4):
            lower[4 * foot + k] = floor_n * sc
            upper[4 * foot + k] = hi


TOES, HEELS = (0, 1), (2, 3)  # a foot's corners (names.CORNER_SITES: front left, front right, back right, back left)


@kernel("void(f8[:], f8[:], f8[:], f8, f8, f8, f8, i8, f8)", writes=("lower", "upper"))
def leaving_bounds_into(lower, upper, start, elapsed_s, duration_s, ramp_s, floor_n, leaving, heel_lead):
    """The ``leaving`` foot's corner bounds [N] ramped from its ``start`` (8,) loads [N]: a toe
    corner's scale falls as remaining / ramp, a heel corner's reaches 0 ``heel_lead`` of the ramp
    earlier; lower = floor x scale, upper = scale x max(start load, floor), with a heel lead a toe's
    start load plus half of the heels' (each no looser than the bounds already there)."""
    remaining = max(0.0, duration_s - elapsed_s)
    toe = min(1.0, remaining / ramp_s)
    heel = toe if heel_lead <= 0.0 else min(1.0, max(0.0, (remaining - heel_lead * ramp_s) / ((1.0 - heel_lead) * ramp_s)))
    base = 4 * leaving
    heels = start[base + HEELS[0]] + start[base + HEELS[1]]
    for k in range(4):
        is_toe = k == TOES[0] or k == TOES[1]
        sc = toe if is_toe else heel
        load = start[base + k] + (0.5 * heels if is_toe and heel_lead > 0.0 else 0.0)
        lower[base + k] = min(lower[base + k], floor_n * sc)
        upper[base + k] = min(upper[base + k], sc * max(load, floor_n))


def ramped_bounds(elapsed_s: float, duration_s: float, ramp_s: float, floor_n: float, weight_n: float, landed: int,
                  lifting: int) -> np.ndarray:
    """(2, 8) lower and upper bounds of :func:`ramped_bounds_into`, in a fresh array."""
    out = np.empty((2, 8))
    ramped_bounds_into(out[0], out[1], elapsed_s, duration_s, ramp_s, floor_n, weight_n, landed, lifting)
    return out


@functools.lru_cache(maxsize=16)
def _constant_bounds(feet: tuple[bool, bool], floor_n: float) -> CornerBounds:
    """Bounds outside the ramps: the same every cycle, so built once (read-only arrays)."""
    lower, upper = _SUPPORTING[feet] * floor_n, _SUPPORTING[feet] * UNBOUNDED_N
    lower.flags.writeable = upper.flags.writeable = False
    return CornerBounds(lower=lower, upper=upper, feet=feet, supporting=_SUPPORTING[feet])
