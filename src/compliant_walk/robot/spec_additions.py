"""What the adapter adds to an imported robot's MjSpec (robot/adapter.py): the contact spheres,
sites and sole box at each sole's corners, the IMU site, the torque motors, the hip-yaw locks
and the sensors of ``robot/robot_names.py``, and a floor."""

from __future__ import annotations

import mujoco
import numpy as np

from compliant_walk.errors import ConfigError
from compliant_walk.robot.description import RobotDescription
from compliant_walk.robot.robot_names import CORNER_KINDS, SIDES, RobotNames

CONTACT_RADIUS_M = 0.01   # the corner spheres (as TaeMu's)
SOLE_BOX_GAP_M = 0.003    # the sole box sits this far above the sole plane (as TaeMu's): for edges
CONTACT_FRICTION = (1.0, 0.005, 0.0001)


def add_soles(spec: mujoco.MjSpec, soles: list[np.ndarray], names: RobotNames) -> None:
    for s, side in enumerate(SIDES):
        foot = spec.body(names.foot_bodies[s])
        corners = soles[s]
        centre = corners.mean(axis=0)
        for kind, point in zip(CORNER_KINDS, corners, strict=True):
            foot.add_site(name=f"{side}_sole_{kind}", pos=point, size=[0.005, 0, 0])
            foot.add_geom(name=f"{side}_contact_{kind}", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[CONTACT_RADIUS_M, 0, 0],
                          pos=point + [0.0, 0.0, CONTACT_RADIUS_M], contype=1, conaffinity=0, condim=3,
                          friction=CONTACT_FRICTION, group=0, rgba=[0.2, 0.2, 0.2, 1])
        half = 0.5 * (corners.max(axis=0) - corners.min(axis=0))
        foot.add_geom(name=names.foot_geoms[side], type=mujoco.mjtGeom.mjGEOM_BOX,
                      size=[half[0], half[1], 0.015], pos=centre + [0.0, 0.0, SOLE_BOX_GAP_M + 0.015],
                      contype=1, conaffinity=0, condim=3, friction=CONTACT_FRICTION, group=0, rgba=[0.2, 0.2, 0.2, 1])
        foot.add_site(name=names.sole_centre_sites[side], pos=centre, size=[0.005, 0, 0])


def frame_in_trunk(model: mujoco.MjModel, trunk: int, body: int, pos: np.ndarray, quat: np.ndarray):
    """A frame (pos, quat in ``body``) expressed in ``trunk``'s frame, at the model's qpos0."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    rot_t = data.xmat[trunk].reshape(3, 3)
    rot_b = data.xmat[body].reshape(3, 3)
    frame_rot = np.zeros(9)
    mujoco.mju_quat2Mat(frame_rot, quat)
    world_pos = data.xpos[body] + rot_b @ pos
    rel_rot = rot_t.T @ rot_b @ frame_rot.reshape(3, 3)
    rel_quat = np.zeros(4)
    mujoco.mju_mat2Quat(rel_quat, rel_rot.ravel())
    return rot_t.T @ (world_pos - data.xpos[trunk]), rel_quat


def add_imu(spec: mujoco.MjSpec, desc: RobotDescription, names: RobotNames) -> None:
    """The IMU site on the trunk, where the description's site or body is (at the held angles)."""
    held = compiled_held(spec)
    trunk = held.body(desc.trunk).id
    if mujoco.mj_name2id(held, mujoco.mjtObj.mjOBJ_SITE, desc.imu) >= 0:
        site = held.site(desc.imu)
        pos, quat = frame_in_trunk(held, trunk, int(held.site_bodyid[site.id]), site.pos, site.quat)
    else:
        pos, quat = frame_in_trunk(held, trunk, held.body(desc.imu).id, np.zeros(3), np.array([1.0, 0, 0, 0]))
    spec.body(desc.trunk).add_site(name=names.imu_site, pos=pos, quat=quat, size=[0.01, 0, 0])


def compiled_held(spec: mujoco.MjSpec) -> mujoco.MjModel:
    return spec.copy().compile()


def add_motors_and_sensors(spec: mujoco.MjSpec, desc: RobotDescription, model: mujoco.MjModel,
                            names: RobotNames) -> None:
    limits = dict(desc.torque_limits_nm)
    for joint, motor in zip(names.joints, names.motors, strict=True):
        jid = model.joint(joint).id
        limit = limits.get(joint)
        if limit is None:
            if not model.jnt_actfrclimited[jid]:
                raise ConfigError(f"joint {joint!r} has no effort limit in {desc.file}: give one in [torque_limits]",
                                  key=f"torque_limits.{joint}", source=desc.source)
            limit = float(model.jnt_actfrcrange[jid][1])
        spec.joint(joint).actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE
        act = spec.add_actuator(name=motor, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_motor()
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = [-limit, limit]
    for yaw in names.locked_joints:
        spec.add_equality(name=names.lock_equality(yaw), type=mujoco.mjtEq.mjEQ_JOINT, name1=yaw,
                          objtype=mujoco.mjtObj.mjOBJ_JOINT)
    sens, obj = mujoco.mjtSensor, mujoco.mjtObj
    spec.add_sensor(name=names.imu_quat_sensor, type=sens.mjSENS_FRAMEQUAT, objtype=obj.mjOBJ_SITE, objname=names.imu_site)
    spec.add_sensor(name=names.imu_gyro_sensor, type=sens.mjSENS_GYRO, objtype=obj.mjOBJ_SITE, objname=names.imu_site)
    for kind, sensor_names in ((sens.mjSENS_JOINTPOS, names.joint_pos_sensors), (sens.mjSENS_JOINTVEL, names.joint_vel_sensors)):
        for joint, sensor in zip(names.joints, sensor_names, strict=True):
            spec.add_sensor(name=sensor, type=kind, objtype=obj.mjOBJ_JOINT, objname=joint)
    for motor, sensor in zip(names.motors, names.joint_torque_sensors, strict=True):
        spec.add_sensor(name=sensor, type=sens.mjSENS_ACTUATORFRC, objtype=obj.mjOBJ_ACTUATOR, objname=motor)


def add_floor(spec: mujoco.MjSpec, names: RobotNames) -> None:
    if any(g.name == names.floor_geom for g in spec.geoms):
        return
    spec.worldbody.add_geom(name=names.floor_geom, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05], contype=0,
                            conaffinity=1, condim=3, friction=CONTACT_FRICTION, rgba=[0.3, 0.35, 0.4, 1])
    if any(light.name == "sun" for light in spec.lights):
        return
    spec.worldbody.add_light(name="sun", pos=[0, 0, 4], dir=[0, 0.3, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
