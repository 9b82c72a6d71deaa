"""(1b) CoM regulator on the CoM-ZMP (point-mass) model.

    f_P = m (rdd_d + Kp (r_d - r_C) + Kd (rd_d - rd_C)) + m g e_z

feed-forward + PD + gravity compensation. The desired ground applied force passes through
the CoM, which fixes the CoP on the ground at depth z_P below the CoM:

    x_P = z_P f_xP / f_zP,   y_P = z_P f_yP / f_zP   (measured from the CoM).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GRAVITY_M_S2 = 9.81


@dataclass(frozen=True)
class ComRegulator:
    """Gains of (1b). Horizontal error is clipped to ``error_limit_m`` (DESIGN.md section 10)."""

    mass_kg: float
    kp: np.ndarray  # (3,) [1/s^2]
    kd: np.ndarray  # (3,) [1/s]
    error_limit_m: float = 0.05
    feedforward: bool = True
    min_vertical_fraction: float = 0.3   # f_zP is kept in [0.3, 2.5] m g
    max_vertical_fraction: float = 2.5

    def ground_force(self, com_des: np.ndarray, vel_des: np.ndarray, acc_des: np.ndarray,
                     com: np.ndarray, vel: np.ndarray) -> np.ndarray:
        """Desired ground applied force f_P [N] in the support frame."""
        err = com_des - com
        horizontal = float(np.hypot(err[0], err[1]))
        if horizontal > self.error_limit_m:
            err[:2] *= self.error_limit_m / horizontal
        acc = self.kp * err + self.kd * (vel_des - vel)
        if self.feedforward:
            acc = acc + acc_des
        f_p = self.mass_kg * acc
        weight = self.mass_kg * GRAVITY_M_S2
        f_p[2] = min(max(f_p[2] + weight, self.min_vertical_fraction * weight), self.max_vertical_fraction * weight)
        return f_p


def cop_from_force(f_p: np.ndarray, ground_depth_m: float) -> np.ndarray:
    """CoP of a force through the CoM, from the CoM; ``ground_depth_m`` = z_P < 0 [m]."""
    return np.array([ground_depth_m * f_p[0] / f_p[2], ground_depth_m * f_p[1] / f_p[2], ground_depth_m])
