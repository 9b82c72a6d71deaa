"""Whether a robot's joints can carry the static gait: the joint torques of two poses, from
the model alone (gravity and the ground's wrench in equilibrium, no motion):

- standing: feet flat ``step_width_m`` apart, the CoM at the walking height between them;
- single support: the CoM over one sole (inward of its centre as the gait's target), the
  other foot lifted ``lift_height_m`` (as far as its joints let it).

Each joint's static torque is the larger of the two; its demand that times ``WALK_HEADROOM``
for what the walk adds (the regulator's corrections, the swing leg's acceleration: TaeMu's,
TALOS's and the G1's largest torques on level ground are within 1.15 x their static ones);
its margin is the share of its torque limit the demand leaves. A joint whose static torque
exceeds its limit cannot carry the gait; one with a negative margin carries it at its limit
(it saturates while walking). The hip yaws are locked while walking and are left out.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from compliant_walk.robot import require_id
from compliant_walk.robot.robot_names import LEG, SIDES, RobotNames

WALK_HEADROOM = 1.2   # demand = static torque x this (the static gait's measured peaks: within it)
POSE_ITERATIONS = 60
POSE_TOL_M = 1e-3     # the CoM and the supporting soles within this of their targets [m, rad]
DAMPING = 1e-4        # the least-squares damping [m^2]
SWING_WEIGHT = 0.1    # the lifted foot's weight against the others' (it may not reach its target)
# the first guess of each leg (hip roll, hip pitch, knee, ankle pitch, ankle roll) [rad]: bent knees
SEED_RAD = (0.0, -0.4, 0.8, -0.4, 0.0)


@dataclass(frozen=True)
class JointDemand:
    """One leg joint: its torque limit and the static torques of the two poses [N m]."""

    joint: str
    limit_nm: float
    standing_nm: float
    single_nm: float

    @property
    def static_nm(self) -> float:
        return max(abs(self.standing_nm), abs(self.single_nm))

    @property
    def demand_nm(self) -> float:
        return WALK_HEADROOM * self.static_nm

    @property
    def margin(self) -> float:
        """1 - demand / limit: negative where the joint cannot carry the gait."""
        return 1.0 - self.demand_nm / self.limit_nm


@dataclass(frozen=True)
class TorqueCheck:
    joints: tuple[JointDemand, ...]
    reached: bool  # the CoM and the supporting soles of every pose within POSE_TOL_M of their targets

    @property
    def worst(self) -> JointDemand:
        return min(self.joints, key=lambda j: j.margin)

    @property
    def feasible(self) -> bool:
        """Every joint carries the static poses (within its limit; the poses as near as the joints reach)."""
        return all(j.static_nm <= j.limit_nm for j in self.joints)

    @property
    def comfortable(self) -> bool:
        """Every joint carries the demand of the walk (no negative margin)."""
        return self.worst.margin >= 0.0


def _pose(model, robot: RobotNames, width: float, height: float, support: int | None, lift: float,
          offset: tuple[float, float] = (0.0, 0.0), feet_x: tuple[float, float] = (0.0, 0.0), clip: bool = True):
    """(MjData posed, reached): the trunk level, the soles flat ``width`` apart about y = 0
    (the left and right at ``feet_x``),
    the CoM at ``height`` above them over the support (None: both feet) at x = 0; the other
    foot ``lift`` up as far as its joints let it. Damped least squares on the base position
    and the leg joints (the hip yaws at 0)."""
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
    trunk = require_id(model, mujoco.mjtObj.mjOBJ_BODY, robot.trunk_body)
    joints = [require_id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in robot.joints]
    free = [j for j in joints if j not in {joints[0], joints[LEG]}]
    qadr = np.array([model.jnt_qposadr[j] for j in free])
    dofs = np.array([0, 1, 2] + [int(model.jnt_dofadr[j]) for j in free])
    ranges = model.jnt_range[free]
    for k, kind_q in enumerate(SEED_RAD * 2):
        data.qpos[qadr[k]] = np.clip(kind_q, *ranges[k]) if model.jnt_limited[free[k]] else kind_q
    sites = [require_id(model, mujoco.mjtObj.mjOBJ_SITE, robot.sole_centre_sites[s]) for s in SIDES]
    own = [np.r_[np.zeros(3), np.arange(10) // 5 == s] for s in range(2)]  # each leg's columns
    feet_y = (0.5 * width, -0.5 * width)
    target_x = 0.0 if support is None else offset[0]
    target_y = 0.0 if support is None else feet_y[support] - np.sign(feet_y[support]) * offset[1]
    data.qpos[:3] = (0.0, -0.0, height)
    jp, jr, jc = np.zeros((3, model.nv)), np.zeros((3, model.nv)), np.zeros((3, model.nv))
    reached = False
    for _ in range(POSE_ITERATIONS):  # till the supporting soles and the CoM are within 0.1 POSE_TOL_M
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        rows, res, weights = [], [], []  # residuals: each sole (position, orientation), the CoM
        for s in range(2):
            lifted = support is not None and s != support
            target = np.array([feet_x[s], feet_y[s], lift if lifted else 0.0])
            mujoco.mj_jacSite(model, data, jp, jr, sites[s])
            rot = data.site_xmat[sites[s]].reshape(3, 3)
            rot_err = 0.5 * sum(np.cross(rot[:, i], np.eye(3)[i]) for i in range(3))
            block = np.vstack([jp[:, dofs], jr[:2, dofs]])  # the sole's yaw follows (the hip yaw held)
            if lifted:  # the lifted foot moves its own leg only: the rest stands as if it were not there
                block[:, own[s] == 0] = 0.0
            rows.append(block)
            res += [target - data.site_xpos[sites[s]], rot_err[:2]]
            weights += [SWING_WEIGHT if lifted else 1.0] * 5
        mujoco.mj_jacSubtreeCom(model, data, jc, trunk)
        com = data.subtree_com[trunk]
        rows.append(jc[:, dofs].copy())
        res.append(np.array([target_x, target_y, height]) - com)
        weights += [1.0] * 3
        jac, err, w = np.vstack(rows), np.concatenate(res), np.array(weights)
        standing = slice(None) if support is None else np.r_[5 * support:5 * support + 5, 10:13]
        worst = float(np.abs(err[standing]).max())
        reached = worst < POSE_TOL_M
        if worst < 0.1 * POSE_TOL_M:
            break
        step = np.linalg.solve(jac.T @ (w[:, None] * jac) + DAMPING * np.eye(len(dofs)), jac.T @ (w * err))
        data.qpos[:3] += step[:3]
        q = data.qpos[qadr] + step[3:]
        limited = model.jnt_limited[free].astype(bool) & clip
        q[limited] = np.clip(q[limited], ranges[limited, 0], ranges[limited, 1])
        data.qpos[qadr] = q
    mujoco.mj_kinematics(model, data)
    return data, reached


def _static_torques(model, data, robot: RobotNames, support: int | None) -> np.ndarray:
    """(12,) leg joint torques [N m] holding ``data``'s pose still on the supporting sole(s)."""
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
    bias = data.qfrc_bias.copy()  # gravity (no velocity)
    feet = [0, 1] if support is None else [support]
    jac = []
    for s in feet:
        site = require_id(model, mujoco.mjtObj.mjOBJ_SITE, robot.sole_centre_sites[SIDES[s]])
        jp, jr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, jp, jr, site)
        jac.append(np.vstack([jp, jr]))
    jac_all = np.vstack(jac)  # (6 k, nv): the wrenches at the sole centres
    wrench = np.linalg.lstsq(jac_all[:, :6].T, bias[:6], rcond=None)[0]
    dofs = [model.jnt_dofadr[require_id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in robot.joints]
    return bias[dofs] - jac_all[:, dofs].T @ wrench


def torque_check(model, robot: RobotNames, step_width_m: float, com_height_m: float, lift_height_m: float,
                 stance_com_m: tuple[float, float] = (0.0, 0.0)) -> TorqueCheck:
    """The demands of the static gait on each leg joint but the hip yaws (module docstring);
    ``stance_com_m``: the single-support CoM target ahead of and inward of the sole centre [m]."""
    acts = [require_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, m) for m in robot.motors]
    limits = model.actuator_ctrlrange[acts, 1]
    standing, ok_standing = _pose(model, robot, step_width_m, com_height_m, None, 0.0)
    tau_standing = _static_torques(model, standing, robot, None)
    tau_single = np.zeros(2 * LEG)
    reached = ok_standing
    for s in range(2):
        pose, ok = _pose(model, robot, step_width_m, com_height_m, s, lift_height_m, stance_com_m)
        reached = reached and ok
        tau = _static_torques(model, pose, robot, s)
        tau_single = np.where(np.abs(tau) > np.abs(tau_single), tau, tau_single)
    locked = set(robot.locked_joints)
    joints = tuple(JointDemand(j, float(limits[i]), float(tau_standing[i]), float(tau_single[i]))
                   for i, j in enumerate(robot.joints) if j not in locked)
    return TorqueCheck(joints=joints, reached=reached)
