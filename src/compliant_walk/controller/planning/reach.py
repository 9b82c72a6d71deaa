"""How high the CoM may walk so that the swing leg reaches its foothold with a bent knee.

A wide or long step puts the foothold near the end of the swing leg's reach: at the
walking height of 0.76 m a static step 0.40 m wide touched down with the knee at 2 degrees
(the paper's 0.30 m: 30 degrees), the straight leg then propped the CoM up and the robot
fell in the first step. The controller therefore walks lower when the plan needs it
(docs/design.md, "Gait values that walk"):

    d^2 = dx^2 + dy^2 + (h - c - a)^2 <= t^2 + s^2 + 2 t s cos(knee_min)

with the swing hip at the CoM's goal over the stance foot (``forward_m`` ahead of its sole
centre, ``inward_m`` toward the swing side), offset by the hip's half width and by the
hip's place below and behind the whole-body CoM (``c``, ``cx``); the ankle above the planned
foothold (its sole centre ``a`` above the ground, ``sole_ahead`` behind it); thigh ``t`` and
shank ``s``. All lengths come from the controller's own model, once, at construction.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.robot import names, require_id
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames

LOWEST_COM_FRACTION = 0.75  # the CoM is lowered to no less than this fraction of com_height_m


@dataclass(frozen=True)
class LegGeometry:
    """Lengths of the left leg [m], from the model in its standing keyframe (or qpos0):
    ``thigh_m`` hip pitch axis to knee axis, ``shank_m`` knee to ankle pitch axis,
    ``hip_half_width_m`` the hip's lateral offset from the trunk, ``ankle_height_m`` the
    ankle axis above the sole centre, ``sole_ahead_m`` the sole centre ahead of the ankle,
    ``com_above_hip_m`` and ``com_ahead_of_hip_m`` the whole-body CoM from the hip."""

    thigh_m: float
    shank_m: float
    hip_half_width_m: float
    ankle_height_m: float
    sole_ahead_m: float
    com_above_hip_m: float
    com_ahead_of_hip_m: float

    @classmethod
    def from_model(cls, model: mujoco.MjModel, robot: RobotNames = TAEMU_NAMES) -> LegGeometry:
        data = mujoco.MjData(model)
        try:
            data.qpos[:] = model.key(robot.stand_keyframe).qpos
        except KeyError:
            data.qpos[:] = model.qpos0
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        side = names.SIDES[0]
        leg = robot.leg_joints[side]  # hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll
        hip, knee, ankle = (data.xanchor[require_id(model, mujoco.mjtObj.mjOBJ_JOINT, leg[k])].copy() for k in (2, 3, 4))
        sole = data.site_xpos[require_id(model, mujoco.mjtObj.mjOBJ_SITE, robot.sole_centre_sites[side])]
        trunk = require_id(model, mujoco.mjtObj.mjOBJ_BODY, robot.trunk_body)
        com = data.subtree_com[trunk]
        return cls(thigh_m=float(np.linalg.norm(knee - hip)), shank_m=float(np.linalg.norm(ankle - knee)),
                   hip_half_width_m=float(abs(hip[1] - data.xpos[trunk][1])),
                   ankle_height_m=float(ankle[2] - sole[2]), sole_ahead_m=float(sole[0] - ankle[0]),
                   com_above_hip_m=float(com[2] - hip[2]), com_ahead_of_hip_m=float(com[0] - hip[0]))

    def reach_m(self, knee_rad: float) -> float:
        """Hip pitch axis to ankle axis with the knee bent ``knee_rad`` [m]."""
        t, s = self.thigh_m, self.shank_m
        return math.sqrt(t * t + s * s + 2.0 * t * s * math.cos(knee_rad))

    def touchdown_offsets(self, step_length_m: float, step_width_m: float, forward_m: float,
                          inward_m: float) -> tuple[float, float]:
        """Horizontal swing hip to ankle at touchdown (dx, dy) [m]: the CoM ``forward_m`` ahead
        of the stance sole centre and ``inward_m`` toward the swing side, the foothold
        ``step_length_m`` ahead and ``step_width_m`` aside. A foothold behind the hip counts
        as under it (dx = 0): a leg reaching back is bounded by its hip, not its knee, and
        walking lower made a static step of -0.2 m fall where 0.76 m walks."""
        dx = max(0.0, step_length_m - self.sole_ahead_m - (forward_m - self.com_ahead_of_hip_m))
        dy = step_width_m - inward_m - self.hip_half_width_m
        return dx, dy

    def touchdown_knee_rad(self, com_height_m: float, dx: float, dy: float) -> float:
        """The swing knee at touchdown with the CoM ``com_height_m`` above the ground [rad]
        (0: straight, or the foothold out of reach)."""
        dz = com_height_m - self.com_above_hip_m - self.ankle_height_m
        t, s = self.thigh_m, self.shank_m
        cos_knee = (dx * dx + dy * dy + dz * dz - t * t - s * s) / (2.0 * t * s)
        return math.acos(min(1.0, max(-1.0, cos_knee)))

    def com_height_for(self, knee_min_rad: float, dx: float, dy: float) -> float:
        """The highest CoM [m] at which the foothold (dx, dy) is reached with the knee bent
        at least ``knee_min_rad``; 0 when no height reaches it."""
        room = self.reach_m(knee_min_rad) ** 2 - dx * dx - dy * dy
        if room <= 0.0:
            return 0.0
        return math.sqrt(room) + self.com_above_hip_m + self.ankle_height_m


def reach_com_height(geometry: LegGeometry, step_length_m: float, step_width_m: float, forward_m: float,
                     inward_m: float, com_height_m: float, knee_min_deg: float, floor_m: float) -> float:
    """The walking CoM height [m]: ``com_height_m``, lowered (to no less than ``floor_m``)
    so that the swing knee is bent at least ``knee_min_deg`` at touchdown."""
    dx, dy = geometry.touchdown_offsets(step_length_m, step_width_m, forward_m, inward_m)
    needed = geometry.com_height_for(math.radians(knee_min_deg), dx, dy)
    return max(floor_m, min(com_height_m, needed))


def walking_config(config: ControllerConfig, gait: GaitParams, legs: LegGeometry) -> ControllerConfig:
    """``config``, with ``com_height_m`` lowered where the plan's footholds need it (static
    and quasi-dynamic gaits): the swing knee bent at least ``touchdown_knee_min_deg`` at
    touchdown, with the CoM at its goal over the stance foot."""
    if gait.steps == 0 or gait.mode not in (GaitMode.STATIC, GaitMode.QUASI_DYNAMIC):
        return config
    if gait.mode is GaitMode.QUASI_DYNAMIC:
        forward, inward = 0.0, config.com_plan.quasi_dynamic_inward_m
    else:
        forward, inward = config.com_plan.stance_forward_m, config.com_plan.stance_inward_m
    height = reach_com_height(legs, gait.step_length_m, gait.step_width_m, forward, inward, config.com_plan.height_m,
                              config.com_plan.touchdown_knee_min_deg, LOWEST_COM_FRACTION * config.com_plan.height_m)
    if height >= config.com_plan.height_m:
        return config
    return dataclasses.replace(config, com_plan=dataclasses.replace(config.com_plan, height_m=height))
