"""Gains within the loop's delay: a phase-margin rule on each swing joint's PD.

A joint of inertia ``I`` under a PD (``kp``, ``kd``) behind a loop delay ``T`` has the open
loop ``L(s) = (kp + kd s) e^(-s T) / (I s^2)``. It crosses over where ``|L| = 1``,

    w_c^2 = (kd^2 + sqrt(kd^4 + 4 I^2 kp^2)) / (2 I^2),

with the phase margin ``atan(kd w_c / kp) - w_c T``. Scaling the PD to ``(s^2 kp, s kd)``
moves the crossover to ``s w_c`` and keeps its lead ``atan(kd w_c / kp)``, so the largest
scale that keeps a margin ``phi`` is ``s = (lead - phi) / (w_c T)`` in closed form.

The delay the controller assumes (:class:`ActuatorParams`) is the sensor and torque
delays, the servo's lag taken as a delay of its time constant ``1 / (2 pi f)`` (its phase
``atan(w / 2 pi f)`` is never more) and half a control period of zero-order hold. The
inertias are the diagonal of the controller's own M(q) at the model's reference pose
(armature included): each joint's, the others held by their servos. A swing joint's
damping is its servo's kd plus eq. (6)'s D, which acts on every joint; where the budget
leaves less than D, the servo gives the difference back (:attr:`SwingServo.relief`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from compliant_walk.controller.params.actuator_params import ActuatorParams


def loop_delay_s(actuator: ActuatorParams, period_s: float) -> float:
    """The loop delay the controller assumes [s]: 0 for the ideal actuator, else the sensor and
    torque delays, the lag's time constant and half a control period ``period_s``."""
    if actuator.ideal:
        return 0.0
    lag = 1.0 / (2.0 * math.pi * actuator.bandwidth_hz) if actuator.bandwidth_hz > 0.0 else 0.0
    return actuator.sensor_delay_s + actuator.torque_delay_s + lag + 0.5 * period_s


def crossover_rad_s(inertia: float, kp: float, kd: float) -> float:
    """Where ``|(kp + kd s) / (I s^2)| = 1`` [rad/s] (0 without gains)."""
    if kp <= 0.0 and kd <= 0.0:
        return 0.0
    w2 = (kd * kd + math.sqrt(kd ** 4 + 4.0 * inertia * inertia * kp * kp)) / (2.0 * inertia * inertia)
    return math.sqrt(w2)


def phase_margin_rad(inertia: float, kp: float, kd: float, delay_s: float) -> float:
    """The PD loop's phase margin [rad] behind the delay ``delay_s`` (pi without gains)."""
    w = crossover_rad_s(inertia, kp, kd)
    if w == 0.0:
        return math.pi
    return math.atan2(kd * w, kp) - w * delay_s


def budget_scale(inertia: float, kp: float, kd: float, delay_s: float, margin_rad: float) -> float:
    """The scale ``s`` in (0, 1] of the PD ``(s^2 kp, s kd)`` that keeps ``margin_rad`` behind
    ``delay_s``: 1 where the PD already keeps it. A PD whose own lead is below the margin keeps
    half its lead."""
    w = crossover_rad_s(inertia, kp, kd)
    if w == 0.0 or delay_s <= 0.0:
        return 1.0
    lead = math.atan2(kd * w, kp)
    return min(1.0, max(lead - margin_rad, 0.5 * lead) / (w * delay_s))


def joint_inertias(model: mujoco.MjModel, dof_adr: np.ndarray) -> np.ndarray:
    """The diagonal of M(q) [kg m^2] at ``model.qpos0`` for the dofs ``dof_adr``."""
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    return np.array([full[a, a] for a in dof_adr], dtype=float)


@dataclass(frozen=True)
class SwingBudget:
    """The swing servo's gains within the loop budget, one leg's five joints (hip roll, hip
    pitch, knee, ankle pitch, ankle roll)."""

    kp: np.ndarray      # (5,) [N m/rad]
    kd: np.ndarray      # (5,) the servo's own damping [N m s/rad], >= 0
    relief: np.ndarray  # (5,) eq. (6)'s damping the servo gives back [N m s/rad], >= 0
    scale: np.ndarray   # (5,) the scale s of each joint's PD (1: unchanged)
    margin_rad: np.ndarray  # (5,) each joint's phase margin at the budgeted gains


def swing_budget(kp, kd, damping_nms_rad: float, inertias: np.ndarray, delay_s: float,
                 margin_rad: float) -> SwingBudget:
    """Each joint's PD, its damping the servo's ``kd`` plus eq. (6)'s ``damping_nms_rad``, scaled
    (:func:`budget_scale`) to keep ``margin_rad`` behind ``delay_s``, split back into the servo's
    own damping and the part of D it gives back."""
    kp, kd = np.asarray(kp, dtype=float), np.asarray(kd, dtype=float)
    n = len(kp)
    out_kp, out_kd, relief, scale, margin = (np.empty(n) for _ in range(5))
    for j in range(n):
        total = kd[j] + damping_nms_rad
        s = budget_scale(inertias[j], kp[j], total, delay_s, margin_rad)
        out_kp[j], damped = s * s * kp[j], s * total
        out_kd[j], relief[j] = max(0.0, damped - damping_nms_rad), max(0.0, damping_nms_rad - damped)
        scale[j], margin[j] = s, phase_margin_rad(inertias[j], out_kp[j], damped, delay_s)
    return SwingBudget(out_kp, out_kd, relief, scale, margin)
