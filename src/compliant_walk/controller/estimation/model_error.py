"""What the controller's model gets wrong, estimated from the CoM error the regulator leaves.

The (1b) regulator's gravity term is m g with the *model's* mass m, and eq. (6) compensates
gravity with the sum of the corner forces: on a plant 20 % lighter than its model the legs
get 20 % more gravity torque than they need (measured on `level` without this block: the
CoM 2 cm above its reference, the horizontal error up to 3 cm, torque jumps of 25 N m at
the phase changes). On a trunk whose CoM sits a few centimetres off the model's, the CoP
the regulator asks for is off the true CoM by as much.

Both leave a steady CoM error, which this block integrates into a correction of f_P:

    a_z += dt ki_z e_z                                  (bounded: the weight correction)
    a_h += dt (ki_xy e_h - a_h / leak_s)                (bounded, leaky: horizontal)
    f_P += m a

so ``m (g + a_z)`` is the estimated weight (used also for the swing leg's gravity and the
touchdown observer) and ``m a_h`` a steady horizontal force that moves the CoP under the
true CoM. The horizontal integral leaks (time constant ``leak_s``) so a transient error,
e.g. while a rocker board tips, does not wind it up for good; the vertical one does not
leak (the weight does not change). The error is the regulator's (desired minus estimated
CoM, horizontal part clipped to its error limit), so the correction sees nothing the
controller does not measure.

The correction is added after the regulator's low-pass on f_P (it is slow by itself; the
regulator's filter state stays uncorrected), and the CoP is recomputed from the corrected
force (the force passes through the CoM).
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import new_record, record_dtype

# the estimate's record (kernels/records.py): its parameters, then its state
MODEL_ERROR = record_dtype(
    ("ki_xy", "f8"), ("ki_z", "f8"),  # the integral gains [1/s^3]
    ("limit_xy", "f8"),               # the horizontal correction's bound [m/s^2]
    ("limit_z", "f8"),                # the vertical one's [m/s^2]
    ("leak", "f8"),                   # 1 / the horizontal leak's time constant [1/s] (0: no leak)
    ("error_limit", "f8"),            # the regulator's bound on the horizontal error [m]
    ("period", "f8"),                 # the control period [s]
    ("mass", "f8"),                   # the model's mass [kg]
    ("accel", "f8", 3),               # the integral: the correction of f_P per kg [m/s^2]
)


class ModelErrorEstimate:
    """Owns the integral state ``accel`` (3,) [m/s^2]: the correction of f_P per kg. Only its
    kernel, :func:`correct_f_p`, writes it (the gaits' fused kernels call that kernel on
    :attr:`record`); :attr:`accel` is a read-only view."""

    def __init__(self, *, mass_kg: float, gravity_m_s2: float, ki_xy: float, ki_z: float, limit_xy_m_s2: float,
                 weight_fraction: float, leak_s: float, error_limit_m: float, period_s: float):
        """The model's mass [kg] and gravity [m/s^2]; ``ki_xy``, ``ki_z`` [1/s^3];
        ``limit_xy_m_s2`` bounds the horizontal correction; ``weight_fraction`` bounds the
        weight correction to +-fraction of the model's weight; ``leak_s`` [s] the
        horizontal leak's time constant (0: no leak); ``error_limit_m`` the regulator's
        bound on the horizontal error [m]; ``period_s`` the control period [s]."""
        if mass_kg <= 0.0 or gravity_m_s2 <= 0.0 or period_s <= 0.0 or leak_s < 0.0:
            raise ValueError("mass_kg, gravity_m_s2 and period_s must be > 0 and leak_s >= 0")
        self.mass_kg, self.gravity_m_s2 = float(mass_kg), float(gravity_m_s2)
        self.record = new_record(MODEL_ERROR)
        r = self.record[0]
        r.ki_xy, r.ki_z, r.limit_xy, r.limit_z = ki_xy, ki_z, limit_xy_m_s2, weight_fraction * gravity_m_s2
        r.leak = 1.0 / leak_s if leak_s > 0.0 else 0.0
        r.error_limit, r.period, r.mass = error_limit_m, period_s, mass_kg
        self.accel = r.accel.view()
        self.accel.flags.writeable = False

    @property
    def weight_n(self) -> float:
        """The estimated weight m (g + a_z) [N]."""
        return self.mass_kg * (self.gravity_m_s2 + self.accel.item(2))

    def corrected(self, com_desired: np.ndarray, com: np.ndarray, f_p: np.ndarray, cop: np.ndarray) -> np.ndarray:
        """Integrate this cycle's error (desired ``com_desired`` and estimated ``com`` (3,) in G
        [m]) and return f_P + m a, a fresh (3,) [N] (``f_p`` itself is not changed); ``cop``
        (3,) [m from the CoM; cop[2] is the ground depth] is recomputed in place."""
        out = np.empty(3)
        correct_f_p(self.record, com_desired, com, f_p, out, cop)
        return out


@kernel("void(estimate, f8[:], f8[:], f8[:], f8[:], f8[:])", writes=("estimate", "out", "cop"),
        records={"estimate": MODEL_ERROR})
def correct_f_p(estimate, com_desired, com, f_p, out, cop):
    """One cycle of :class:`ModelErrorEstimate` (a kernel, the only writer of its ``accel``):
    ``out`` = f_P + m a [N] and its CoP ``cop`` (z: the ground's depth, kept) from the
    desired and estimated CoM [m]; ``estimate``: :attr:`ModelErrorEstimate.record`."""
    e = estimate[0]
    ki_xy, ki_z, limit_xy, limit_z = e.ki_xy, e.ki_z, e.limit_xy, e.limit_z
    leak, error_limit, dt, mass, accel = e.leak, e.error_limit, e.period, e.mass, e.accel
    ex, ey = com_desired[0] - com[0], com_desired[1] - com[1]
    horizontal = math.hypot(ex, ey)
    if horizontal > error_limit:
        ex, ey = ex * error_limit / horizontal, ey * error_limit / horizontal
    accel[0] += dt * (ki_xy * ex - leak * accel[0])
    accel[1] += dt * (ki_xy * ey - leak * accel[1])
    norm = math.hypot(accel[0], accel[1])
    if norm > limit_xy:
        accel[0] *= limit_xy / norm
        accel[1] *= limit_xy / norm
    accel[2] = min(max(accel[2] + dt * ki_z * (com_desired[2] - com[2]), -limit_z), limit_z)
    for i in range(3):
        out[i] = f_p[i] + mass * accel[i]
    cop[0], cop[1] = cop[2] * out[0] / out[2], cop[2] * out[1] / out[2]


def offset_shift(accel: np.ndarray, height_per_g_s2: float, limit_m: float) -> np.ndarray:
    """(2,) how far the estimated CoM sits from the true one [m], from the horizontal
    integral: in steady support the CoP is under the true CoM, and the integral's a_h moves
    the CoP from the estimate by -z a_h / g, so true - estimate = -z a_h / g; the CoM goal
    of the estimate moves by the opposite, z a_h / g, so the true CoM reaches the goal.
    ``height_per_g_s2``: z / g [s^2]; the shift's length is clipped to ``limit_m`` [m]."""
    shift = height_per_g_s2 * np.asarray(accel[:2], dtype=float)
    norm = float(np.hypot(shift[0], shift[1]))
    return shift * (limit_m / norm) if norm > limit_m else shift
