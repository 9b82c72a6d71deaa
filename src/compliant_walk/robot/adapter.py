"""A robot description compiled into the model the plant and the controller use.

The shipped TaeMu MJCF is used as it is. Any other MJCF or URDF is changed, in an MjSpec,
into the same form: a free joint on the trunk, every joint that is not a leg joint held
fixed at its angle (the joint removed, its child body turned by that angle), torque
motors on the 12 leg joints (limits: the file's effort limits unless the description
gives others), the two hip yaws lockable, four contact spheres and sites at each sole's
corners, an IMU site on the trunk, the sensors of ``robot/robot_names.py`` and a floor.
The robot's own geoms are kept for the picture only (they do not collide).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from compliant_walk.errors import ConfigError
from compliant_walk.robot.conventions import Conventions, apply_conventions
from compliant_walk.robot.description import RobotDescription
from compliant_walk.robot.frames import reroot
from compliant_walk.robot.import_fixes import compile_repaired, read_spec
from compliant_walk.robot.robot_names import CORNER_KINDS, SIDES, RobotNames
from compliant_walk.robot.sole import frame_corners, rectangle
from compliant_walk.robot.spec_additions import add_floor, add_imu, add_motors_and_sensors, add_soles


@dataclass(frozen=True)
class ImportedRobot:
    """A description made into the model form (module docstring), and what it took.

    Attributes:
        spec: the robot's MjSpec with the file's geoms (copy it before changing it).
        names: the names the plant and the controller look up.
        fixes: one line per repair made to the file (meshes, inertias, the root, ...).
        conventions: the frames and axis signs found and made conventional.
        notes: what was derived (the sole size) and warnings.
    """

    spec: mujoco.MjSpec
    names: RobotNames
    fixes: tuple[str, ...]
    conventions: Conventions
    notes: tuple[str, ...]


def robot_spec(desc: RobotDescription, visual: bool = True) -> mujoco.MjSpec:
    """A fresh MjSpec of the robot alone (with the floor), ready for the plant's additions.
    ``visual``: keep the file's own geoms (for pictures; the controller's model drops them)."""
    if desc.prepared:
        return mujoco.MjSpec.from_file(desc.file)
    spec = imported_robot(desc).spec.copy()
    spec.compiler.discardvisual = not visual  # the file's geoms collide with nothing: only pictures need them
    return spec


@lru_cache(maxsize=16)
def imported_robot(desc: RobotDescription) -> ImportedRobot:
    """``desc``'s file read, repaired, made conventional and given the soles, IMU, motors,
    sensors and floor (cached: a description is imported once per process)."""
    fixes: list[str] = []
    notes: list[str] = []
    spec = read_spec(desc, fixes)
    first = compile_repaired(spec, desc, fixes)  # joint limits and efforts as the compiler read them
    _check_names(desc, first)
    _check_tree(desc, first)
    names = _names_in(desc, first)
    for joint in list(spec.joints):  # a free joint elsewhere (the file's root) goes: the trunk gets one
        if joint.type == mujoco.mjtJoint.mjJNT_FREE and joint.parent.name != desc.trunk:
            spec.delete(joint)
    _hold_joints(spec, desc, first)
    try:
        moved = reroot(spec, desc.trunk)
    except ValueError as exc:
        raise ConfigError(f"the trunk {desc.trunk!r} cannot be made the floating base: {exc}", key="trunk",
                          source=desc.source) from None
    if moved:
        fixes.append(f"trunk {desc.trunk!r} made the root (it was below {moved[-1]!r}); {', '.join(moved)} fixed to it")
    trunk = spec.body(desc.trunk)
    if not any(j.type == mujoco.mjtJoint.mjJNT_FREE for j in trunk.joints):
        for joint in list(trunk.joints):
            spec.delete(joint)
        trunk.add_freejoint(name=names.root_joint)
    else:
        next(j for j in trunk.joints if j.type == mujoco.mjtJoint.mjJNT_FREE).name = names.root_joint
    conv = apply_conventions(spec, desc.trunk, desc.legs)
    posed = spec.copy().compile()  # the conventional frames
    corners = _sole_corners(desc, posed, conv, notes)
    for geom in spec.geoms:
        geom.contype, geom.conaffinity, geom.group = 0, 0, 1
    for joint in desc.legs:
        j = spec.joint(joint)
        j.armature, j.damping = desc.joint_armature, [desc.joint_damping, 0.0, 0.0]
    add_soles(spec, corners, names)
    add_imu(spec, desc, names)
    add_motors_and_sensors(spec, desc, first, names)
    add_floor(spec, names)
    spec.compiler.fusestatic = True  # held bodies into their parents: fewer bodies to pose each cycle
    spec.option.timestep = 0.001
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    try:
        spec.copy().compile()
    except ValueError as exc:
        raise ConfigError(f"{Path(desc.file).name} does not compile in MuJoCo once adapted: {exc}", key="file",
                          source=desc.source) from None
    return ImportedRobot(spec=spec, names=names, fixes=tuple(fixes), conventions=conv,
                         notes=tuple(conv.warnings) + tuple(notes))


def robot_names(desc: RobotDescription) -> RobotNames:
    """The names of ``desc``'s model (checked against the file); the feet are the bodies of the ankle-roll joints."""
    if desc.prepared:
        return RobotNames()
    return imported_robot(desc).names


