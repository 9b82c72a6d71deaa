"""(1a) Desired CoM trajectory: constant height, cubic transfers between supports.

Quasi-dynamic gait (paper III-C): the desired CoM is switched to the centre of the next
supporting foot as soon as the estimated CoM leaves the current foot
(:func:`com_outside_foot`); the CoM regulator's bounded error turns that jump into a
limited push.

References are anchored to a foot (the loaded one), not to the support frame, so that
re-anchoring S at a support change moves nothing in the world. During a transfer from the
anchor foot A to the next foot B, the CoM goes from its start point to B's target by a
rest-to-rest cubic; the A-to-B vector is the one measured at phase entry, blended to the
currently measured one over the transfer (docs/design.md, "(1a) CoM trajectory"). Positions are relative
to the anchor's sole centre, in G axes [m].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from compliant_walk.controller.interface.enums import Foot
from compliant_walk.controller.kernels.cubic import cubic_blend, quintic_blend
from compliant_walk.controller.kernels.jit import CheckedOnce, kernel
from compliant_walk.controller.kernels.records import as_kernel_record, new_record, record_dtype
from compliant_walk.controller.params.modes import ComProfile

# the CoM reference that segment_reference fills and the CoM regulator reads (kernels/records.py)
COM_REFERENCE = record_dtype(
    ("rel", "f8", 3),  # the desired CoM from the anchor's sole centre [m, G axes]
    ("vel", "f8", 3),  # its velocity [m/s]
    ("acc", "f8", 3),  # its acceleration [m/s^2]
    ("pos", "f8", 3),  # the desired CoM in G [m]
)
# what segment_reference reads of a ComSegment (kernels/records.py)
SEGMENT = record_dtype(
    ("duration", "f8"),        # [s] (0: a hold)
    ("start", "f8", 3),        # the desired CoM at t0 from the anchor [m]
    ("goal", "f8", 3),         # the goal from the target foot (or the feet's midpoint) [m]
    ("target_entry", "f8", 3),  # the target foot from the anchor at t0 [m]
    ("midpoint", "i8"),        # 1: the goal is from the midpoint of anchor and target
    ("quintic", "i8"),         # 1: the quintic profile, 0: the cubic
)


def new_com_reference() -> np.recarray:
    """A zero :data:`COM_REFERENCE`."""
    return new_record(COM_REFERENCE)


def check_com_reference(reference: np.ndarray) -> None:
    """``reference`` as the kernels read it: a one-element :data:`COM_REFERENCE` record."""
    if reference.dtype != COM_REFERENCE or reference.shape != (1,):
        raise ValueError(f"a CoM reference must be a one-element COM_REFERENCE record (new_com_reference), got "
                         f"{reference.dtype} {reference.shape}")


# the gaits' own reference buffers, each checked once (a recarray's dtype read and compare costs about
# 1.5 us: every cycle's desired_into, and the quasi-dynamic gait's lift-off goal, pass one of a few)
_checked_references = CheckedOnce(check_com_reference, slots=8)


@dataclass
class ComSegment:
    """One piece of the desired CoM: a transfer (or a hold when start == end).

    Attributes:
        anchor: the anchor foot.
        t0_s: start time [s]; duration_s: transfer time [s].
        start_rel_anchor: (3,) desired CoM at t0 relative to the anchor [m].
        goal_rel_target: (3,) goal relative to the target foot [m].
        target: the target foot (== anchor for a hold or a midpoint goal).
        target_rel_anchor_entry: (3,) target-foot position relative to the anchor at t0 [m].
        midpoint: if True the goal is relative to the midpoint of anchor and target.
        profile: cubic (the paper) or quintic (no acceleration step at the ends).
    """

    anchor: Foot
    t0_s: float
    duration_s: float
    start_rel_anchor: np.ndarray
    goal_rel_target: np.ndarray
    target: Foot
    target_rel_anchor_entry: np.ndarray
    midpoint: bool = False
    profile: ComProfile = ComProfile.CUBIC

    def __post_init__(self) -> None:
        for name in ("start_rel_anchor", "goal_rel_target", "target_rel_anchor_entry"):  # read by index in the kernel
            value = getattr(self, name)
            if np.shape(value) != (3,) or np.asarray(value).dtype != np.float64:
                raise ValueError(f"ComSegment.{name} must be a float64 array of shape (3,), got {value!r}")
        # the kernel's copy (a plain structured array, the kernel's record type: a recarray's field writes
        # cost about 2.3 us each, 74 us a segment); the three arrays become views of it
        rec = np.zeros(1, SEGMENT)
        rec["duration"], rec["midpoint"] = self.duration_s, (1 if self.midpoint else 0)
        rec["quintic"] = 1 if self.profile == ComProfile.QUINTIC else 0
        start, goal, entry = rec["start"][0], rec["goal"][0], rec["target_entry"][0]
        start[:], goal[:], entry[:] = self.start_rel_anchor, self.goal_rel_target, self.target_rel_anchor_entry
        self.start_rel_anchor, self.goal_rel_target, self.target_rel_anchor_entry = start, goal, entry
        self.record = as_kernel_record(rec)

    def desired(self, t_s: float, target_rel_anchor_now: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Desired CoM relative to the anchor, its velocity and acceleration, at ``t_s``."""
        feet = np.zeros((2, 3))
        feet[1] = target_rel_anchor_now
        out = as_kernel_record(np.zeros(1, COM_REFERENCE))  # plain structured: a recarray's fields cost us each
        self.desired_into(t_s, feet, out, anchor=Foot.LEFT, target=Foot.RIGHT)
        return out["rel"][0], out["vel"][0], out["acc"][0]

    def desired_into(self, t_s: float, sole_centres: np.ndarray, out: np.ndarray, anchor: Foot | None = None,
                     target: Foot | None = None) -> None:
        """The controller's form of :meth:`desired`: from the (2, 3) sole centres in G, fill
        ``out`` (a :data:`COM_REFERENCE` record) with the desired CoM relative to the anchor, its
        velocity, its acceleration and the desired CoM in G [m, m/s, m/s^2, m]. ``anchor``,
        ``target``: which rows of ``sole_centres`` are the two feet (None: the segment's own)."""
        _checked_references(out)  # the unchecked kernel writes it (sole_centres: the estimator's)
        segment_reference.unchecked(self.record, t_s - self.t0_s, sole_centres,
                                    int(self.anchor if anchor is None else anchor),
                                    int(self.target if target is None else target), out)


