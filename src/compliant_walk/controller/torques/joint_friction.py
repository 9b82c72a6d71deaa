"""The joints' Coulomb friction fed forward, at the value the controller is told
(``[controller] actuator_friction_nm``; docs/design.md, "Joint friction fed forward").

A joint with Coulomb friction f_c loses f_c of its torque against its motion, so the torques of
eq. (6) and of the swing servo arrive short by as much: the swing lags its reference and the
stance leg's torques miss their forces. The controller cannot measure f_c, but may be told its
nominal value, as it may be told the servo's bandwidth. Each joint then gets

    tau += f_c tanh(qd / v0)

from its measured velocity qd, with v0 (``actuator_friction_velocity_rad_s``) wide enough that
the encoders' noise on a joint at rest stays inside it. At rest it adds nothing: static friction
holds the joint where eq. (6) leaves it.
"""

from __future__ import annotations

import numpy as np


class FrictionFeedForward:
    """Adds the told Coulomb friction, in the direction each joint moves, to a cycle's torques."""

    def __init__(self, *, friction_nm: float, velocity_rad_s: float) -> None:
        """``friction_nm`` [N m] > 0, ``velocity_rad_s`` [rad/s] > 0."""
        if not (friction_nm > 0.0 and velocity_rad_s > 0.0):
            raise ValueError(f"FrictionFeedForward: friction_nm and velocity_rad_s must be > 0, got "
                             f"{friction_nm!r}, {velocity_rad_s!r}")
        self.friction_nm, self.inverse_velocity = friction_nm, 1.0 / velocity_rad_s
        self._buffer = np.empty(0)

    def add(self, tau: np.ndarray, joint_vel_rad_s: np.ndarray) -> None:
        """``tau`` [N m] += friction_nm tanh(qd / v0), in place (both in the robot's joint order)."""
        if self._buffer.shape != tau.shape:
            self._buffer = np.empty_like(tau)
        b = self._buffer
        np.multiply(joint_vel_rad_s, self.inverse_velocity, out=b)
        np.tanh(b, out=b)
        b *= self.friction_nm
        tau += b
