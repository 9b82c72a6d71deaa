"""The initial standing pose: feet flat, ``step_width_m`` apart, CoM at the walking height
straight above the sole centres. Solved with the controller's leg IK on a scratch MjData.
"""

from __future__ import annotations

import mujoco
import numpy as np

from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.swing.differential_ik import leg_ik
from compliant_walk.robot import names, require_id
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames

SHIPPED_TRUNK_START_M = 0.78  # the shipped robot's first guess of the trunk height above the soles [m]
REACH_FRACTION = 0.99         # a first guess at most this fraction of the straight-leg trunk height


def straight_trunk_height_m(model: mujoco.MjModel, robot: RobotNames) -> float:
    """The trunk's height above the sole centres with the legs straight (the zero pose), trunk level [m]."""
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    data.qpos[:3], data.qpos[3:7] = 0.0, (1.0, 0.0, 0.0, 0.0)
    mujoco.mj_kinematics(model, data)
    soles = [data.site_xpos[require_id(model, mujoco.mjtObj.mjOBJ_SITE, robot.sole_centre_sites[s])] for s in names.SIDES]
    return float(-np.mean([p[2] for p in soles]))


def standing_pose(model: mujoco.MjModel, step_width_m: float, com_height_m: float,
                  iterations: int = 40, robot: RobotNames = TAEMU_NAMES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(joint angles (12,) [rad], base position (3,) [m], base quaternion wxyz).

    The sole centres end at world x = 0, y = +-step_width_m / 2, on the plane z = 0.
    """
    data = mujoco.MjData(model)
    trunk = require_id(model, mujoco.mjtObj.mjOBJ_BODY, robot.trunk_body)
    qpos_adr = [model.jnt_qposadr[require_id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in robot.joints]
    iks = [leg_ik(model, side, robot) for side in names.SIDES]
    # the first guess: the shipped robot's, or lower where straight legs do not reach it
    z_trunk = SHIPPED_TRUNK_START_M if robot == TAEMU_NAMES else min(SHIPPED_TRUNK_START_M,
                                                                     REACH_FRACTION * straight_trunk_height_m(model, robot))
    x_feet = 0.0
    joints = np.zeros(12)
    for _ in range(iterations):
        for side, ik in enumerate(iks):
            y = 0.5 * step_width_m * (1.0 if side == 0 else -1.0)
            sole = np.array([x_feet, y, -z_trunk])
            angles = ik.sole_angles(sole, np.eye(3))
            joints[6 * side + 1:6 * side + 6] = angles
        data.qpos[:] = 0.0
        data.qpos[2] = z_trunk
        data.qpos[3] = 1.0
        data.qpos[qpos_adr] = joints
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        com = data.subtree_com[trunk]
        x_feet += com[0] - x_feet
        z_trunk += com_height_m - com[2]
    base = np.array([-x_feet, 0.0, z_trunk])
    return joints.copy(), base, np.array([1.0, 0.0, 0.0, 0.0])


def start_pose(model: mujoco.MjModel, gait: GaitParams, config: ControllerConfig,
               robot: RobotNames = TAEMU_NAMES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pose a walk of ``gait`` and ``config`` starts from (``simulate()``'s, and
    ``compliant_walk.standing_pose``'s): :func:`standing_pose` at the gait's step width and
    the config's CoM height."""
    return standing_pose(model, gait.step_width_m, config.com_plan.height_m, robot=robot)
