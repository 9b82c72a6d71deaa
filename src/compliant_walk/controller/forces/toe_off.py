"""Toe-off: in a double support, the leaving foot's heel lifts and the foot supports on its toe line.

A flat rear foot far behind the hip needs the ankle's whole dorsiflexion range; on that limit
the joint, not the torques of eq. (6), sets the foot's CoP, and the heel load the force
distribution asks for becomes a toe load (docs/design.md, "Toe-off and a heel-to-toe VRP"). Once the leaving
foot's ankle pitch comes within ``margin_rad`` of its dorsiflexion limit (the lower end of the
joint's range), the rest of that double support treats the foot as two corners: its heel
corners stop supporting (bounds 0, left out of the support polygon the DCM law clips its CoP
to), its toe corners take the heels' share of any bound below the unbounded. The foot then
rotates about its toe line under the ankle's push, so the ankle leaves its limit. The swing
that follows starts from the foot as it stands (its measured pitch).

The trigger is the robot's own: its ankle range and the measured joint angle. Off by default
(``controller.forces.toe_off``).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from compliant_walk.controller.forces.contact_schedule import HEELS, TOES, UNBOUNDED_N, CornerBounds
from compliant_walk.controller.interface.enums import DOUBLE, LEFT, RIGHT
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.planning.gait_sequencer import Phase
from compliant_walk.robot import require_id
from compliant_walk.robot.robot_names import LEG, RobotNames

ANKLE_PITCH = 4  # a leg's ankle pitch joint, in RobotNames.joints' order (hip yaw, roll, pitch, knee, ankle pitch, roll)
_FOOT_INDEX_OF = {LEFT: 0, RIGHT: 1}


def dorsiflexion_limits_rad(model: mujoco.MjModel, names: RobotNames) -> np.ndarray:
    """(2,) the left and right ankle pitch's lower joint limit [rad] (toe up, the shank leaning
    forward over a flat foot); -inf for an unlimited joint."""
    limits = np.full(2, -math.inf)
    for foot in range(2):
        joint = require_id(model, mujoco.mjtObj.mjOBJ_JOINT, names.joints[LEG * foot + ANKLE_PITCH])
        if model.jnt_limited[joint]:
            limits[foot] = float(model.jnt_range[joint, 0])
    return limits


class ToeOff:
    """Which foot is on its toes this cycle, and the corner bounds of a foot on its toe line."""

    def __init__(self, limits_rad: np.ndarray, margin_rad: float, push_nm_rad: float = 0.0, ramp_s: float = 0.0):
        """``limits_rad`` (2,): each ankle's dorsiflexion limit [rad] (:func:`dorsiflexion_limits_rad`);
        ``margin_rad`` [rad] > 0: how near that limit the leaving ankle starts the toe-off;
        ``push_nm_rad`` [N m/rad] >= 0: the push-off, a plantarflexion torque on the toe-off
        ankle of this stiffness times how far its pitch is past the trigger (:meth:`add_push`);
        ``ramp_s`` [s]: the heel corners' load falls linearly to 0 over this time from the trigger
        (0: at once)."""
        if not margin_rad > 0.0 or not push_nm_rad >= 0.0:
            raise ValueError(f"margin_rad must be > 0 and push_nm_rad >= 0, got {margin_rad!r}, {push_nm_rad!r}")
        self.push_nm_rad, self.ramp_s = push_nm_rad, ramp_s
        self.started_s = 0.0  # the double support's elapsed time at the trigger [s]
        self.heel_start = np.zeros(2)  # the toe-off foot's heel corner loads at the trigger [N]
        self.trigger_rad = np.asarray(limits_rad, dtype=float) + margin_rad  # (2,) toe-off at or below [rad]
        self.foot = -1  # the foot on its toes in this double support (0 left, 1 right), -1: none
        self._phase: Phase | None = None  # the double support it was decided in
        self._ankles = (ANKLE_PITCH, LEG + ANKLE_PITCH)
        self.lower, self.upper = np.zeros(8), np.zeros(8)
        self.supporting = np.zeros(8, dtype=np.bool_)
        self.count = 0  # toe-offs started
        # the kernel's first call builds numba's dispatch caches (10-130 us): here, not in the first toe-off
        toe_line_bounds_into(self.lower, self.upper, self.supporting, self.lower, self.upper, self.supporting, 0, 0.0,
                             self.heel_start)

    @classmethod
    def of(cls, model: mujoco.MjModel, names: RobotNames, margin_rad: float, push_nm_rad: float = 0.0,
           ramp_s: float = 0.0) -> ToeOff:
        """A toe-off on the robot ``model`` (named by ``names``)."""
        return cls(dorsiflexion_limits_rad(model, names), margin_rad, push_nm_rad, ramp_s)

    def add_push(self, tau: np.ndarray, joint_pos: np.ndarray) -> None:
        """Add the push-off to ``tau`` (12,) [N m] (RobotNames.joints' order): on the toe-off foot's
        ankle pitch, ``push_nm_rad`` times how far below the trigger its pitch (``joint_pos`` [rad]) is."""
        if self.foot < 0 or self.push_nm_rad <= 0.0:
            return
        ankle = self._ankles[self.foot]
        tau[ankle] += self.push_nm_rad * max(0.0, self.trigger_rad[self.foot] - joint_pos[ankle])

    def update(self, phase: Phase, elapsed_s: float, joint_pos: np.ndarray, loads: np.ndarray | None = None) -> int:
        """The foot on its toes this cycle (0 left, 1 right, -1 none): the foot that lifts at the
        end of this double support once its ankle pitch (``joint_pos`` (12,) [rad], RobotNames.joints'
        order) has come within the margin of its limit; it stays on its toes until lift-off.
        ``elapsed_s`` [s]: time into the phase; ``loads`` (8,) [N]: last cycle's corner loads, whence
        the heels' ramp starts (None: from their bounds)."""
        if phase.kind != DOUBLE or phase.lifts_next is None or not math.isfinite(phase.duration_s):
            self.foot, self._phase = -1, None
            return -1
        if phase is not self._phase:
            self.foot, self._phase = -1, phase
        if self.foot < 0:
            foot = _FOOT_INDEX_OF[phase.lifts_next]
            if joint_pos[self._ankles[foot]] <= self.trigger_rad[foot]:
                self.foot, self.started_s = foot, elapsed_s
                self.heel_start[:] = -1.0 if loads is None else loads[[4 * foot + k for k in HEELS]]
                self.count += 1
        return self.foot

    def bounds(self, bounds: CornerBounds, elapsed_s: float = math.inf) -> CornerBounds:
        """``bounds`` with the toe-off foot (:attr:`foot`, >= 0) going onto its toe line, ``elapsed_s`` [s]
        into the phase, in this object's buffers (valid until the next call)."""
        left = 0.0 if self.ramp_s <= 0.0 else 1.0 - (elapsed_s - self.started_s) / self.ramp_s
        toe_line_bounds_into(self.lower, self.upper, self.supporting, bounds.lower, bounds.upper, bounds.supporting,
                             self.foot, min(1.0, max(0.0, left)), self.heel_start)
        return CornerBounds(self.lower, self.upper, bounds.feet, self.supporting, bounds.start, bounds.leaving)


@kernel("void(f8[:], f8[:], b1[:], f8[:], f8[:], b1[:], i8, f8, f8[:])", writes=("lower", "upper", "supporting"))
def toe_line_bounds_into(lower, upper, supporting, src_lower, src_upper, src_supporting, foot, scale, heel_start):
    """The (8,) bounds [N] and support mask of ``src_*`` with ``foot``'s heel corners ramped off: at
    ``scale`` (1 to 0) a heel corner's lower bound is ``scale`` times its own, its upper ``scale`` times
    its load at the start (``heel_start`` (2,) [N], < 0: its own upper bound), no looser than its own;
    at 0 it is unsupported (both bounds 0). Each toe corner is bounded by its own upper bound plus
    half of the heels' (unbounded stays unbounded)."""
    for k in range(8):
        lower[k], upper[k], supporting[k] = src_lower[k], src_upper[k], src_supporting[k]
    base = 4 * foot
    heels = src_upper[base + HEELS[0]] + src_upper[base + HEELS[1]]
    for k in TOES:
        if src_upper[base + k] < UNBOUNDED_N:
            upper[base + k] = min(UNBOUNDED_N, src_upper[base + k] + 0.5 * heels)
    for j in range(2):
        k = base + HEELS[j]
        if scale <= 0.0:
            lower[k] = upper[k] = 0.0
            supporting[k] = False
        else:
            start = src_upper[k] if heel_start[j] < 0.0 else max(heel_start[j], src_lower[k])
            lower[k] = scale * src_lower[k]
            upper[k] = min(src_upper[k], max(scale * start, lower[k]))
