"""The ground under each foot as the controller's own kinematics see it, without sole sensors.

In each double support, at the first cycle the landed foot carries a quarter of the desired
load and has come to rest on its ground (its height above the other foot's front corners
moves slower than 1 cm/s; a foot that lands late: the double support's last cycle), the sole
corners in G (the estimator's kinematics: encoders, the IMU's attitude, the model) give

* the height of the landed foot's ground: the other foot stands on ground of a known
  height and slope (0 for both feet at the start), and its front corners (on the ground
  even when it has begun to roll onto its toe) and the landed sole's corners in G differ
  by the step between their grounds;
* the slope under it: the plane through its four corners, its rise along G's x and y as
  angles [deg].

The estimate is made when the next swing lifts off. It reads only what the controller
computes and changes nothing it does; the run log records it on uneven ground and the
figures plot it against the plant's truth.
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.interface.enums import Support
from compliant_walk.controller.swing.contact_estimation import CORNERS_PER_FOOT

#: the landed foot's share of the desired load at which both feet are taken as flat on their
#: ground: loaded enough to have settled, before the other starts to roll onto its toe
LOADED_SHARE = 0.25
STILL_M_S = 0.01  # the landed sole is at rest on its ground when its height above the other moves slower
FRONT_CORNERS = 2  # a foot's first corners are its front ones (names.CORNER_SITES: front left, front right, ...)
#: per foot: ground height [m], slope along x and along y [deg], and the time of the estimate [s] (NaN: none yet)
FIELDS = 4


def sole_plane(corners: np.ndarray) -> tuple[float, float, float]:
    """(mean height [m], slope along x [deg], slope along y [deg]) of the least-squares plane
    z = a + b x + c y through a foot's corners (k, 3) [m]."""
    xy = corners[:, :2] - corners[:, :2].mean(axis=0)
    z = corners[:, 2]
    (b, c), *_ = np.linalg.lstsq(xy, z - z.mean(), rcond=None)
    return float(z.mean()), math.degrees(math.atan(b)), math.degrees(math.atan(c))


class GroundEstimate:
    """Feed :meth:`update` every cycle with the controller's support code, its sole corners
    in G and its desired corner forces; :attr:`value` (2, 4) holds each foot's last
    estimate: ground height [m], slope along x and y [deg], and the time of the corners it
    was made from [s]."""

    def __init__(self) -> None:
        self.value = np.full((2, FIELDS), np.nan)
        self.value[:, 0] = 0.0  # both feet start on the ground the walk is planned on
        self._last_support = int(Support.DOUBLE)
        self._landed = -1  # the foot that landed at this double support's start (-1: none, the start)
        self._corners = np.zeros((2 * CORNERS_PER_FOOT, 3))
        self._time_s = math.nan  # of the snapshot in _corners (NaN: none in this double support)
        self._rel = math.nan  # the landed sole's height above the other's front corners, last cycle [m]
        self._taken = False   # whether this double support's snapshot is final

    def update(self, time_s: float, support: int, corners_g: np.ndarray, corner_force: np.ndarray) -> np.ndarray:
        """One cycle (``corner_force`` (8,) the desired vertical corner forces [N]); returns :attr:`value`."""
        last = self._last_support
        self._last_support = int(support)
        if support == Support.DOUBLE:
            if last != Support.DOUBLE:
                self._landed, self._time_s = 2 - last, math.nan  # the swing foot of the single support that ended
                self._rel, self._taken = math.nan, False
            if self._landed >= 0 and not self._taken:
                k, o = CORNERS_PER_FOOT * self._landed, CORNERS_PER_FOOT * (1 - self._landed)
                rel = float(corners_g[k:k + CORNERS_PER_FOOT, 2].mean() - corners_g[o:o + FRONT_CORNERS, 2].mean())
                loaded = corner_force[k:k + CORNERS_PER_FOOT].sum() >= LOADED_SHARE * corner_force.sum()
                still = abs(rel - self._rel) <= STILL_M_S * (time_s - self._time_s)  # False on the first cycle (NaN)
                self._taken = loaded and still
                self._rel = rel
                self._corners[:] = corners_g  # the last cycle's, until the landed foot is loaded and still
                self._time_s = time_s
            return self.value
        if last == Support.DOUBLE and self._landed >= 0 and not math.isnan(self._time_s):
            foot, other = self._landed, 1 - self._landed
            c = self._corners
            z, sx, sy = sole_plane(c[CORNERS_PER_FOOT * foot:CORNERS_PER_FOOT * (foot + 1)])
            k = CORNERS_PER_FOOT * other
            front = c[k:k + FRONT_CORNERS]  # where the other foot still stands if it rolls onto its toe
            slope = self.value[other, 1] if math.isfinite(self.value[other, 1]) else 0.0
            front_ground = self.value[other, 0] + math.tan(math.radians(slope)) * (
                float(front[:, 0].mean()) - float(c[k:k + CORNERS_PER_FOOT, 0].mean()))
            other_z = float(front[:, 2].mean()) - front_ground  # the other foot's ground height 0, in G
            self.value[foot] = (z - other_z, sx, sy, self._time_s)
        return self.value
