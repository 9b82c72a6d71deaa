"""Body-frame surgery on an MjSpec that leaves the robot's geometry in the world unchanged:
a body's frame turned (its contents re-expressed), a joint's axis negated, and the tree
re-rooted at a body below a chain of joint-free bodies."""

from __future__ import annotations

import mujoco
import numpy as np


def quat_of_mat(rot: np.ndarray) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.asarray(rot, dtype=float).ravel())
    return quat


def mat_of_quat(quat) -> np.ndarray:
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat, dtype=float) / np.linalg.norm(quat))
    return rot.reshape(3, 3)


def resolved_quat(spec: mujoco.MjSpec, alt, quat) -> np.ndarray:
    """An element's orientation as a unit quaternion, whatever form (euler, axisangle,
    xyaxes, zaxis) it was given in (resolved by MuJoCo's compiler on a scratch spec)."""
    if alt.type == mujoco.mjtOrientation.mjORIENTATION_QUAT:
        q = np.asarray(quat, dtype=float)
        return q / np.linalg.norm(q)
    scratch = mujoco.MjSpec()
    scratch.compiler.degree = spec.compiler.degree
    scratch.compiler.eulerseq = spec.compiler.eulerseq
    body = scratch.worldbody.add_body()
    body.alt = alt
    return np.asarray(scratch.compile().body_quat[1], dtype=float)


def _set_quat(element, quat: np.ndarray) -> None:
    element.alt.type = mujoco.mjtOrientation.mjORIENTATION_QUAT
    element.quat = quat


def turn_body_frame(spec: mujoco.MjSpec, body: mujoco.MjsBody, rot: np.ndarray) -> None:
    """Turn ``body``'s frame by ``rot`` (the new axes in the old frame, 3x3) about its origin;
    everything in the body (geoms, sites, child bodies, its joints, frames, cameras,
    lights, the inertial) is re-expressed, so nothing moves in the world."""
    rot = np.asarray(rot, dtype=float)
    inv = rot.T
    inv_quat = quat_of_mat(inv)
    old = resolved_quat(spec, body.alt, body.quat)
    new = np.zeros(4)
    mujoco.mju_mulQuat(new, old, quat_of_mat(rot))
    _set_quat(body, new)
    for element in (*body.geoms, *body.sites, *body.bodies, *body.frames, *body.cameras, *body.lights):
        element.pos = inv @ np.asarray(element.pos, dtype=float)
        q = np.zeros(4)
        mujoco.mju_mulQuat(q, inv_quat, resolved_quat(spec, element.alt, element.quat))
        _set_quat(element, q)
    for joint in body.joints:
        joint.pos = inv @ np.asarray(joint.pos, dtype=float)
        joint.axis = inv @ np.asarray(joint.axis, dtype=float)
    if body.explicitinertial:
        body.ipos = inv @ np.asarray(body.ipos, dtype=float)
        full = np.asarray(body.fullinertia, dtype=float)
        if np.isfinite(full).all() and np.any(full != 0):
            mat = np.array([[full[0], full[3], full[4]], [full[3], full[1], full[5]], [full[4], full[5], full[2]]])
            mat = inv @ mat @ rot
            body.fullinertia = [mat[0, 0], mat[1, 1], mat[2, 2], mat[0, 1], mat[0, 2], mat[1, 2]]
        else:
            q = np.zeros(4)
            mujoco.mju_mulQuat(q, inv_quat, resolved_quat(spec, body.ialt, body.iquat))
            body.ialt.type = mujoco.mjtOrientation.mjORIENTATION_QUAT
            body.iquat = q


def negate_joint(joint: mujoco.MjsJoint) -> None:
    """The same joint with its axis and angles negated (range [lo, hi] -> [-hi, -lo])."""
    joint.axis = -np.asarray(joint.axis, dtype=float)
    lo, hi = (float(v) for v in joint.range)
    joint.range = [-hi, -lo]
    joint.ref, joint.springref = -joint.ref, -joint.springref


def reroot(spec: mujoco.MjSpec, body_name: str) -> list[str]:
    """Make ``body_name`` a child of the world: the joint-free bodies above it become its
    children (posed as they were at the spec's zero pose). Returns the bodies that moved
    below it (empty when it was a child of the world already). Raises ValueError when a
    body above it has a joint."""
    body = spec.body(body_name)
    chain = []
    parent = body.parent
    while parent.name != "world":
        if parent.joints:
            raise ValueError(f"body {parent.name!r} above it has the joint {parent.joints[0].name!r}")
        chain.append(parent)
        parent = parent.parent
    if not chain:
        return []
    model = spec.copy().compile()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    top = chain[-1]
    ids = {b.name: model.body(b.name).id for b in (body, body.parent)}
    pos_b, rot_b = data.xpos[ids[body.name]].copy(), data.xmat[ids[body.name]].reshape(3, 3).copy()
    pos_p, rot_p = data.xpos[ids[body.parent.name]].copy(), data.xmat[ids[body.parent.name]].reshape(3, 3).copy()
    spec.copy_during_attach = True
    frame = spec.worldbody.add_frame(pos=pos_p, quat=quat_of_mat(rot_p))  # the old parent, in the world
    frame.attach_body(body, "", "")
    spec.delete(body)
    new_body = spec.body(body_name)
    back = new_body.add_frame(pos=rot_b.T @ (-pos_b), quat=quat_of_mat(rot_b.T))  # the world, in the body
    back.attach_body(top, "", "")
    spec.delete(top)
    spec.copy_during_attach = False
    return [b.name for b in reversed(chain)]
