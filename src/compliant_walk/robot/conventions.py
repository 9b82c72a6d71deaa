"""The conventions the controller assumes, found on the model and made so (README, "Use it
on your own robot"): the trunk's frame has x forward, z up; each leg joint turns about
+z (hip yaw), +x (hip roll, ankle roll) or +y (hip pitch, knee, ankle pitch) of the trunk
frame at the zero pose, the knee bending forward for positive angles; each foot's frame is
the trunk's at the zero pose.

Forward is where the knees go when they bend: each knee flexes toward the larger side of
its range, which swings the foot back. Up is from the ankles to the hips. A frame within
20 degrees of a signed permutation of the trunk's axes is snapped to it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from compliant_walk.robot.frames import negate_joint, turn_body_frame
from compliant_walk.robot.robot_names import LEG, SIDES

KINDS = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
EXPECTED_AXES = ((0, 0, 1), (1, 0, 0), (0, 1, 0), (0, 1, 0), (0, 1, 0), (1, 0, 0))
SNAP_DEG = 20.0
AXIS_WARN_DEG = 30.0


@dataclass
class Conventions:
    """What was found and changed (one line each), for ``robot check``."""

    forward_in_file: str = "+x"
    up_in_file: str = "+z"
    trunk_turned: bool = False
    flipped: list[str] = field(default_factory=list)
    feet_turned: list[str] = field(default_factory=list)
    foot_turns: dict[int, np.ndarray] = field(default_factory=dict)  # side: the new foot axes in the file's frame
    warnings: list[str] = field(default_factory=list)

    def lines(self) -> list[str]:
        out = [f"trunk frame: forward is the file's {self.forward_in_file}, up its {self.up_in_file}"
               + (" (turned to x forward, z up)" if self.trunk_turned else "")]
        if self.flipped:
            out.append(f"joint axes negated to the conventional sign (angles negated): {', '.join(self.flipped)}")
        if self.feet_turned:
            out.append(f"foot frames turned to the trunk's at the zero pose: {', '.join(self.feet_turned)}")
        return out


def zero_pose(model: mujoco.MjModel) -> mujoco.MjData:
    """``model`` at its zero pose with the floating base at the origin, level (the free joint's frame)."""
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    for j in range(model.njnt):
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            adr = model.jnt_qposadr[j]
            data.qpos[adr:adr + 7] = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
    mujoco.mj_kinematics(model, data)
    return data


def _posed(spec: mujoco.MjSpec, trunk: str):
    model = spec.copy().compile()
    data = zero_pose(model)
    return model, data, model.body(trunk).id


def _axis_name(vec: np.ndarray) -> str:
    i = int(np.argmax(np.abs(vec)))
    return ("+" if vec[i] > 0 else "-") + "xyz"[i]


def snap(rot: np.ndarray) -> np.ndarray:
    """The signed permutation nearest ``rot`` when within SNAP_DEG of it, else ``rot``."""
    perm = np.zeros((3, 3))
    for col in range(3):
        i = int(np.argmax(np.abs(rot[:, col])))
        perm[i, col] = np.sign(rot[i, col])
    if abs(np.linalg.det(perm) - 1.0) < 1e-9:
        cos = (np.trace(perm.T @ rot) - 1.0) / 2.0
        if cos > np.cos(np.radians(SNAP_DEG)):
            return perm
    return rot


def apply_conventions(spec: mujoco.MjSpec, trunk: str, legs: tuple[str, ...]) -> Conventions:
    """Turn the trunk and foot frames and negate the leg axes of ``spec`` to the conventions
    (module docstring); what was done is returned."""
    conv = Conventions()
    model, data, tid = _posed(spec, trunk)
    rot_t = data.xmat[tid].reshape(3, 3)
    ups, forwards = [], []
    for s in range(2):
        ids = [model.joint(j).id for j in legs[LEG * s:LEG * s + LEG]]
        hip, knee, ankle = data.xanchor[ids[2]], data.xanchor[ids[3]], data.xanchor[ids[4]]
        up = hip - ankle
        ups.append(up / np.linalg.norm(up))
        lo, hi = model.jnt_range[ids[3]] if model.jnt_limited[ids[3]] else (0.0, 1.0)
        flex = 1.0 if abs(hi) >= abs(lo) else -1.0
        swing = flex * np.cross(data.xaxis[ids[3]], ankle - knee)  # where the foot goes as the knee bends
        forwards.append(-swing)
    up = rot_t.T @ np.mean(ups, axis=0)
    up /= np.linalg.norm(up)
    fwd = rot_t.T @ np.mean(forwards, axis=0)
    fwd -= up * (fwd @ up)
    if np.linalg.norm(fwd) < 1e-9:
        conv.warnings.append("the forward direction could not be found from the knees (taken as the trunk's x)")
        fwd = np.array([1.0, 0.0, 0.0]) - up * up[0]
    fwd /= np.linalg.norm(fwd)
    target = snap(np.column_stack([fwd, np.cross(up, fwd), up]))
    conv.forward_in_file, conv.up_in_file = _axis_name(target[:, 0]), _axis_name(target[:, 2])
    if not np.allclose(target, np.eye(3), atol=1e-9):
        turn_body_frame(spec, spec.body(trunk), target)
        conv.trunk_turned = True
        model, data, tid = _posed(spec, trunk)
        rot_t = data.xmat[tid].reshape(3, 3)
    for i, joint in enumerate(legs):
        jid = model.joint(joint).id
        axis = rot_t.T @ data.xaxis[jid]
        expected = np.array(EXPECTED_AXES[i % LEG], dtype=float)
        cos = float(axis @ expected)
        if abs(cos) < np.cos(np.radians(AXIS_WARN_DEG)):
            conv.warnings.append(f"joint {joint!r} ({KINDS[i % LEG]}) turns about {np.round(axis, 2).tolist()} in the "
                                 f"trunk frame, more than {AXIS_WARN_DEG:.0f} deg from {_axis_name(expected)}")
        if cos < 0:
            negate_joint(spec.joint(joint))
            conv.flipped.append(joint)
    for s in range(2):
        foot_id = int(model.jnt_bodyid[model.joint(legs[LEG * s + LEG - 1]).id])
        rel = data.xmat[foot_id].reshape(3, 3).T @ rot_t  # the trunk's axes in the foot frame
        turn = snap(rel)
        if not np.allclose(turn, np.eye(3), atol=1e-9):
            turn_body_frame(spec, spec.body(model.body(foot_id).name), turn)
            conv.feet_turned.append(f"{SIDES[s]} ({model.body(foot_id).name})")
            conv.foot_turns[s] = turn
    return conv