def check_robot(desc: RobotDescription) -> None:
    """Raise the ConfigError of the first problem in ``desc`` or its file (imports the file)."""
    robot_names(desc)


def _check_tree(desc: RobotDescription, model: mujoco.MjModel) -> None:
    """Every leg joint hangs below the trunk."""
    trunk = model.body(desc.trunk).id
    for joint in desc.legs:
        body = int(model.jnt_bodyid[model.joint(joint).id])
        while body > 0 and body != trunk:
            body = int(model.body_parentid[body])
        if body != trunk:
            raise ConfigError(f"the leg joint {joint!r} is not below the trunk {desc.trunk!r}: name the body the legs "
                              "hang from", key="trunk", source=desc.source)


def _sole_corners(desc: RobotDescription, model: mujoco.MjModel, conv: Conventions, notes: list[str]) -> list[np.ndarray]:
    """Each foot's (4, 3) corners in its (conventional) body frame."""
    if desc.sole_frames:
        return frame_corners(desc, model, desc.legs, notes)
    out = []
    for side in range(2):
        points = _corner_points(desc, model, side)
        if not desc.corners and side in conv.foot_turns:  # a rectangle given in the file's foot frame
            points = points @ conv.foot_turns[side]
            lo, hi = points.min(axis=0), points.max(axis=0)
            points = rectangle(0.5 * (lo + hi), hi[0] - lo[0], hi[1] - lo[1])
        out.append(points)
    return out


def _names_in(desc: RobotDescription, model: mujoco.MjModel) -> RobotNames:
    feet = tuple(model.body(int(model.jnt_bodyid[model.joint(desc.legs[6 * s + 5]).id])).name for s in range(2))
    return RobotNames(joints=desc.legs, trunk_body=desc.trunk, foot_bodies=feet)


def _names(model: mujoco.MjModel, obj: mujoco.mjtObj, count: int) -> list[str]:
    return [n for n in (mujoco.mj_id2name(model, obj, i) for i in range(count)) if n]


