"""(2b) Swing-leg inverse kinematics for any six-joint leg: damped least squares on the
controller's own MjModel.

Used where the closed form of ``swing_ik.py`` does not fit (e.g. a pitch-roll-yaw hip, or
a zero pose with bent links). With the hip yaw held at its angle, the other five joints
place the sole centre (3) and tilt the sole (its roll and pitch about the vertical, 2); the
sole's yaw follows, as in the closed form. Each
call starts from the last solution, so a swing costs a few iterations per cycle.

An iteration is a handful of numpy and MuJoCo calls on arrays of 3 to 36 numbers, so their
dispatch is its cost: the MjData rows are views taken once, the solve calls numpy's LAPACK
gufunc without ``np.linalg.solve``'s wrapper, the step's largest entry is found in floats, and
the bounds are a max and a min (the same arithmetic, bit for bit, as the plain numpy forms).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numba
import numpy as np

from compliant_walk.controller.estimation.estimation import KINEMATIC_STATE
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.rotations import rpy_to_matrix
from compliant_walk.controller.swing import native
from compliant_walk.controller.swing.joint_servo import SERVO
from compliant_walk.controller.swing.retarget import SHIFT
from compliant_walk.controller.swing.swing_cycle import SWING, servo_cycle, sole_target
from compliant_walk.controller.swing.swing_ik import LegIK, NotAnalytic
from compliant_walk.controller.swing.swing_trajectory import SOLE_REFERENCE
from compliant_walk.robot import require_id
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames

DAMPING = 1e-3        # the least-squares damping lambda^2 [m^2]
TOLERANCE = 1e-10     # stop when the squared error is below this [m^2, rad^2]
MAX_ITERATIONS = 20
# per control cycle (warm-started from the last cycle's solution): a looser stop and at most this many
# iterations (a target the leg cannot reach exactly would otherwise take all MAX_ITERATIONS every cycle)
CYCLE_TOLERANCE, CYCLE_ITERATIONS = 1e-8, 3
MIN_STEP_RAD = 1e-7   # stop when an iteration changes no joint by more than this [rad] (the best fit found)
MAX_STEP_RAD = 0.2    # the largest joint change of one iteration [rad]
# the first solve starts from bent knees (a straight leg is singular): hip roll, pitch, knee, ankle pitch, roll [rad]
SEED_RAD = (0.0, -0.4, 0.8, -0.4, 0.0)
_UP = np.array([0.0, 0.0, 1.0])
_UP.flags.writeable = False


class LegBuffers(NamedTuple):
    """What :func:`cycle_solve` reads and writes of one leg's IK, in six arrays (each costs a
    kernel call its unboxing): the scratch MjData's rows (views taken once, which MuJoCo
    writes), the leg's indices, ranges and warm start, the Jacobians' scratch."""

    index: np.ndarray     # (4 + 2 n,) int64: the mjModel's and mjData's addresses, the sole centre site,
                          # POSED, then the leg's n joints in qpos and in the Jacobians' columns
    joints: np.ndarray    # (3, n) the joints' lower and upper limits and the last solution (the warm start) [rad]
    jacobian: np.ndarray  # (2, 3, nv) scratch: the site's translational and rotational Jacobians
    qpos: np.ndarray      # (nq,) the scratch MjData's joint positions
    sole_pos: np.ndarray  # (3,) the sole centre site's position [m]
    sole_rot: np.ndarray  # (3, 3) its orientation


# LegBuffers.index[POSED]: 1 while the scratch MjData's kinematics are those of the warm start (a solve
# that stopped on its tolerance), so the next solve's first mj_kinematics is skipped
POSED = 3
_F8_1, _F8_2, _F8_3, _I8_1 = (numba.types.Array(numba.int64 if t == "i" else numba.float64, n, "A")
                              for t, n in (("f", 1), ("f", 2), ("f", 3), ("i", 1)))
LEG_BUFFERS = numba.types.NamedTuple((_I8_1, _F8_2, _F8_3, _F8_1, _F8_1, _F8_2), LegBuffers)


class DifferentialLegIK:
    """Numerical IK of one leg, in the trunk frame (the trunk at the origin of a scratch MjData)."""

    def __init__(self, model: mujoco.MjModel, side: str, robot: RobotNames = TAEMU_NAMES):
        self.model, self.side = model, side
        self.data = mujoco.MjData(model)
        self.data.qpos[:] = model.qpos0
        self.data.qpos[:3] = 0.0
        self.data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
        joints = [require_id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in robot.leg_joints[side]]
        self.qpos_adr = np.array([model.jnt_qposadr[j] for j in joints[1:]])
        self.dofs = np.array([model.jnt_dofadr[j] for j in joints[1:]])
        self.range = model.jnt_range[joints[1:]].copy()
        self.site = require_id(model, mujoco.mjtObj.mjOBJ_SITE, robot.sole_centre_sites[side])
        n = len(self.dofs)
        limits_q, jacobian = np.empty((3, n)), np.zeros((2, 3, model.nv))  # LegBuffers' joints and jacobian
        limits_q[0], limits_q[1] = self.range[:, 0], self.range[:, 1]
        np.clip(np.array(SEED_RAD), self.range[:, 0], self.range[:, 1], out=limits_q[2])
        self._low, self._high, self.q = limits_q  # views [rad]
        self._jacp, self._jacr = jacobian  # views
        self._damping = DAMPING * np.eye(6)
        self._qpos_adr, self._dofs = self.qpos_adr.astype(np.intp), self.dofs.astype(np.intp)  # numpy's index type
        self._eye3 = np.eye(3)
        self._jac, self._jac_r = np.empty((6, len(self.dofs))), np.empty((3, len(self.dofs)))  # scratch
        self._normal = np.empty((6, 6))  # scratch: J J^T + damping
        # views of the scratch MjData's rows, taken once (each attribute read builds a new view)
        self._qpos = self.data.qpos
        self._sole_pos, self._sole_rot = self.data.site_xpos[self.site], self.data.site_xmat[self.site].reshape(3, 3)
        self.compiled = native.AVAILABLE  # solve_sole_in_g in one kernel (cycle_solve), else in numpy
        index = np.array([model._address, self.data._address, self.site, 0, *self.qpos_adr, *self.dofs], dtype=np.int64)
        self.buffers = LegBuffers(index, limits_q, jacobian, self._qpos, self._sole_pos, self._sole_rot)
        trunk = require_id(model, mujoco.mjtObj.mjOBJ_BODY, robot.trunk_body)
        mujoco.mj_kinematics(model, self.data)
        zero = self.data.site_xpos[self.site].copy()
        hip = self.data.xanchor[joints[2]].copy()
        self.max_reach_m = float(np.linalg.norm(zero - hip))  # hip to sole centre at the zero pose (straight)
        self.trunk = trunk

    def sole_angles(self, sole_in_trunk_m: np.ndarray, foot_rot_in_trunk: np.ndarray,
                    vertical_in_trunk: np.ndarray = _UP, tolerance: float = TOLERANCE,
                    iterations: int = MAX_ITERATIONS) -> np.ndarray:
        """Joint angles (hip roll, hip pitch, knee, ankle pitch, ankle roll) [rad] that put
        the sole centre at ``sole_in_trunk_m`` [m] and give the foot the tilt (roll and
        pitch about the vertical ``vertical_in_trunk``) of ``foot_rot_in_trunk``, trunk frame;
        the foot's yaw follows from the held hip yaw. Stops once the squared error is below
        ``tolerance`` [m^2, rad^2] or after ``iterations``."""
        self._iterate(sole_in_trunk_m, foot_rot_in_trunk, vertical_in_trunk, tolerance, iterations)
        return self.q.copy()

    def _iterate(self, sole_in_trunk_m: np.ndarray, foot_rot_in_trunk: np.ndarray, vertical_in_trunk: np.ndarray,
                 tolerance: float, iterations: int) -> None:
        """:meth:`sole_angles` into ``self.q``, the solution the next call starts from."""
        m, d, q = self.model, self.data, self.q
        self.buffers.index[POSED] = 0  # the scratch MjData posed here
        target = np.asarray(sole_in_trunk_m, dtype=float)
        up = np.asarray(vertical_in_trunk, dtype=float)
        up_in_foot = np.asarray(foot_rot_in_trunk, dtype=float).T @ up  # the vertical, desired foot frame
        project = self._eye3 - up[:, None] * up  # I - up up^T: rotations about the vertical are left free
        error = np.empty(6)
        error_pos = error[:3]  # a view
        jac, jac_r, normal, dofs = self._jac, self._jac_r, self._normal, self._dofs
        jac_p, jac_rotation = jac[:3], jac[3:]  # views
        qpos, qpos_adr, sole_pos, sole_rot = self._qpos, self._qpos_adr, self._sole_pos, self._sole_rot
        x, y, z = up.tolist()
        for _ in range(iterations):
            qpos[qpos_adr] = q
            mujoco.mj_kinematics(m, d)
            np.subtract(target, sole_pos, out=error_pos)
            # the rotation that turns the desired foot's vertical, as the foot now holds it, onto the vertical
            u0, u1, u2 = (sole_rot @ up_in_foot).tolist()
            error[3], error[4], error[5] = u1 * z - u2 * y, u2 * x - u0 * z, u0 * y - u1 * x  # u x up, in floats
            if error @ error < tolerance:
                break
            mujoco.mj_comPos(m, d)
            mujoco.mj_jacSite(m, d, self._jacp, self._jacr, self.site)
            self._jacp.take(dofs, 1, jac_p)  # the leg's columns
            self._jacr.take(dofs, 1, jac_r)
            np.matmul(project, jac_r, out=jac_rotation)
            np.matmul(jac, jac.T, out=normal)
            np.add(normal, self._damping, out=normal)
            step = jac.T @ np.linalg.solve(normal, error)  # raises LinAlgError where singular
            steps = step.tolist()
            if math.isnan(sum(steps)):  # a nan target
                raise np.linalg.LinAlgError("Singular matrix")
            largest = max(map(abs, steps))  # np.abs(step).max(), in floats
            if largest > MAX_STEP_RAD:
                step *= MAX_STEP_RAD / largest
            np.minimum(np.maximum(q + step, self._low, out=q), self._high, out=q)  # np.clip's arithmetic
            if largest < MIN_STEP_RAD:
                break

    def seed(self, q: np.ndarray) -> None:
        """Start the next solve from ``q`` (5,) [rad] (clipped to the joint ranges): at lift-off the
        leg's measured angles, the solution of the sole's pose there."""
        np.clip(q, self.range[:, 0], self.range[:, 1], out=self.q)
        self.buffers.index[POSED] = 0

    def solve_sole_in_g(self, sole_g: np.ndarray, roll_pitch_yaw: np.ndarray, trunk_rot: np.ndarray,
                        q: np.ndarray) -> None:
        """As ``LegIK.solve_sole_in_g``: ``q`` (5,) for the sole centre at ``sole_g`` [m] with
        the roll and pitch of Rz(yaw) Ry(pitch) Rx(roll), both in G, given the trunk orientation in G."""
        if self.compiled:
            if not cycle_solve.unchecked(self.buffers, sole_g, roll_pitch_yaw, trunk_rot, q):
                raise np.linalg.LinAlgError("Singular matrix")
            return
        foot_t = trunk_rot.T @ rpy_to_matrix(*roll_pitch_yaw[:3].tolist())
        self._iterate(trunk_rot.T @ sole_g, foot_t, trunk_rot[2], CYCLE_TOLERANCE, CYCLE_ITERATIONS)
        q[:] = self.q


if native.AVAILABLE:
    @kernel("b1(leg, f8[:], f8[:], f8[:, :], f8[:])", writes=("leg", "q_out"), records={"leg": LEG_BUFFERS})
    def cycle_solve(leg, sole_g, roll_pitch_yaw, trunk_rot, q_out):
        """:meth:`DifferentialLegIK.solve_sole_in_g` (CYCLE_TOLERANCE, CYCLE_ITERATIONS) as one
        kernel, its arithmetic :meth:`DifferentialLegIK._iterate`'s step for step: MuJoCo's
        kinematics and Jacobian on the scratch MjData of ``leg`` (:class:`LegBuffers`), numpy's
        BLAS and LAPACK calls for the products and the solve (native.py), so its ``q`` (the warm
        start, updated) and ``q_out`` get the same bits. False where the solve failed."""
        index, qpos, sole_pos, sole_rot = leg.index, leg.qpos, leg.sole_pos, leg.sole_rot
        model, data, site, n = index[0], index[1], index[2], leg.joints.shape[1]
        qpos_adr, dofs = index[POSED + 1:POSED + 1 + n], index[POSED + 1 + n:POSED + 1 + 2 * n]
        low, high, q, jacp, jacr = leg.joints[0], leg.joints[1], leg.joints[2], leg.jacobian[0], leg.jacobian[1]
        foot_t, target, up_in_foot, u = np.empty((3, 3)), np.empty(3), np.empty(3), np.empty(3)
        native.matmat(trunk_rot.T, rpy_to_matrix(roll_pitch_yaw[0], roll_pitch_yaw[1], roll_pitch_yaw[2]), foot_t)
        native.matvec(trunk_rot.T, sole_g, target)
        up = trunk_rot[2]
        native.matvec(foot_t.T, up, up_in_foot)
        project = np.empty((3, 3))  # I - up up^T
        for i in range(3):
            for j in range(3):
                project[i, j] = (1.0 if i == j else 0.0) - up[i] * up[j]
        x, y, z = up[0], up[1], up[2]
        error, jac, jac_r, normal = np.empty(6), np.empty((6, n)), np.empty((3, n)), np.empty((6, 6))
        solution, step = np.empty(6), np.empty(n)
        for iteration in range(CYCLE_ITERATIONS):
            if iteration > 0 or index[POSED] == 0:  # else qpos holds q and MuJoCo's kinematics are its already
                for k in range(n):
                    qpos[qpos_adr[k]] = q[k]
                native.kinematics(model, data)
            index[POSED] = 0
            for i in range(3):
                error[i] = target[i] - sole_pos[i]
            native.matvec(sole_rot, up_in_foot, u)
            error[3], error[4], error[5] = u[1] * z - u[2] * y, u[2] * x - u[0] * z, u[0] * y - u[1] * x
            if native.dot(error, error) < CYCLE_TOLERANCE:
                index[POSED] = 1
                break
            native.site_jacobian(model, data, jacp, jacr, site)
            for i in range(3):
                for k in range(n):
                    jac[i, k] = jacp[i, dofs[k]]
                    jac_r[i, k] = jacr[i, dofs[k]]
            native.matmat(project, jac_r, jac[3:])
            native.matmat(jac, jac.T, normal)
            for i in range(6):
                for j in range(6):
                    normal[i, j] = normal[i, j] + (DAMPING if i == j else 0.0)
            native.solve(normal, error, solution)
            native.matvec(jac.T, solution, step)
            total, largest = 0.0, 0.0
            for k in range(n):
                total += step[k]
                largest = max(largest, abs(step[k]))
            if math.isnan(total):
                return False
            if largest > MAX_STEP_RAD:
                scale = MAX_STEP_RAD / largest
                for k in range(n):
                    step[k] *= scale
            for k in range(n):  # np.maximum, then np.minimum (nan kept)
                v = q[k] + step[k]
                v = v if (v >= low[k] or v != v) else low[k]
                q[k] = v if (v <= high[k] or v != v) else high[k]
            if largest < MIN_STEP_RAD:
                break
        for k in range(n):
            q_out[k] = q[k]
        return True

    @kernel("b1(f8, swing, shift, state, servo, leg, f8[:], sole)", writes=("swing", "leg", "tau", "sole"),
            records={"swing": SWING, "shift": SHIFT, "state": KINEMATIC_STATE, "servo": SERVO, "leg": LEG_BUFFERS,
                     "sole": SOLE_REFERENCE})
    def differential_cycle(elapsed_s, swing, shift, state, servo, leg, tau, sole):
        """SwingLeg's (2a)-(2c) for a leg this IK solves, in one call: swing_cycle.sole_target (the
        sole target swing_cycle's closed form solves for), at a swing's first cycle the warm start
        seeded from the measured leg (:meth:`DifferentialLegIK.seed`: numpy's clip),
        :func:`cycle_solve` into ``q_des`` of ``swing``, then swing_cycle.servo_cycle into ``tau``.
        False where the solve failed (nothing added to ``tau``)."""
        sole_target(elapsed_s, swing, shift, state, sole)
        b, k, ref = swing[0], state[0], sole[0]
        if b.has_prev == 0:
            low, high, q = leg.joints[0], leg.joints[1], leg.joints[2]
            for i in range(q.shape[0]):
                x = k.joint_pos[b.first_joint + i]
                x = x if (x != x or x > low[i]) else low[i]
                q[i] = x if (x != x or x < high[i]) else high[i]
            leg.index[POSED] = 0
        if not cycle_solve(leg, ref.pos, ref.rpy, k.trunk_rot, b.q_des):
            return False
        servo_cycle(elapsed_s, swing, servo, state, tau)
        return True


def leg_ik(model: mujoco.MjModel, side: str, robot: RobotNames = TAEMU_NAMES):
    """The closed-form IK where the leg fits it, else the differential one."""
    try:
        return LegIK(model, side, robot)
    except NotAnalytic:
        return DifferentialLegIK(model, side, robot)
