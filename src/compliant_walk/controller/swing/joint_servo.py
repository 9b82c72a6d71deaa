"""(2c) Joint PD servo of the swing leg, with gains lowered before touchdown.

The gains are constant through the swing except after ``soften_from`` of it, where the
hip and knee gains fall linearly to ``leg_scale`` and the ankle gains to ``ankle_scale``
of their value at touchdown, so the sole settles onto whatever ground is there. The PD is
ramped in after lift-off to avoid a torque step.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from compliant_walk.controller.kernels.cubic import ramp
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import new_record, record_dtype

N_JOINTS = 5    # a leg's servoed joints: hip roll, hip pitch, knee, ankle pitch, ankle roll
FIRST_ANKLE = 3  # joints before it soften to leg_scale, the ankles from it to ankle_scale
# what servo_torque reads of SwingServo (its record, kernels/records.py)
SERVO = record_dtype(
    ("kp", "f8", N_JOINTS),   # [N m/rad]
    ("kd", "f8", N_JOINTS),   # [N m s/rad]
    ("soften_from", "f8"),    # the swing phase the softening starts at
    ("leg_scale", "f8"),      # the hip and knee gains' scale at touchdown
    ("ankle_scale", "f8"),    # the ankles'
    ("relief", "f8", N_JOINTS),  # eq. (6)'s damping given back [N m s/rad] (controller/params/loop_budget.py)
)


@dataclass(frozen=True)
class SwingServo:
    """PD gains for one leg's five active joints: hip roll, hip pitch, knee, ankle pitch, ankle roll."""

    kp: np.ndarray      # (5,) [N m/rad]
    kd: np.ndarray      # (5,) [N m s/rad]
    soften_from: float = 0.75
    leg_scale: float = 0.3
    ankle_scale: float = 0.1
    ramp_in_s: float = 0.1
    #: (5,) [N m s/rad] added as ``+relief qd``, neither ramped nor softened: the part of eq. (6)'s
    #: damping the loop budget takes off the swing joints (None: zeros)
    relief: np.ndarray | None = None
    record: np.recarray = field(init=False, repr=False, compare=False)  # the fields above, for servo_torque

    def __post_init__(self) -> None:
        if self.relief is None:
            object.__setattr__(self, "relief", np.zeros(N_JOINTS))
        for name in ("kp", "kd", "relief"):
            value = getattr(self, name)
            if np.shape(value) != (N_JOINTS,) or np.asarray(value).dtype != np.float64:
                raise ValueError(f"SwingServo.{name} must be a float64 array of shape ({N_JOINTS},), got {value!r}")
        record = new_record(SERVO)
        r = record[0]
        r.kp, r.kd, r.soften_from, r.leg_scale, r.ankle_scale = (self.kp, self.kd, self.soften_from, self.leg_scale,
                                                                 self.ankle_scale)
        r.relief = self.relief
        record.flags.writeable = False
        object.__setattr__(self, "record", record)

    def torque(self, q_des: np.ndarray, qd_des: np.ndarray, q: np.ndarray, qd: np.ndarray,
               swing_phase: float, since_lift_off_s: float, out: np.ndarray | None = None) -> np.ndarray:
        """PD torques [N m] for the five joints (into ``out`` if given)."""
        out = np.empty(N_JOINTS) if out is None else out
        servo_torque.unchecked(self.record, ramp(since_lift_off_s, self.ramp_in_s), swing_phase, q_des, qd_des, q, qd, out)
        return out


@kernel("void(servo, f8, f8, f8[:], f8[:], f8[:], f8[:], f8[:])", writes=("out",), records={"servo": SERVO})
def servo_torque(servo, ramp_in, swing_phase, q_des, qd_des, q, qd, out):
    """scale x (Kp (q_d - q) + Kd (qd_d - qd)) [N m] for the five joints (angles [rad],
    rates [rad/s], swing phase in [0, 1]; ``servo``: :attr:`SwingServo.record`), the scale being the
    lift-off ramp ``ramp_in`` times the softening: after ``soften_from`` of the swing the hip and knee
    gains fall linearly to ``leg_scale`` and the ankle gains to ``ankle_scale``; plus ``relief qd``, unscaled."""
    g = servo[0]
    kp, kd, soften_from, leg_scale, ankle_scale, relief = g.kp, g.kd, g.soften_from, g.leg_scale, g.ankle_scale, g.relief
    w = 0.0
    if swing_phase > soften_from and soften_from < 1.0:
        w = (swing_phase - soften_from) / (1.0 - soften_from)
    for j in range(N_JOINTS):
        soften = 1.0 + w * ((leg_scale if j < FIRST_ANKLE else ankle_scale) - 1.0)
        out[j] = ramp_in * soften * (kp[j] * (q_des[j] - q[j]) + kd[j] * (qd_des[j] - qd[j]))
        if relief[j] != 0.0:
            out[j] += relief[j] * qd[j]
