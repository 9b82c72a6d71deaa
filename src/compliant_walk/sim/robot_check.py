"""``compliant-walk robot check ROBOT``: what the package derives for a robot, every fix it
made to the file and every warning, and whether the robot can walk (README, "Use it on your
own robot"). ``run`` performs the same check first."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.params.gait_region import KEYS as REGION_KEYS
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.controller.params.robot_defaults import (
    derating,
    gait_region,
    robot_defaults,
    scaled_defaults,
    scaled_mode_controller,
    taemu_dynamic_joint_use,
)
from compliant_walk.controller.params.robot_ranges import most_used
from compliant_walk.controller.params.robot_size import com_height_range_m, fall_trunk_height_m, robot_size
from compliant_walk.controller.params.robot_torques import WALK_HEADROOM
from compliant_walk.controller.safety.robot_limits import safety_limits
from compliant_walk.errors import ConfigError
from compliant_walk.robot import load_robot_model
from compliant_walk.robot.adapter import imported_robot, robot_names
from compliant_walk.robot.description import RobotDescription
from compliant_walk.robot.robot_names import SIDES
from compliant_walk.sim.standing_pose import standing_pose

START_POSE_TOL_M = 2e-3  # the start pose's soles and CoM within this of their targets


@dataclass(frozen=True)
class RobotCheck:
    """The report's lines, the fixes and warnings alone (what ``run`` prints), and the verdict."""

    lines: tuple[str, ...]
    fixes: tuple[str, ...]
    warnings: tuple[str, ...]
    can_walk: bool
    reason: str = ""


def check_robot_walks(desc: RobotDescription) -> RobotCheck:
    """Import ``desc`` (a ConfigError propagates: the file cannot be used), derive its gait
    and check its start pose and joint torques."""
    fixes, warnings, conv_lines = [], [], []
    if not desc.prepared:
        imp = imported_robot(desc)
        fixes, conv_lines = list(imp.fixes), imp.conventions.lines()
        warnings = [n for n in imp.notes if n.startswith("warning") or "deg from" in n or "could not" in n]
        derived_notes = [n for n in imp.notes if n not in warnings]
    else:
        derived_notes = []
    model, names = load_robot_model(desc), robot_names(desc)
    size = robot_size(desc)
    defaults = robot_defaults(desc, GaitMode.STATIC)
    gait = defaults.gait
    height = ControllerConfig.from_flat(defaults.controller).com_plan.height_m
    lo, hi = com_height_range_m(desc)
    lines = [f"robot: {desc.name} ({desc.source or 'shipped'})", f"file: {desc.file}"]
    lines += [f"fix: {f}" for f in fixes]
    lines += [f"found: {c}" for c in conv_lines]
    lines += [f"derived: {n}" for n in derived_notes]
    lines.append(f"mass: {size.mass_kg:.1f} kg; leg length {size.leg_m:.3f} m (hip pitch axis to sole, legs straight); "
                 f"hips {size.hip_spacing_m:.3f} m apart")
    lines.append(f"sole: {size.foot_length_m:.3f} m x {size.foot_width_m:.3f} m")
    lines.append("leg joints (hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll): "
                 + "; ".join(f"{side}: {', '.join(names.leg_joints[side])}" for side in SIDES))
    can_walk, reason = True, ""
    joints, base, _ = standing_pose(model, gait["step_width_m"], height, robot=names)
    pose_error = _start_pose_error(model, names, joints, base, gait["step_width_m"], height)
    knees = (joints[3], joints[9])
    lines.append(f"start pose: trunk {base[2]:.3f} m above the soles, feet {gait['step_width_m']:.3f} m apart, "
                 f"knees {np.degrees(knees[0]):.0f} / {np.degrees(knees[1]):.0f} deg, CoM {height:.3f} m high "
                 f"(reached within {pose_error * 1e3:.1f} mm)")
    if pose_error > START_POSE_TOL_M:
        can_walk, reason = False, (f"the start pose (CoM {height:.3f} m above the soles, feet {gait['step_width_m']:.3f} m "
                                   f"apart) is out of the legs' reach by {pose_error * 1e3:.0f} mm: set com_height lower")
    lines.append(f"CoM height range: {lo:.3f} to {hi:.3f} m (com_height_m)")
    lines.append(_gait_line(GaitMode.STATIC, gait))
    lines += _mode_lines(desc, model, names)
    lines.append(f"fall: trunk below {fall_trunk_height_m(desc):.3f} m (simulation), estimated CoM below "
                 f"{safety_limits(desc).fall_com_height_m:.3f} m or tilt beyond {safety_limits(desc).fall_tilt_deg:.0f} deg "
                 "(controller)")
    der = derating(desc)
    if der.derated:
        changes = [f"{what} {a:.3f} -> {b:.3f} m" for what, a, b in (
            ("step width", der.derived_width_m, der.step_width_m), ("CoM height", der.derived_height_m, der.com_height_m))
            if a != b]
        lines.append(f"derated: {', '.join(changes)}, for the torques below")
    check = der.check
    lines.append(f"torque margins (static torque of standing / single support, demand = x {WALK_HEADROOM} of the larger; "
                 "hip yaws locked):")
    width = max(len(j.joint) for j in check.joints)
    for j in check.joints:
        lines.append(f"  {j.joint:<{width}}  limit {j.limit_nm:7.1f}  standing {j.standing_nm:7.1f}  single "
                     f"{j.single_nm:7.1f}  margin {100 * j.margin:5.0f} %")
    worst = check.worst
    if not check.reached:
        warnings.append("the legs do not reach the torque check's single-support pose (the CoM over the stance "
                        "sole, the trunk level) within 1 mm: its torques are those of the nearest pose")
    if not check.feasible and can_walk:
        over = max(check.joints, key=lambda j: j.static_nm / j.limit_nm)
        can_walk, reason = False, (f"joint {over.joint!r} cannot carry the static gait: {over.static_nm:.1f} N m "
                                   f"needed, limit {over.limit_nm:.1f} N m (narrower steps and a higher CoM were "
                                   f"tried; give its motor's true limit in [torque_limits] if it is larger)")
    elif worst.margin < 0.0:
        warnings.append(f"joint {worst.joint!r} works at its limit while walking (margin {100 * worst.margin:.0f} %): "
                        "it saturates in single support; the quasi-dynamic gait may fall")
    lines += [f"warning: {w.removeprefix('warning: ')}" for w in warnings]
    lines.append("verdict: can walk" if can_walk else f"verdict: cannot walk: {reason}")
    return RobotCheck(lines=tuple(lines), fixes=tuple(fixes), warnings=tuple(warnings), can_walk=can_walk, reason=reason)


