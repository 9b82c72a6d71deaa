"""(1b) CoM regulator on the CoM-ZMP (point-mass) model.

    f_P = m (rdd_d + Kp (r_d - r_C) + Kd (rd_d - rd_C)) + m g e_z

feed-forward + PD + gravity compensation. The desired ground applied force passes through
the CoM, which fixes the CoP on the ground at depth z_P below the CoM:

    x_P = z_P f_xP / f_zP,   y_P = z_P f_yP / f_zP   (measured from the CoM).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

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

    def ground_force(self, com_des: np.ndarray, vel_des: np.ndarray, acc_des: np.ndarray,
                     com: np.ndarray, vel: np.ndarray) -> np.ndarray:
        """Desired ground applied force f_P [N] in the support frame.

        Written with Python floats: on 3-vectors they are several times faster than numpy.
        """
        ex, ey, ez = (com_des - com).tolist()
        horizontal = math.hypot(ex, ey)
        if horizontal > self.error_limit_m:
            ex, ey = ex * self.error_limit_m / horizontal, ey * self.error_limit_m / horizontal
        dvx, dvy, dvz = (vel_des - vel).tolist()
        ax, ay, az = acc_des.tolist() if self.feedforward else (0.0, 0.0, 0.0)
        kp, kd, m = self.kp, self.kd, self.mass_kg
        weight = m * GRAVITY_M_S2
        fz = m * (kp[2] * ez + kd[2] * dvz + az) + weight
        fz = min(max(fz, self.min_vertical_fraction * weight), self.max_vertical_fraction * weight)
        return np.array([m * (kp[0] * ex + kd[0] * dvx + ax), m * (kp[1] * ey + kd[1] * dvy + ay), fz])



def cop_from_force(f_p: np.ndarray, ground_depth_m: float) -> np.ndarray:
    """CoP of a force through the CoM, from the CoM; ``ground_depth_m`` = z_P < 0 [m]."""
    fx, fy, fz = f_p.tolist()
    return np.array([ground_depth_m * fx / fz, ground_depth_m * fy / fz, ground_depth_m])
