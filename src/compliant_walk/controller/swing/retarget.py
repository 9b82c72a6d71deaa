"""(2a) A swing's goal moved mid-swing, smoothly (stepping to recover, docs/design.md, "Stepping to recover").

The swing reference of :mod:`compliant_walk.controller.swing.swing_trajectory` runs to its
lift-off goal unchanged; a retarget adds a horizontal shift s(t) on top of it. Each
retarget at elapsed time t_0 starts a cubic Hermite segment from the shift and its rate
at t_0 (so the reference's position and velocity stay continuous) to the new total shift
with zero rate at t_1, and holds it after t_1. The shift is a record, :data:`SHIFT`; a
swing that never retargets has a zero shift.

A swing told to land early (step-timing adaptation, controller/dcm/step_timing.py) blends,
from ``land_from_s`` to ``land_to_s`` after lift-off, from that shifted reference to its
foothold (the swing's goal plus the shift's ``p1``, at the goal's height), with a cubic of
zero rate at both ends, and stays there: it touches down by ``land_to_s`` instead of at the
end of its planned swing. ``land_to_s`` = 0: no early landing.

The soles' guard (with ``recovery_crossing``, for the swing after a crossing step, which starts
closer beside its stance sole than ``min_width``): wherever the shifted reference is within a
sole length plus the clearance (``min_width`` less a sole width) ahead of or behind the stance
sole, it stays at least ``min_width`` beside it, the guard ramped out over the next sole length
ahead; behind, it rises from where the guard began (``start``, the sole's own width beside then),
so the reference does not jump. The swing sole passes the stance sole beside it. ``side`` = 0: no
guard.
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.kernels.cubic import cubic_blend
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
    ("land_from_s", "f8"),  # an early landing's blend starts [s after lift-off] ...
    ("land_to_s", "f8"),    # ... and ends, on the foothold (0: no early landing) [s after lift-off]
    ("goal", "f8", 3),      # the swing's planned goal from the stance sole (an early landing's, without p1) [m]
    ("side", "f8"),         # the swing foot's side, +1 left, -1 right, for the soles' guard (0: none)
    ("min_width", "f8"),    # the guard's width beside the stance sole [m] ...
    ("sole", "f8", 2),      # ... within a sole length ahead or behind, ramped out over another [m]
    ("clear", "f8"),        # ... and this clearance beyond the sole length (min_width less the sole width) [m]
    ("start", "f8", 2),     # the swing sole's x, y from the stance sole where the guard began [m] (0, 0: none)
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
    else:
        u = max(elapsed_s - t0, 0.0)
        for i in range(2):
            p0, v0, p1 = r.p0[i], r.v0[i], r.p1[i]
            c2 = (3.0 * (p1 - p0) - 2.0 * v0 * d) / (d * d)
            c3 = (2.0 * (p0 - p1) + v0 * d) / (d * d * d)
            pos[i] += p0 + u * (v0 + u * (c2 + u * c3))
            vel[i] += v0 + u * (2.0 * c2 + 3.0 * u * c3)
    if r.land_to_s > 0.0 and elapsed_s >= r.land_from_s:
        b, db, _ = cubic_blend(elapsed_s - r.land_from_s, r.land_to_s - r.land_from_s)
        for i in range(3):
            target = r.goal[i] + (r.p1[i] if i < 2 else 0.0)
            vel[i] = (1.0 - b) * vel[i] + db * (target - pos[i])
            pos[i] = (1.0 - b) * pos[i] + b * target
    if r.side != 0.0 and r.sole[0] > 0.0 and r.sole[1] > 0.0:
        inner, far, ax = r.sole[0] + r.clear, abs(r.start[0]), abs(pos[0])
        if inner < ax and inner < far and pos[0] * r.start[0] > 0.0:  # on the way in from where the guard began
            share = min((ax - inner) / (far - inner), 1.0)
            floor = (1.0 - share) * r.min_width + share * min(r.side * r.start[1], r.min_width)
        else:
            floor = (1.0 - min(max((ax - inner) / r.sole[0], 0.0), 1.0)) * r.min_width
        if r.side * pos[1] < floor:
            pos[1] = r.side * floor
            vel[1] = 0.0


def retarget(shift: np.recarray, elapsed_s: float, end_s: float, target: np.ndarray) -> None:
    """From ``elapsed_s`` [s] after lift-off, move the total shift to ``target`` (2,) [m] by
    ``end_s`` [s] after lift-off (at least one cycle later), continuing from where the shift
    is now and how fast it moves."""
    now, r = new_sole_reference(), shift[0]
    landing_to_s, r.land_to_s = r.land_to_s, 0.0  # the shift alone, without an early landing's blend
    add_shift(float(elapsed_s), shift, now)
    r.land_to_s = landing_to_s
    n = now[0]
    r.p0, r.v0, r.p1 = n.pos[:2], n.vel[:2], target[:2]
    r.from_s, r.to_s = elapsed_s, max(end_s, elapsed_s + 1e-3)


def land_by(shift: np.recarray, elapsed_s: float, end_s: float, goal: np.ndarray) -> None:
    """From ``elapsed_s`` [s] after lift-off, land on the foothold (``goal`` (3,), the swing's
    planned goal from the stance sole [m], plus the shift's ``p1``) by ``end_s`` [s] after
    lift-off (at least one cycle later)."""
    r = shift[0]
    r.land_from_s, r.land_to_s = elapsed_s, max(end_s, elapsed_s + 1e-3)
    r.goal[:] = goal[:3]


def keep_clear(shift: np.recarray, side: float, min_width_m: float, foot_length_m: float, foot_width_m: float,
               start_m: tuple[float, float] = (0.0, 0.0)) -> None:
    """Guard the soles (module docstring): the swing foot on ``side`` (+1 left, -1 right) stays
    ``min_width_m`` [m] beside the stance sole within ``foot_length_m`` plus the clearance
    (``min_width_m`` less ``foot_width_m``) ahead or behind, the guard ramped out over another
    ``foot_length_m`` [m]; from ``start_m`` (the swing sole's x, y from the stance sole [m] now) to
    that zone the guard rises from the sole's own width beside it, so it starts without a jump."""
    r = shift[0]
    r.start[:] = start_m
    r.side, r.min_width = side, min_width_m
    r.clear = max(min_width_m - foot_width_m, 0.0)
    r.sole[:] = (foot_length_m, foot_width_m)


def clear_shift(shift: np.recarray) -> None:
    """No shift (a new swing)."""
    shift[0] = np.zeros((), SHIFT)