def _gait_line(mode: GaitMode, gait: dict[str, float]) -> str:
    return (f"gait ({mode}): step {gait['step_length_m']:.3f} m, width {gait['step_width_m']:.3f} m, lift "
            f"{gait['lift_height_m']:.3f} m, double support {round(gait['double_support_s'], 3):g} s, single "
            f"{round(gait['single_support_s'], 3):g} s")


def _mode_lines(desc: RobotDescription, model: mujoco.MjModel, names) -> list[str]:
    """The quasi-dynamic and dynamic gaits, the dynamic CoM height and why, and the gait region."""
    lines = [_gait_line(GaitMode.QUASI_DYNAMIC, robot_defaults(desc, GaitMode.QUASI_DYNAMIC).gait)]
    dynamic = robot_defaults(desc, GaitMode.DYNAMIC)
    height = dynamic.controller["com_height_m"]
    scaled = scaled_mode_controller(GaitMode.DYNAMIC, scaled_defaults(desc)[1])["com_height_m"]
    line = _gait_line(GaitMode.DYNAMIC, dynamic.gait) + f", CoM {height:.3f} m"
    if height != scaled:
        joint, use = most_used(model, names, dynamic.gait["step_length_m"], dynamic.gait["step_width_m"], scaled)
        line += (f" (raised from the mode's scaled {scaled:.3f} m, at which {joint} would use {use:.2f} of its range "
                 f"in the touchdown pose; TaeMu's use {taemu_dynamic_joint_use():.2f})")
    lines.append(line)
    region = gait_region(desc)
    how = ("measured on TaeMu" if region.taemu else
           f"TaeMu's sized to the legs: lengths x {region.length_scale:.3f}, durations x "
           f"{region.length_scale ** 0.5:.3f}, widths from the hips {region.hip_spacing_m:.3f} m apart")
    lines.append(f"gait region ({how}):")
    for mode in GaitMode:
        lines.append(f"  {mode}: " + ", ".join(f"{key} [{lo:g}, {hi:g}] {REGION_KEYS[key][1]}"
                                               for key, (lo, hi) in region.ranges(mode).items()))
    return lines


def _start_pose_error(model: mujoco.MjModel, names, joints, base, width: float, height: float) -> float:
    """The largest distance [m] of the start pose's soles and CoM from their targets."""
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    data.qpos[:3], data.qpos[3:7] = base, (1.0, 0.0, 0.0, 0.0)
    for joint, angle in zip(names.joints, joints, strict=True):
        data.qpos[model.jnt_qposadr[model.joint(joint).id]] = angle
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    soles = [data.site_xpos[model.site(names.sole_centre_sites[s]).id] for s in SIDES]
    errors = [abs(soles[0][2]), abs(soles[1][2]), abs(soles[0][1] - soles[1][1] - width),
              abs(data.subtree_com[model.body(names.trunk_body).id][2] - height)]
    return float(max(errors))


def check_or_error(desc: RobotDescription) -> RobotCheck:
    """:func:`check_robot_walks`, a ConfigError where the robot cannot walk (key ``robot``)."""
    result = check_robot_walks(desc)
    if not result.can_walk:
        raise ConfigError(f"robot {desc.name!r} cannot walk: {result.reason} (compliant-walk robot check "
                          f"{desc.source or desc.name} says more)", key="robot.model", source=desc.source)
    return result
