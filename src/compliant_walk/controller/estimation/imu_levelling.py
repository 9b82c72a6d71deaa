"""The IMU's roll and pitch levelled at the start, from the soles standing on the floor.

An IMU whose orientation is off by a small constant tilt (its mounting, its own calibration)
tilts G, and with it every position the estimator gives: the CoM's ground projection moves
by its height times the tilt (1 deg at 0.64 m: 1.1 cm), which the DCM law then holds as if
it were the true CoM's. At the start the robot stands on both feet, flat on the floor; with
the floor taken as level, the soles' normal in G (the IMU's orientation composed with the
leg kinematics) is G's tilt. Over the first ``window_s`` the block averages the two soles'
normals (the cycles where the two agree within ``agree_deg``: both flat on one plane), and
the rotation that takes their mean to G's z is then blended in over another ``window_s`` (a
cubic: the estimate does not step) and kept for the rest of the run. It is a rotation about
a horizontal axis of G, applied to the IMU's orientation on the side of G, which is how a
tilted reference acts; the gyro's rates (trunk frame) are not touched.

Nothing is corrected when the measured tilt is under ``min_deg`` (the soles' own tilt on a
compliant floor: 0.02 deg on the nominal plant, docs/design.md, "The IMU levelled at the
start"), over ``max_deg`` (not an IMU error: a floor that is not level, or feet not flat),
or when fewer than half the window's cycles had the soles agree.
"""

from __future__ import annotations

import math
from enum import Enum

import mujoco
import numpy as np

from compliant_walk.controller.kernels.cubic import cubic_blend


class Levelling(Enum):
    """Where the levelling is."""

    MEASURING = "measuring"  # averaging the soles' normal over the window
    BLENDING = "blending"    # the correction blended in
    LEVELLED = "levelled"    # the correction applied in full from now on
    UNCHANGED = "unchanged"  # nothing corrected (off, or the tilt outside [min_deg, max_deg], or the soles disagreed)


class ImuLevelling:
    """The start's levelling: :meth:`correct` before each pose's kinematics, :meth:`observe` after."""

    def __init__(self, *, window_s: float, min_deg: float, max_deg: float, agree_deg: float = 0.5,
                 enabled: bool = True) -> None:
        """``window_s`` [s]: the averaging and then the blending time; ``min_deg``, ``max_deg``,
        ``agree_deg`` [deg]: see the module docstring; ``enabled=False``: never corrects."""
        if not window_s > 0.0:
            raise ValueError(f"ImuLevelling: window_s must be > 0 s, got {window_s!r}")
        if not 0.0 <= min_deg < max_deg:
            raise ValueError(f"ImuLevelling: need 0 <= min_deg < max_deg [deg], got {min_deg!r}, {max_deg!r}")
        self.window_s, self.min_rad, self.max_rad = window_s, math.radians(min_deg), math.radians(max_deg)
        self.agree_cos = math.cos(math.radians(agree_deg))
        self.state = Levelling.MEASURING if enabled else Levelling.UNCHANGED
        self.start_s: float | None = None
        self.normal_sum = np.zeros(3)  # the soles' normals in G, summed over the agreeing cycles
        self.cycles, self.agreeing = 0, 0
        self.axis = np.zeros(3)    # the correction's axis in G (horizontal, unit)
        self.angle_rad = 0.0       # its full angle [rad] (0: nothing corrected)
        self.measured_rad = 0.0    # the tilt measured, applied or not [rad]
        self._quat = np.zeros(4)   # this cycle's correction (w, x, y, z)
        self._product = np.zeros(4)

    @property
    def settled(self) -> bool:
        """Whether the estimate is as it will stay: levelled in full, or left as it reads."""
        return self.state is Levelling.LEVELLED or self.state is Levelling.UNCHANGED

    @property
    def correction_deg(self) -> float:
        """The tilt corrected [deg] (0 until measured, or when left unchanged)."""
        return math.degrees(self.angle_rad)

    def correct(self, trunk_quat: np.ndarray, time_s: float) -> None:
        """Rotate ``trunk_quat`` (w, x, y, z, in place: the pose's) by this cycle's correction."""
        if self.start_s is None:
            self.start_s = time_s
        state = self.state
        if state is Levelling.MEASURING or state is Levelling.UNCHANGED:
            return
        if state is Levelling.BLENDING:
            elapsed = time_s - self.start_s - self.window_s
            half = 0.5 * cubic_blend(elapsed, self.window_s)[0] * self.angle_rad
            q = self._quat  # from here on the full correction once the blend is done
            q[0] = math.cos(half)
            q[1:] = math.sin(half) * self.axis
            if elapsed >= self.window_s:
                self.state = Levelling.LEVELLED
        mujoco.mju_mulQuat(self._product, self._quat, trunk_quat)
        trunk_quat[:] = self._product

    def observe_corners(self, corners: np.ndarray, time_s: float) -> None:
        """:meth:`observe` with each sole's normal from its four corners in G ((8, 3), four per
        foot, front left, front right, back right, back left: the diagonals' cross product)."""
        if self.state is Levelling.MEASURING:
            self.observe(sole_normal(corners[:4]), sole_normal(corners[4:]), time_s)

    def observe(self, left_normal: np.ndarray, right_normal: np.ndarray, time_s: float) -> None:
        """The two soles' unit normals in G this cycle (the pose :meth:`correct` left, uncorrected
        while measuring)."""
        if self.state is not Levelling.MEASURING:
            return
        self.cycles += 1
        if float(left_normal @ right_normal) >= self.agree_cos:
            self.normal_sum += left_normal + right_normal
            self.agreeing += 1
        if time_s - self.start_s >= self.window_s:
            self._finish()

    def _finish(self) -> None:
        self.state = Levelling.UNCHANGED
        norm = float(np.linalg.norm(self.normal_sum))
        if 2 * self.agreeing < self.cycles or norm == 0.0:
            return
        n = self.normal_sum / norm
        axis = np.array([n[1], -n[0], 0.0])  # n x e_z: the rotation taking n to z
        sin = float(np.linalg.norm(axis))
        angle = self.measured_rad = math.atan2(sin, float(n[2]))
        if not self.min_rad <= angle <= self.max_rad:
            return
        self.axis, self.angle_rad, self.state = axis / sin, angle, Levelling.BLENDING


def sole_normal(corners: np.ndarray) -> np.ndarray:
    """The unit normal, pointing up, of a sole given by its four corners ((4, 3): front left,
    front right, back right, back left)."""
    n = np.cross(corners[0] - corners[2], corners[1] - corners[3])
    n /= np.linalg.norm(n)
    return n if n[2] >= 0.0 else -n
