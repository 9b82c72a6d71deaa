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
    ("soften_to", "f8", N_JOINTS),  # each joint's gain scale at touchdown (leg_scale, ankle_scale unless budgeted)
    # the feedforward of a slow actuator (controller/params/loop_design.py; 0: none)
    ("feedforward", "i8"),                        # 1: the planned motion's torque is fed forward
    ("inertia", "f8", (2, N_JOINTS, N_JOINTS)),   # each swing leg's block of M, the trunk held [kg m^2]
    ("ref_damping", "f8", N_JOINTS),              # eq. (6)'s D left on each joint, also on the reference rate [N m s/rad]
    ("reaction", "f8", (2, 2, 2)),                # a swing hip's (roll, pitch) torque to the stance hip's that cancels it
    # the decoupled servo (controller/params/loop_design.py; 0: each joint's PD its own torque)
    ("decoupled", "i8"),                          # 1: the joints' PD torques go through ``coupling``
    ("coupling", "f8", (N_JOINTS, N_JOINTS)),     # M_free diag(1 / M_free^-1_jj): each joint's PD to the leg's torques
    ("error_damping", "f8", N_JOINTS),            # eq. (6)'s D left on each joint, on the rate error [N m s/rad]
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
    #: (5,) each joint's scale at touchdown (None: leg_scale for the hip and knee, ankle_scale for the ankles)
    soften_to: np.ndarray | None = None
    #: the slow actuator's feedforward (controller/params/loop_design.py; None: none): (2, 5, 5) each
    #: swing leg's inertia [kg m^2], (5,) eq. (6)'s D applied to the reference rate too [N m s/rad], and
    #: (2, 2, 2) the map of a swing hip's (roll, pitch) torque to the stance hip's that cancels it
    inertia: np.ndarray | None = None
    ref_damping: np.ndarray | None = None
    reaction: np.ndarray | None = None
    #: the decoupled servo (controller/params/loop_design.py; None: none): (5, 5) the map of each joint's
    #: PD torque (on its own inertia) to the leg's torques, and (5,) eq. (6)'s D left on each joint, which
    #: then damps the rate error inside the map (the servo's ``relief`` gives all of it back)
    coupling: np.ndarray | None = None
    error_damping: np.ndarray | None = None
    record: np.recarray = field(init=False, repr=False, compare=False)  # the fields above, for servo_torque

    def __post_init__(self) -> None:
        if self.relief is None:
            object.__setattr__(self, "relief", np.zeros(N_JOINTS))
        if self.soften_to is None:
            object.__setattr__(self, "soften_to", np.where(np.arange(N_JOINTS) < FIRST_ANKLE, float(self.leg_scale),
                                                           float(self.ankle_scale)))
        for name in ("kp", "kd", "relief", "soften_to"):
            value = getattr(self, name)
            if np.shape(value) != (N_JOINTS,) or np.asarray(value).dtype != np.float64:
                raise ValueError(f"SwingServo.{name} must be a float64 array of shape ({N_JOINTS},), got {value!r}")
        feedforward = (self.inertia, self.ref_damping, self.reaction)
        if any(v is not None for v in feedforward):
            shapes = tuple(np.shape(v) for v in feedforward)
            if shapes != ((2, N_JOINTS, N_JOINTS), (N_JOINTS,), (2, 2, 2)):
                raise ValueError("SwingServo.inertia, ref_damping and reaction come together, of shapes (2, 5, 5), "
                                 f"(5,) and (2, 2, 2); got {shapes}")
        if (self.coupling is None) != (self.error_damping is None) or (
                self.coupling is not None and (np.shape(self.coupling), np.shape(self.error_damping))
                != ((N_JOINTS, N_JOINTS), (N_JOINTS,))):
            raise ValueError("SwingServo.coupling and error_damping come together, of shapes (5, 5) and (5,); got "
                             f"{np.shape(self.coupling)} and {np.shape(self.error_damping)}")
        record = new_record(SERVO)
        r = record[0]
        r.kp, r.kd, r.soften_from, r.leg_scale, r.ankle_scale = (self.kp, self.kd, self.soften_from, self.leg_scale,
                                                                 self.ankle_scale)
        r.relief, r.soften_to = self.relief, self.soften_to
        if self.inertia is not None:
            r.feedforward, r.inertia, r.ref_damping, r.reaction = 1, self.inertia, self.ref_damping, self.reaction
        if self.coupling is not None:
            r.decoupled, r.coupling, r.error_damping = 1, self.coupling, self.error_damping
        record.flags.writeable = False
        object.__setattr__(self, "record", record)

    @property
    def feeds_forward(self) -> bool:
        """Whether the planned motion's torque is fed forward (a slow actuator's servo)."""
        return self.inertia is not None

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
    gains fall linearly to their ``soften_to`` (``leg_scale`` for the hip and knee, ``ankle_scale`` for the
    ankles, unless budgeted); plus ``relief qd``, unscaled. Decoupled (``decoupled``), each joint's PD
    and ``error_damping (qd_d - qd)`` go to the leg's torques through ``coupling``."""
    g = servo[0]
    kp, kd, soften_from, soften_to, relief = g.kp, g.kd, g.soften_from, g.soften_to, g.relief
    w = 0.0
    if swing_phase > soften_from and soften_from < 1.0:
        w = (swing_phase - soften_from) / (1.0 - soften_from)
    for j in range(N_JOINTS):
        soften = 1.0 + w * (soften_to[j] - 1.0)
        out[j] = ramp_in * soften * (kp[j] * (q_des[j] - q[j]) + kd[j] * (qd_des[j] - qd[j]))
    if g.decoupled != 0:
        c, d = g.coupling, g.error_damping
        p0, p1, p2 = out[0] + d[0] * (qd_des[0] - qd[0]), out[1] + d[1] * (qd_des[1] - qd[1]), \
            out[2] + d[2] * (qd_des[2] - qd[2])
        p3, p4 = out[3] + d[3] * (qd_des[3] - qd[3]), out[4] + d[4] * (qd_des[4] - qd[4])
        for j in range(N_JOINTS):
            out[j] = c[j, 0] * p0 + c[j, 1] * p1 + c[j, 2] * p2 + c[j, 3] * p3 + c[j, 4] * p4
    for j in range(N_JOINTS):
        if relief[j] != 0.0:
            out[j] += relief[j] * qd[j]
