"""Gait and gains that follow the robot and the gait mode (docs/design.md, "Gains that follow
the robot"): :func:`robot_defaults` is the one source of them.

The shipped defaults (the paper's gait, gains tuned on TaeMu) are scaled to another robot
by the ratio of its numbers to TaeMu's, measured on the model at its zero pose (legs
straight): leg length s (hip-pitch axis to sole plane), mass mu, walking CoM height eta
and the leg's moment of inertia about the hip-pitch axis iota, with the time scale
tau = sqrt(s) of a pendulum of that length. Lengths of the gait scale with s (the step
width: hip spacing + 0.1 m s), its durations with tau; the CoM gains (per kg) with
1/eta (P) and 1/sqrt(eta) (D); the trunk stiffness with mu eta (the pendulum's own
gravity stiffness m g h), its damping with mu eta^1.5; the swing and joint gains with
iota / tau^2 (P) and iota / tau (D); forces with mu. A mode's own gait values
(controller/params/presets.py) scale as the static ones do. Values a scenario file sets
win. The TaeMu scenarios use the shipped defaults as they are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import mujoco
import numpy as np

from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.controller.params.presets import MODE_GAIT, STATIC_GAIT, controller_defaults, gait_defaults
from compliant_walk.controller.safety.sensor_check import SafetyLimits
from compliant_walk.robot import load_robot_model
from compliant_walk.robot.adapter import robot_names
from compliant_walk.robot.description import TAEMU, RobotDescription

TAEMU_COM_HEIGHT_M = 0.76
TAEMU_COM_RANGE_M = (0.55, 0.80)  # the com_height_m values TaeMu walks with
STEP_WIDTH_MARGIN_M = 0.1         # TaeMu: hips 0.20 m apart, feet 0.30 m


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
    for b in range(model.nbody):
        parent = b
        while parent > 0 and parent != hip_body:
            parent = int(model.body_parentid[parent])
        if parent != hip_body:
            continue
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


@dataclass(frozen=True)
class RobotDefaults:
    """The defaults of one robot and gait mode: ``gait`` by GaitParams field (every step
    value), ``controller`` by flat key (controller/params/flat_keys.py; those that differ from
    the defaults)."""

    gait: dict[str, float]
    controller: dict[str, object]


def robot_defaults(desc: RobotDescription = TAEMU, mode: GaitMode | str = GaitMode.STATIC) -> RobotDefaults:
    """The gait and gains ``mode`` walks with on the robot ``desc``: the mode's values
    (presets.py), scaled to the robot (module docstring; the shipped TaeMu's are the presets
    as they are). The robot's own scaled gains win over the mode's."""
    scaled_gait, scaled_controller = scaled_defaults(desc)
    gait = {**gait_defaults(mode), **scaled_gait}
    for name, value in MODE_GAIT[mode].items():  # scaled as the robot's static default is
        ratio = scaled_gait[name] / STATIC_GAIT[name] if name in scaled_gait else 1.0
        gait[name] = round(value * ratio, 3)
    return RobotDefaults(gait=gait, controller={**controller_defaults(mode), **scaled_controller})


def scaled_defaults(desc: RobotDescription) -> tuple[dict[str, float], dict[str, object]]:
    """(gait defaults by GaitParams field, controller defaults by flat key) of the
    static gait, scaled to ``desc``; empty for the shipped TaeMu (its defaults are the shipped ones)."""
    if desc.prepared:
        return {}, {}
    size, ref = robot_size(desc), robot_size(TAEMU)
    gait, cfg = STATIC_GAIT, ControllerConfig()
    s = size.leg_m / ref.leg_m
    tau = math.sqrt(s)
    mu = size.mass_kg / ref.mass_kg
    height = com_height_default_m(desc)
    eta = height / TAEMU_COM_HEIGHT_M
    iota = size.leg_inertia_kg_m2 / ref.leg_inertia_kg_m2
    r = lambda x, n=3: round(float(x), n)  # noqa: E731
    scaled_gait = {
        "step_length_m": r(gait["step_length_m"] * s), "lift_height_m": r(gait["lift_height_m"] * s),
        "step_width_m": r(size.hip_spacing_m + STEP_WIDTH_MARGIN_M * s),
        "double_support_s": r(gait["double_support_s"] * tau, 2),
        "single_support_s": r(gait["single_support_s"] * tau, 2),
    }
    kp, kd = iota / tau ** 2, iota / tau
    scaled_controller = {
        "com_height_m": r(height),
        "com_kp_xy": r(cfg.com_regulator.kp_xy / eta, 2), "com_kd_xy": r(cfg.com_regulator.kd_xy / math.sqrt(eta), 2),
        "com_kp_z": r(cfg.com_regulator.kp_z / eta, 2), "com_kd_z": r(cfg.com_regulator.kd_z / math.sqrt(eta), 2),
        "com_error_limit_m": r(cfg.com_regulator.error_limit_m * s),
        "lift_off_capture_tolerance_m": r(cfg.lift_off.capture_tolerance_m * s),
        "stance_com_forward_m": r(cfg.com_plan.stance_forward_m * size.foot_length_m / ref.foot_length_m),
        "stance_com_inward_m": r(cfg.com_plan.stance_inward_m * size.foot_width_m / ref.foot_width_m),
        "base_kp_nm_rad": r(cfg.torques.base_kp_nm_rad * mu * eta, 1),
        "base_kd_nms_rad": r(cfg.torques.base_kd_nms_rad * mu * eta ** 1.5, 2),
        "swing_kp": tuple(r(k * kp, 1) for k in cfg.swing.kp), "swing_kd": tuple(r(k * kd, 2) for k in cfg.swing.kd),
        "joint_damping_nms_rad": r(cfg.torques.joint_damping_nms_rad * kd, 2),
        "touchdown_force_n": r(max(5.0, cfg.touchdown.force_n * mu), 1),
        "corner_force_floor_n": r(cfg.forces.corner_floor_n * mu, 1),
    }
    return scaled_gait, scaled_controller


SHIPPED_FALL_TRUNK_HEIGHT_M = 0.45  # the simulation's fall check on the shipped robot: trunk origin above the floor


def fall_trunk_height_m(desc: RobotDescription) -> float:
    """The trunk height [m] below which the simulation declares a fall: the shipped robot's,
    times the leg length over TaeMu's."""
    if desc.prepared:
        return SHIPPED_FALL_TRUNK_HEIGHT_M
    return round(SHIPPED_FALL_TRUNK_HEIGHT_M * robot_size(desc).leg_m / robot_size(TAEMU).leg_m, 3)


def safety_limits(desc: RobotDescription) -> SafetyLimits:
    """The controller's safety limits for ``desc``: the shipped ones, the fall CoM height
    times the leg length over TaeMu's."""
    limits = SafetyLimits()
    if desc.prepared:
        return limits
    ratio = robot_size(desc).leg_m / robot_size(TAEMU).leg_m
    return replace(limits, fall_com_height_m=round(limits.fall_com_height_m * ratio, 3))
