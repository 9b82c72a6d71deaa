"""The controller on an assumed slow actuator: each light loop within its budget, the rest fed forward.

Told a non-ideal actuator (:class:`ActuatorParams`), the blocks change in five ways (six with
``coupled_budget`` or ``decoupled_servo``), each from
the controller's own M(q) and the assumed loop delay T (loop_budget.loop_delay_s); with the
ideal actuator (the default) none applies and the torques are bit for bit as without them.

1. **The swing servo's PD** is kept within the phase margin on the inertia its loop really
   sees: each joint's on one foot with the trunk free (loop_inertias.free_inertias), since no
   other loop holds the trunk at the crossover. Its damping and eq. (6)'s D are budgeted
   together (loop_budget.swing_budget).
2. **The swing's planned motion is fed forward**: ``M_held qdd_ref`` with the legs' block of M,
   the trunk held (its slow motion is held by the trunk's attitude loop), so the low PD only
   corrects. Eq. (6)'s D on a swing joint damps the error from the reference rate, not the rate
   itself (``ref_damping``): damping the planned motion was the largest force against it.
   The stance hip takes the swing hip's servo torque back (``reaction``), so the trunk is
   not turned by it (a trunk PD within its budget is too soft to hold it).
3. **The touchdown softening** lowers a budgeted joint only to ``leg_scale`` (``ankle_scale``)
   of its *unbudgeted* gain (``soften_to``): a gain the budget already lowered below that
   is not lowered again (the foot could not come down onto the ground with it).
4. **The trunk's attitude PD** is kept within the margin on the stance hip's inertia, the
   trunk free (its moment goes through the stance hips), with the lead of nearly pure
   damping (:data:`TRUNK_LEAD_RAD`).
5. **The DCM law** (dcm/dcm_regulator.py) measures the DCM a loop delay ahead, about the
   CoP it last commanded, and its f_P is not low-passed (the actuator's lag filters it).
6. **With ``coupled_budget``, the swing leg's coupled modes** are kept within the budget too
   (loop_inertias.coupled_mode): budgeted joint by joint, the swing hip pitch and knee moving
   against each other cross over 1.43 x higher than either (about 22 Hz, where the plants with
   more delay than assumed oscillated); each joint's crossover is lowered by its share of that mode.
7. **With ``decoupled_servo``, the swing servo is decoupled** instead (:func:`_decoupled`): each
   joint's PD is an acceleration on its own budgeted inertia, and the leg's torques are those
   accelerations through the leg's inertia on one foot. Every mode then crosses over where its
   joints were budgeted to, and none is lowered (the in-phase swing of hip and knee, at 0.59 x
   its joints' loop gain joint by joint, is raised to 1).

Measured (README, "Hydraulic-like actuator"): at 20 Hz + 4 + 4 ms the dynamic gait went from
falling in its first swing to walking; each of the five was needed.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from compliant_walk.controller.params.loop_budget import (
    budget_pd,
    crossover_rad_s,
    damping_relief,
    loop_delay_s,
    phase_margin_rad,
    swing_budget,
)
from compliant_walk.controller.params.loop_inertias import (
    LEG_JOINTS,
    coupled_mode,
    hip_reaction_map,
    inertia_block,
    joint_dofs,
    joint_inertias,
    single_support_inverse_inertia,
    stance_qpos,
)

#: the trunk PD's phase lead at its crossover when budgeted: nearly pure damping. Its job
#: behind a slow loop is to damp the swing's reaction; its stiffness is left to the CoM's and
#: the DCM's loops. The swing's 75 deg (loop_budget.LEAD_MAX_RAD) and 82 deg walked the
#: dynamic gait's six corner plants as well (6 of 6 each): the choice is not critical.
TRUNK_LEAD_RAD = math.radians(87.5)
RIGHT_LEG = slice(7, 12)  # the right leg's servoed joints in the (12,) order
#: the coupled budget's (6.) passes at most, and the strongest mode's loop gain it stops at
COUPLED_PASSES, COUPLED_TOLERANCE = 20, 1.02


@dataclass(frozen=True)
class LoopDesign:
    """What :func:`design_loop` makes of the blocks' gains on the assumed actuator."""

    servo: object            # the swing servo (swing/joint_servo.SwingServo), its gains budgeted, feedforward on
    relief: np.ndarray       # (12,) eq. (6)'s damping given back per joint [N m s/rad]
    trunk_kp_nm_rad: float   # the trunk attitude PD [N m/rad]
    trunk_kd_nms_rad: float  # [N m s/rad]
    delay_s: float           # the loop delay assumed [s]


