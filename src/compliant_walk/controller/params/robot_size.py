"""What the scaling rule reads from a robot's model (its size, legs straight), and the heights
that follow from it alone: the walking CoM height and its range, and the fall thresholds
(docs/design.md, "Gains that follow the robot"; controller/params/robot_defaults.py uses them)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import mujoco
import numpy as np

from compliant_walk.robot import load_robot_model, subtree_bodies
from compliant_walk.robot.adapter import robot_names
from compliant_walk.robot.description import TAEMU, RobotDescription

TAEMU_COM_HEIGHT_M = 0.76
TAEMU_COM_RANGE_M = (0.55, 0.80)  # the com_height_m values TaeMu walks with


@dataclass(frozen=True)
class RobotSize:
    """What the scaling rule reads from a model, legs straight, trunk level [kg, m, kg m^2]."""

    mass_kg: float
    leg_m: float            # hip-pitch axis above the sole plane
    com_straight_m: float   # CoM above the sole plane
    hip_spacing_m: float
    foot_length_m: float
    foot_width_m: float
    leg_inertia_kg_m2: float  # one leg about its hip-pitch axis


@lru_cache(maxsize=8)
def robot_size(desc: RobotDescription) -> RobotSize:
    model = load_robot_model(desc)
    names = robot_names(desc)
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    data.qpos[:3], data.qpos[3:7] = 0.0, (1.0, 0.0, 0.0, 0.0)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    trunk = model.body(names.trunk_body).id
    corners = np.array([data.site_xpos[model.site(s).id] for s in names.corner_sites])
    sole_z = float(corners[:, 2].mean())
    left = corners[:4]
    hips = [data.xanchor[model.joint(names.leg_joints[s][2]).id] for s in ("left", "right")]
    hip_body = int(model.jnt_bodyid[model.joint(names.leg_joints["left"][0]).id])
    inertia = 0.0
    for b in subtree_bodies(model, hip_body):
        d = data.xipos[b] - hips[0]
        rot = data.ximat[b].reshape(3, 3)
        inertia += float(model.body_mass[b] * (d[0] ** 2 + d[2] ** 2) + (rot @ np.diag(model.body_inertia[b]) @ rot.T)[1, 1])
    return RobotSize(mass_kg=float(model.body_subtreemass[trunk]), leg_m=float(hips[0][2] - sole_z),
                     com_straight_m=float(data.subtree_com[trunk][2] - sole_z),
                     hip_spacing_m=float(abs(hips[0][1] - hips[1][1])),
                     foot_length_m=float(np.ptp(left[:, 0])), foot_width_m=float(np.ptp(left[:, 1])),
                     leg_inertia_kg_m2=inertia)


def com_height_default_m(desc: RobotDescription) -> float:
    """The walking CoM height: the description's, else the straight-leg CoM lowered by
    TaeMu's knee bend per metre of leg."""
    if desc.com_height_m is not None:
        return desc.com_height_m
    size, ref = robot_size(desc), robot_size(TAEMU)
    return size.com_straight_m - (ref.com_straight_m - TAEMU_COM_HEIGHT_M) * size.leg_m / ref.leg_m


def com_height_range_m(desc: RobotDescription) -> tuple[float, float]:
    """The com_height_m values accepted for ``desc``: TaeMu's range, scaled to its default."""
    if desc.prepared:
        return TAEMU_COM_RANGE_M
    h = com_height_default_m(desc)
    return (round(h * TAEMU_COM_RANGE_M[0] / TAEMU_COM_HEIGHT_M, 3), round(h * TAEMU_COM_RANGE_M[1] / TAEMU_COM_HEIGHT_M, 3))


SHIPPED_FALL_TRUNK_HEIGHT_M = 0.45  # the simulation's fall check on the shipped robot: trunk origin above the floor


def fall_trunk_height_m(desc: RobotDescription) -> float:
    """The trunk height [m] below which the simulation declares a fall: the shipped robot's,
    times the leg length over TaeMu's."""
    if desc.prepared:
        return SHIPPED_FALL_TRUNK_HEIGHT_M
    return round(SHIPPED_FALL_TRUNK_HEIGHT_M * robot_size(desc).leg_m / robot_size(TAEMU).leg_m, 3)


def fall_com_height_m(desc: RobotDescription, shipped_m: float) -> float:
    """The estimated CoM height [m] below which the controller declares a fall: the shipped
    robot's ``shipped_m``, times the leg length over TaeMu's."""
    if desc.prepared:
        return shipped_m
    return round(shipped_m * robot_size(desc).leg_m / robot_size(TAEMU).leg_m, 3)