def _check_names(desc: RobotDescription, model: mujoco.MjModel) -> None:
    """Every name the description gives exists in the file: else one ConfigError listing the file's names."""
    obj = mujoco.mjtObj
    joints = _names(model, obj.mjOBJ_JOINT, model.njnt)
    bodies = _names(model, obj.mjOBJ_BODY, model.nbody)
    sites = _names(model, obj.mjOBJ_SITE, model.nsite)

    def need(name: str, have: list[str], what: str, key: str) -> None:
        if name not in have:
            raise ConfigError(f"{desc.file} has no {what} named {name!r}; its {what}s: {', '.join(have) or 'none'}",
                              key=key, source=desc.source)

    for i, joint in enumerate(desc.legs):
        need(joint, joints, "joint", f"legs.{SIDES[i // 6]}[{i % 6}]")
        if model.jnt_type[model.joint(joint).id] != mujoco.mjtJoint.mjJNT_HINGE:
            raise ConfigError(f"joint {joint!r} is not a hinge", key=f"legs.{SIDES[i // 6]}[{i % 6}]", source=desc.source)
    need(desc.trunk, bodies, "body", "trunk")
    if desc.imu not in sites and desc.imu not in bodies:
        raise ConfigError(f"{desc.file} has no site or body named {desc.imu!r}; its sites: {', '.join(sites) or 'none'}; "
                          f"its bodies: {', '.join(bodies)}", key="imu", source=desc.source)
    for s, corners in enumerate(desc.corners):
        for k, site in enumerate(corners):
            need(site, sites, "site", f"sole.corners.{SIDES[s]}[{k}]")
    for joint, _ in desc.hold:
        need(joint, joints, "joint", f"hold.{joint}")


def _axis_angle_quat(axis: np.ndarray, angle: float) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, np.asarray(axis, dtype=float) / np.linalg.norm(axis), angle)
    return quat


def _hold_joints(spec: mujoco.MjSpec, desc: RobotDescription, model: mujoco.MjModel) -> None:
    """Remove every joint below the trunk that is not a leg joint, turning (or moving) its
    child body to the held angle (or position) from the description, else 0."""
    held = dict(desc.hold)
    for joint in list(spec.joints):
        if joint.name in desc.legs or joint.type == mujoco.mjtJoint.mjJNT_FREE:
            continue
        body = joint.parent
        angle = held.get(joint.name, 0.0)
        if angle and joint.type == mujoco.mjtJoint.mjJNT_HINGE:
            turn = _axis_angle_quat(joint.axis, angle)
            rot = np.zeros(9)
            mujoco.mju_quat2Mat(rot, turn)
            anchor = np.asarray(joint.pos, dtype=float)
            body_rot = np.zeros(9)
            mujoco.mju_quat2Mat(body_rot, np.asarray(body.quat, dtype=float))
            body.pos = np.asarray(body.pos) + body_rot.reshape(3, 3) @ (anchor - rot.reshape(3, 3) @ anchor)
            quat = np.zeros(4)
            mujoco.mju_mulQuat(quat, np.asarray(body.quat, dtype=float), turn)
            body.quat = quat
        elif angle and joint.type == mujoco.mjtJoint.mjJNT_SLIDE:
            body_rot = np.zeros(9)
            mujoco.mju_quat2Mat(body_rot, np.asarray(body.quat, dtype=float))
            body.pos = np.asarray(body.pos) + body_rot.reshape(3, 3) @ (angle * np.asarray(joint.axis, dtype=float))
        spec.delete(joint)


def _corner_points(desc: RobotDescription, model: mujoco.MjModel, side: int) -> np.ndarray:
    """(4, 3) the sole corners in the foot body's frame, order CORNER_KINDS."""
    if desc.corners:
        points = []
        foot = int(model.jnt_bodyid[model.joint(desc.legs[6 * side + 5]).id])
        for site in desc.corners[side]:
            sid = model.site(site).id
            if int(model.site_bodyid[sid]) != foot:
                raise ConfigError(f"site {site!r} is not on the foot body {model.body(foot).name!r}",
                                  key=f"sole.corners.{SIDES[side]}", source=desc.source)
            points.append(model.site_pos[sid].copy())
        return np.array(points)
    sole = desc.sole
    cx, cy, cz = sole.centre_m
    cy = cy if side == 0 else -cy
    hx, hy = 0.5 * sole.length_m, 0.5 * sole.width_m
    signs = {"front_left": (1, 1), "front_right": (1, -1), "back_right": (-1, -1), "back_left": (-1, 1)}
    return np.array([[cx + sx * hx, cy + sy * hy, cz] for sx, sy in (signs[k] for k in CORNER_KINDS)])