def _coupled_budget(budget, inverse: np.ndarray, damping: np.ndarray, delay_s: float):
    """The swing budget ``budget`` (loop_budget.SwingBudget) with its strongest coupled mode's loop gain
    brought to its joints' own (loop_inertias.coupled_mode): each joint's crossover scaled by
    ``lambda^(-v_j^2)`` (its PD to ``(s^2 kp, s kd)``, its share of the mode ``v_j^2``), the mode's gain
    taken at the joints' budgeted crossovers, repeated until it is within :data:`COUPLED_TOLERANCE`;
    ``inverse`` the joints' free inverse inertia, ``damping`` eq. (6)'s D left on them, ``delay_s`` the
    loop delay (for the margins it reports)."""
    own = budget.kd + damping - budget.relief  # each joint's damping as budgeted [N m s/rad]
    kp, total = budget.kp.copy(), own.copy()
    w = np.array([crossover_rad_s(1.0 / inverse[j, j], kp[j], total[j]) for j in range(len(kp))])
    for _ in range(COUPLED_PASSES):
        value, vector = coupled_mode(inverse, np.hypot(kp, w * total), w)
        if value <= COUPLED_TOLERANCE:
            break
        s = value ** -(vector * vector)
        kp, total = kp * s * s, total * s
    margin = np.array([phase_margin_rad(1.0 / inverse[j, j], kp[j], total[j], delay_s) for j in range(len(kp))])
    return dataclasses.replace(budget, kp=kp, kd=np.maximum(0.0, total - damping),
                               relief=np.maximum(0.0, damping - total),
                               scale=budget.scale * np.divide(total, own, out=np.ones_like(own), where=own > 0.0),
                               margin_rad=margin)


def _decoupled(inverse: np.ndarray, left: np.ndarray, on_error: np.ndarray) -> dict:
    """The swing servo's damping fields (joint_servo.SwingServo) decoupled: ``coupling = W^-1 diag(W_jj)``
    with ``W`` the swing joints' free inverse inertia, so that ``W tau = diag(W_jj) p``: each joint
    accelerates by its own PD ``p_j`` over its own inertia ``1 / W_jj``, as budgeted, and no mode crosses
    over faster. Eq. (6)'s D left on the joints (``left``) is all given back outside the map, and its part
    the budget keeps (``on_error``) damps the rate error inside it."""
    return {"coupling": np.linalg.solve(inverse, np.diag(np.diag(inverse))), "error_damping": on_error,
            "relief": left.copy(), "ref_damping": np.zeros_like(left)}


def design_loop(model: mujoco.MjModel, names, cfg, period_s: float, iks, step_width_m: float, servo) -> LoopDesign:
    """The blocks' gains within the loop budget of ``cfg.actuator`` (module docstring), from the
    controller's M(q) in the plan's standing pose (loop_inertias.stance_qpos, the leg IKs ``iks``)
    and the swing servo ``servo``'s own gains; the left leg's swing inertias for both legs (they mirror)."""
    qpos = stance_qpos(model, names, iks, step_width_m, cfg.com_plan.height_m)
    dofs = joint_dofs(model, names)
    held = inertia_block(model, dofs, qpos)
    delay, margin = loop_delay_s(cfg.actuator, period_s), math.radians(cfg.actuator.phase_margin_deg)
    damping = cfg.torques.joint_damping_nms_rad
    relief = damping_relief(damping, np.diag(held), delay, margin)
    inverse = single_support_inverse_inertia(model, names, qpos, stance=1)  # the left leg swinging on the right foot
    free = joint_inertias(inverse, dofs)  # each joint's on one foot, everything else free
    swing_inverse = inverse[np.ix_(dofs[LEG_JOINTS], dofs[LEG_JOINTS])]  # the swing joints' block, coupled
    budget = swing_budget(servo.kp, servo.kd, damping - relief[LEG_JOINTS], free[LEG_JOINTS], delay, margin)
    if cfg.actuator.coupled_budget:  # 6. the leg's coupled modes within the budget too
        budget = _coupled_budget(budget, swing_inverse, damping - relief[LEG_JOINTS], delay)
    kp = np.asarray(servo.kp, dtype=float)
    nominal = np.where(np.arange(5) < 3, servo.leg_scale, servo.ankle_scale)
    soften_to = np.minimum(1.0, nominal * np.divide(kp, budget.kp, out=np.ones(5), where=budget.kp > 0.0))
    feedforward = np.stack([held[LEG_JOINTS, LEG_JOINTS], held[RIGHT_LEG, RIGHT_LEG]])
    ref_damping = np.maximum(0.0, damping - relief[LEG_JOINTS] - budget.relief)
    damped = {"relief": budget.relief, "ref_damping": ref_damping}
    if cfg.actuator.decoupled_servo:  # 7. every coupled mode where its joints were budgeted
        damped = _decoupled(swing_inverse, damping - relief[LEG_JOINTS], ref_damping)
    budgeted = dataclasses.replace(servo, kp=budget.kp, kd=budget.kd, soften_to=soften_to, inertia=feedforward,
                                   reaction=hip_reaction_map(model, names, qpos), **damped)
    hips = free[[7, 8]]  # the right (stance) hip's roll and pitch
    trunk_kp, trunk_kd = budget_pd(float(hips.min()), cfg.torques.base_kp_nm_rad, cfg.torques.base_kd_nms_rad,
                                   delay, margin, lead_max_rad=TRUNK_LEAD_RAD)
    return LoopDesign(budgeted, relief, trunk_kp, trunk_kd, delay)
