"""Leg odometry: where the robot is in the walk's start frame O, from its own sensors only.

O has the axes of the IMU's reference frame (those of G) and its origin at the midpoint of
the two sole centres at the first cycle. Each foot has an estimated position p_i in O. The
trunk (the origin of G) is where the supporting feet say it is, ``o = sum_i w_i (p_i - s_i)``,
with ``s_i`` the sole centre in G from the encoders and ``w_i`` foot i's share of this
cycle's desired vertical load. Then each foot's estimate moves toward where the kinematics
put it, ``p_i += (1 - w_i) (o + s_i - p_i)``: a foot that carries everything stays (it does
not slip), one that carries nothing (the swing foot) follows the kinematics and lands where
they put it, and in between the lighter foot is the one that gives way. So what a lightly
loaded foot slides, or what a board carries it, is not handed on to the trunk when the
load moves onto that foot. The estimated CoM in O is ``o + r_C`` (docs/design.md,
"Leg odometry").

What it cannot see: a stance foot that slips or a board that moves under it is walked on as
if fixed, and yaw comes from the IMU as it is (a drifting yaw drifts the path).
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.interface.enums import Foot
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import new_record, record_dtype

# the odometry's state (kernels/records.py)
ODOMETRY = record_dtype(
    ("feet", "f8", (2, 3)),  # left, right sole centres in O [m]
    ("com", "f8", 3),        # the estimated CoM in O [m]
    ("started", "i8"),       # 0 until the first cycle fixes O
)


class LegOdometry:
    """The feet and the CoM in O [m]; :meth:`update` once a cycle, after the force distribution."""

    def __init__(self) -> None:
        self.record = new_record(ODOMETRY)
        self.feet, self.com = self.record[0].feet, self.record[0].com  # views: (2, 3) and (3,) in O [m]

    @property
    def started(self) -> bool:
        """Whether O is fixed (after the first update)."""
        return bool(self.record[0].started)

    def update(self, sole_centres: np.ndarray, com: np.ndarray, corner_fz: np.ndarray,
               supporting: np.ndarray) -> None:
        """``sole_centres`` (2, 3) and ``com`` (3,) in G [m] (the estimator's), ``corner_fz``
        (8,) this cycle's desired vertical corner forces [N], ``supporting`` (8,) bool."""
        odometry_step.unchecked(self.record, sole_centres, com, corner_fz, supporting)

    def offset_to(self, foothold: np.ndarray, stance: Foot) -> np.ndarray:
        """A planned ``foothold`` (3,) in O from where the odometry has the ``stance`` foot [m],
        level (blind: at the stance foot's height)."""
        offset = foothold - self.feet[stance]
        offset[2] = 0.0
        return offset


@kernel("void(odometry, f8[:, :], f8[:], f8[:], b1[:])", writes=("odometry",), records={"odometry": ODOMETRY})
def odometry_step(odometry, sole_centres, com, corner_fz, supporting):
    """One cycle of :class:`LegOdometry` on its record ``odometry``."""
    r = odometry[0]
    feet = r.feet
    if r.started == 0:  # O: the midpoint of the soles now
        for i in range(3):
            mid = 0.5 * (sole_centres[0, i] + sole_centres[1, i])
            feet[0, i] = sole_centres[0, i] - mid
            feet[1, i] = sole_centres[1, i] - mid
        r.started = 1
    load = np.zeros(2)
    planted = np.zeros(2, dtype=np.bool_)
    for k in range(8):
        if supporting[k]:
            planted[k // 4] = True
            load[k // 4] += max(corner_fz[k], 0.0)
    total = load[0] + load[1]
    share = np.zeros(2)
    if total > 0.0:
        share[0], share[1] = load[0] / total, load[1] / total
    elif planted[0] and planted[1]:
        share[0] = share[1] = 0.5
    elif planted[0]:
        share[0] = 1.0
    else:
        share[1] = 1.0
    for i in range(3):  # the trunk in O, from the feet that carry it
        o = 0.0
        for f in range(2):
            o += share[f] * (feet[f, i] - sole_centres[f, i])
        for f in range(2):  # each foot moves toward where the kinematics put it, the more the less it carries
            follow = 1.0 if not planted[f] else 1.0 - share[f]
            feet[f, i] += follow * (o + sole_centres[f, i] - feet[f, i])
        r.com[i] = o + com[i]
