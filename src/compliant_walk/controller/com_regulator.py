"""(1b) CoM regulator on the CoM-ZMP (point-mass) model.

    f_P = m (rdd_d + Kp (r_d - r_C) + Kd (rd_d - rd_C)) + m g e_z

feed-forward + PD + gravity compensation. The desired ground applied force passes through
the CoM, which fixes the CoP on the ground at depth z_P below the CoM:

    x_P = z_P f_xP / f_zP,   y_P = z_P f_yP / f_zP   (measured from the CoM).

Beyond the paper: f_P passes through a first-order low-pass of time constant
``filter_s`` (0 turns it off, as in the paper). The D term sees the velocity of the CoM
relative to the loaded corners, which changes within a few milliseconds when a rocker board
hits its stop or a landing foot settles; unfiltered, that steps f_P and every joint torque
with it (``compliant-walk bench`` reports the largest torque jump with smooth allocation,
this filter included, and without).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from compliant_walk.controller.kernels.jit import kernel

GRAVITY_M_S2 = 9.81


@dataclass(frozen=True)
class ComRegulator:
    """Gains of (1b). Horizontal error is clipped to ``error_limit_m`` (DESIGN.md section 10)."""

    mass_kg: float
    kp: tuple[float, float, float]  # x, y, z [1/s^2]
    kd: tuple[float, float, float]  # x, y, z [1/s]
    error_limit_m: float = 0.05
    feedforward: bool = True
    min_vertical_fraction: float = 0.3   # f_zP is kept in [0.3, 2.5] m g
    max_vertical_fraction: float = 2.5
    filter_s: float = 0.0                # time constant of the low-pass on f_P [s]
    period_s: float = 0.002              # control period [s]

    def __post_init__(self) -> None:
        if self.filter_s < 0.0 or self.period_s <= 0.0:
            raise ValueError(f"filter_s must be >= 0 and period_s > 0, got {self.filter_s} and {self.period_s}")

    @functools.cached_property
    def _params(self) -> np.ndarray:
        """The parameters as the kernel takes them: Kp (3), Kd (3), mass, error limit,
        feed-forward (1 or 0), min and max vertical fraction, the low-pass's gain per cycle."""
        alpha = self.period_s / (self.filter_s + self.period_s)
        return np.array([*self.kp, *self.kd, self.mass_kg, self.error_limit_m, float(self.feedforward),
                         self.min_vertical_fraction, self.max_vertical_fraction, alpha], dtype=float)

    def ground_force(self, reference: np.ndarray, com: np.ndarray, com_vel: np.ndarray, corners: np.ndarray,
                     corner_vel: np.ndarray, last_fz: np.ndarray, supporting: np.ndarray,
                     f_p: np.ndarray, cop: np.ndarray) -> None:
        """Fill ``f_p`` (3,) [N] and ``cop`` (3,) from the CoM [m] for one cycle.

        Args:
            reference: (4, 3) rows from (1a): unused, desired velocity [m/s], acceleration
                [m/s^2], desired CoM in G [m].
            com, com_vel: (3,) estimated CoM [m] and its velocity [m/s] in G (trunk at rest).
            corners, corner_vel: (8, 3) sole corners in G [m] and their velocities [m/s].
            last_fz: (8,) last cycle's vertical corner forces [N]; supporting: (8,) mask.
            f_p: holds last cycle's f_P on entry (the low-pass's state; f_zP = 0 the
                first time: no filtering then), this cycle's on return.

        The support moves with its loaded corners, so the CoM velocity is taken relative to
        the corners weighted by last cycle's vertical forces (a lifting or landing foot near
        0 N does not jolt it); the ground depth z_P is the same weighted corner height.
        """
        regulate(reference, com, com_vel, corners, corner_vel, last_fz, supporting, self._params, f_p, cop)


@kernel("void(f8[:, :], f8[:], f8[:], f8[:, :], f8[:, :], f8[:], b1[:], f8[:], f8[:], f8[:])", writes=("f_p", "cop"))
def regulate(reference, com, com_vel, corners, corner_vel, last_fz, supporting, params, f_p, cop):
    """(1b) as a kernel; see :meth:`ComRegulator.ground_force` (``params``: its ``_params``)."""
    kp, kd, mass, error_limit = params[0:3], params[3:6], params[6], params[7]
    feedforward, min_fraction, max_fraction, alpha = params[8] != 0.0, params[9], params[10], params[11]
    last_f_p = f_p.copy()
    weights = np.zeros(8)
    total = 0.0
    for k in range(8):
        if supporting[k]:
            weights[k] = max(last_fz[k], 0.0)
            total += weights[k]
    if total <= 1e-9:  # no load known yet: the supporting corners alike
        total = 0.0
        for k in range(8):
            weights[k] = 1.0 if supporting[k] else 0.0
            total += weights[k]
    support_vel = np.zeros(3)
    depth = 0.0
    for k in range(8):
        w = weights[k] / total
        for i in range(3):
            support_vel[i] += w * corner_vel[k, i]
        depth += w * corners[k, 2]
    depth -= com[2]
    error = np.empty(3)
    for i in range(3):
        error[i] = reference[3, i] - com[i]
    horizontal = math.hypot(error[0], error[1])
    if horizontal > error_limit:
        error[0] *= error_limit / horizontal
        error[1] *= error_limit / horizontal
    for i in range(3):
        acc = reference[2, i] if feedforward else 0.0
        f_p[i] = mass * (kp[i] * error[i] + kd[i] * (reference[1, i] - (com_vel[i] - support_vel[i])) + acc)
    weight = mass * GRAVITY_M_S2
    f_p[2] = min(max(f_p[2] + weight, min_fraction * weight), max_fraction * weight)
    if last_f_p[2] > 0.0:  # the low-pass (alpha = 1: none)
        for i in range(3):
            f_p[i] = last_f_p[i] + alpha * (f_p[i] - last_f_p[i])
    # the force passes through the CoM: its CoP at depth z_P (from the CoM)
    cop[0], cop[1], cop[2] = depth * f_p[0] / f_p[2], depth * f_p[1] / f_p[2], depth