@kernel("void(segment, f8, f8[:, :], i8, i8, reference)", writes=("out",),
        records={"segment": SEGMENT, "reference": COM_REFERENCE})
def segment_reference(segment, elapsed_s, sole_centres, anchor, target, out):
    """``out`` (:data:`COM_REFERENCE`): desired CoM from the anchor [m], velocity [m/s], acceleration [m/s^2],
    and CoM in G [m]; ``elapsed_s`` time since the segment began [s]; ``segment``:
    :attr:`ComSegment.record`; ``anchor``, ``target``: rows of the (2, 3) ``sole_centres`` [m]."""
    g, o = segment[0], out[0]
    rel, vel, acc, pos = o.rel, o.vel, o.acc, o.pos
    duration, start, goal_rel_target, target_entry = g.duration, g.start, g.goal, g.target_entry
    midpoint, quintic = g.midpoint != 0, g.quintic != 0
    if duration <= 0.0:  # a hold
        for i in range(3):
            rel[i], vel[i], acc[i] = start[i], 0.0, 0.0
    else:
        w = min(1.0, max(0.0, elapsed_s / duration))
        h, dh, ddh = quintic_blend(elapsed_s, duration) if quintic else cubic_blend(elapsed_s, duration)
        for i in range(3):
            now = sole_centres[target, i] - sole_centres[anchor, i]
            foot = target_entry[i] + w * (now - target_entry[i])
            delta = (0.5 * foot if midpoint else foot) + goal_rel_target[i] - start[i]
            rel[i], vel[i], acc[i] = start[i] + h * delta, dh * delta, ddh * delta
    for i in range(3):
        pos[i] = sole_centres[anchor, i] + rel[i]


def hold(anchor: Foot, t0_s: float, point_rel_anchor: np.ndarray) -> ComSegment:
    """A constant desired CoM relative to one foot."""
    p = np.asarray(point_rel_anchor, dtype=float).copy()
    return ComSegment(anchor=anchor, t0_s=t0_s, duration_s=0.0, start_rel_anchor=p,
                      goal_rel_target=p, target=anchor, target_rel_anchor_entry=np.zeros(3))


def stance_target(side: Foot, forward_m: float, inward_m: float, height_m: float) -> np.ndarray:
    """The 'stable region' of a stance foot: CoM goal relative to its sole centre [m].

    The left foot's inside is -y, the right foot's +y.
    """
    inward_sign = -1.0 if side == Foot.LEFT else 1.0
    return np.array([forward_m, inward_sign * inward_m, height_m])


def com_outside_foot(com: np.ndarray, foot_corners: np.ndarray) -> bool:
    """Has the CoM left the foot? Tested along gravity: the CoM's horizontal position against
    the horizontal projection of the sole's four corners (cyclic order), in G [m].

    On a tilted sole a test in the sole's own frame would be off by h sin(slope)
    (6.6 cm at 0.76 m and 5 deg), so the projection is taken along gravity.
    """
    x, y = float(com[0]), float(com[1])
    pts = foot_corners[:, :2].tolist()
    signs = []
    for k in range(4):
        (x0, y0), (x1, y1) = pts[k], pts[(k + 1) % 4]
        signs.append((x1 - x0) * (y - y0) - (y1 - y0) * (x - x0))
    return not (all(v >= 0 for v in signs) or all(v <= 0 for v in signs))
