"""Gains within the loop's delay: a phase-margin rule on each light loop's PD.

A joint of inertia ``I`` under a PD (``kp``, ``kd``) behind a loop delay ``T`` has the open
loop ``L(s) = (kp + kd s) e^(-s T) / (I s^2)``. It crosses over where ``|L| = 1``,

    w_c^2 = (kd^2 + sqrt(kd^4 + 4 I^2 kp^2)) / (2 I^2),

with the phase margin ``atan(kd w_c / kp) - w_c T``. Scaling the PD to ``(s^2 kp, s kd)``
moves the crossover to ``s w_c`` and keeps its lead ``atan(kd w_c / kp)``, so the largest
scale that keeps a margin ``phi`` is ``s = (lead - phi) / (w_c T)`` in closed form; a PD
with too little lead for that is given more (:func:`budget_pd`).

The delay the controller assumes (:class:`ActuatorParams`) is the sensor and torque
delays, the servo's lag taken as a delay of its time constant ``1 / (2 pi f)`` (its phase
``atan(w / 2 pi f)`` is never more) and half a control period of zero-order hold. Which
inertia each loop sees, and how the budget is applied to the swing servo, the trunk's PD and
the DCM law, is loop_design.py's; the inertias are loop_inertias.py's. Eq. (6)'s D acts on
every joint: on a light joint (an ankle, whose foot tipping onto an edge is free of the
ground) it is itself a loop, kept within :func:`damping_limit` by giving the rest back
(``joint_torques.TORQUES.relief``). A swing joint's damping is its servo's kd plus what is
left of D; where the budget leaves less, the servo gives the difference back too
(``SwingServo.relief``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from compliant_walk.controller.params.actuator_params import ActuatorParams

#: the most phase lead :func:`budget_pd` gives a PD that has less (75 deg: short of pure damping's 90)
LEAD_MAX_RAD = math.radians(75.0)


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


def budget_pd(inertia: float, kp: float, kd: float, delay_s: float, margin_rad: float,
              lead_max_rad: float = LEAD_MAX_RAD) -> tuple[float, float]:
    """The PD (kp, kd) that keeps ``margin_rad`` behind ``delay_s``: the given one where it does;
    else the one crossing over at the highest frequency up to its own that does, with the phase
    lead ``margin + w T``, at most the larger of its own lead and ``lead_max_rad``:
    ``kp = I w^2 cos(lead)``, ``kd = I w sin(lead)``. A PD keeping its lead is so scaled to
    ``(s^2 kp, s kd)``; a stiff one (little lead) trades stiffness for damping at its crossover."""
    w0 = crossover_rad_s(inertia, kp, kd)
    if w0 == 0.0 or delay_s <= 0.0 or phase_margin_rad(inertia, kp, kd, delay_s) >= margin_rad:
        return kp, kd
    lead_max = max(math.atan2(kd * w0, kp), lead_max_rad)
    w = min(w0, max(0.0, lead_max - margin_rad) / delay_s)
    lead = margin_rad + w * delay_s
    return inertia * w * w * math.cos(lead), inertia * w * math.sin(lead)


@dataclass(frozen=True)
class SwingBudget:
    """The swing servo's gains within the loop budget, one leg's five joints (hip roll, hip
    pitch, knee, ankle pitch, ankle roll)."""

    kp: np.ndarray      # (5,) [N m/rad]
    kd: np.ndarray      # (5,) the servo's own damping [N m s/rad], >= 0
    relief: np.ndarray  # (5,) eq. (6)'s damping the servo gives back [N m s/rad], >= 0
    scale: np.ndarray   # (5,) each joint's damping against its own (1: unchanged)
    margin_rad: np.ndarray  # (5,) each joint's phase margin at the budgeted gains


def damping_limit(inertia: float, delay_s: float, margin_rad: float) -> float:
    """The largest damping [N m s/rad] alone on the inertia ``inertia`` that keeps ``margin_rad``
    behind ``delay_s``: its loop ``D e^(-s T) / (I s)`` crosses over at ``D / I`` with the margin
    ``pi / 2 - D T / I`` (inf without delay)."""
    if delay_s <= 0.0:
        return math.inf
    return inertia * max(0.0, 0.5 * math.pi - margin_rad) / delay_s


def damping_relief(damping_nms_rad: float, inertias: np.ndarray, delay_s: float, margin_rad: float) -> np.ndarray:
    """Per joint, the part of eq. (6)'s D above :func:`damping_limit` of its inertia (the distal
    links', the others held: a stance foot tipping onto an edge is a light joint) [N m s/rad]."""
    return np.array([max(0.0, damping_nms_rad - damping_limit(i, delay_s, margin_rad)) for i in inertias])


def swing_budget(kp, kd, damping_nms_rad, inertias: np.ndarray, delay_s: float,
                 margin_rad: float) -> SwingBudget:
    """Each joint's PD, its damping the servo's ``kd`` plus eq. (6)'s ``damping_nms_rad`` (one number,
    or one per joint: what is left of D after :func:`damping_relief`), lowered (:func:`budget_pd`)
    to keep ``margin_rad`` behind ``delay_s``, split back into the servo's own damping and the part of
    D it gives back."""
    kp, kd = np.asarray(kp, dtype=float), np.asarray(kd, dtype=float)
    n = len(kp)
    damping = np.broadcast_to(np.asarray(damping_nms_rad, dtype=float), (n,))
    out_kp, out_kd, relief, scale, margin = (np.empty(n) for _ in range(5))
    for j in range(n):
        total = kd[j] + damping[j]
        out_kp[j], damped = budget_pd(inertias[j], kp[j], total, delay_s, margin_rad)
        out_kd[j], relief[j] = max(0.0, damped - damping[j]), max(0.0, damping[j] - damped)
        scale[j], margin[j] = damped / total if total > 0.0 else 1.0, phase_margin_rad(inertias[j], out_kp[j], damped,
                                                                                         delay_s)
    return SwingBudget(out_kp, out_kd, relief, scale, margin)


