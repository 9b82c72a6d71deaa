"""(2c) Joint PD servo of the swing leg, with gains lowered before touchdown.

The gains are constant through the swing except after ``soften_from`` of it, where the
hip and knee gains fall linearly to ``leg_scale`` and the ankle gains to ``ankle_scale``
of their value at touchdown, so the sole settles onto whatever ground is there. The PD is
ramped in after lift-off to avoid a torque step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from compliant_walk.controller.cubic import ramp


@dataclass(frozen=True)
class SwingServo:
    """PD gains for one leg's five active joints: hip roll, hip pitch, knee, ankle pitch, ankle roll."""

    kp: np.ndarray      # (5,) [N m/rad]
    kd: np.ndarray      # (5,) [N m s/rad]
    soften_from: float = 0.75
    leg_scale: float = 0.3
    ankle_scale: float = 0.1
    ramp_in_s: float = 0.1

    def gain_scale(self, swing_phase: float) -> np.ndarray:
        """(5,) factors on the gains at a swing phase in [0, 1]."""
        if swing_phase <= self.soften_from or self.soften_from >= 1.0:
            return np.ones(5)
        w = (swing_phase - self.soften_from) / (1.0 - self.soften_from)
        leg = 1.0 + w * (self.leg_scale - 1.0)
        ankle = 1.0 + w * (self.ankle_scale - 1.0)
        return np.array([leg, leg, leg, ankle, ankle])

    def torque(self, q_des: np.ndarray, qd_des: np.ndarray, q: np.ndarray, qd: np.ndarray,
               swing_phase: float, since_lift_off_s: float) -> np.ndarray:
        """PD torques [N m] for the five joints."""
        scale = self.gain_scale(swing_phase) * ramp(since_lift_off_s, self.ramp_in_s)
        return scale * (self.kp * (q_des - q) + self.kd * (qd_des - qd))
