"""Checking each sensor reading before the controller uses it, and riding bad ones through.

A reading is *bad* when any field is non-finite (NaN, inf), out of a physical range, or
stale: ``time_s`` not later than the last accepted time, or more than
``SafetyLimits.time_jump_periods`` control periods after it (a jump), a joint velocity, gyro rate or
measured torque beyond what the robot can do, a joint angle outside the model's joint
range (widened by a margin), or an IMU quaternion whose norm is not 1. The whole check is
one compiled kernel over the five arrays (about 0.3 us a cycle; see
:func:`reading_faults`).

A bad reading is replaced by the last good one, its time advanced by one control period
past the last accepted time (when its own time is not usable), so the controller rides it
through on the last good estimate; ``SafetyLimits.faults_to_safe`` consecutive bad
readings put the controller in safe mode (controller/safety/safe_mode.py). The last good
reading is a copy, taken by the same kernel: a reading whose arrays are views of a buffer
the caller reuses (MuJoCo's ``MjData.sensordata``, a middleware message) cannot change it
afterwards. :meth:`SensorCheck.restart` forgets the time base (a new plan, whose clock may
start anywhere), not the last good reading.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.params import check_fields, param


class Fault(enum.IntFlag):
    """Why a reading is bad (bits of :func:`reading_faults`'s result)."""

    NONE = 0
    TIME = 1             # time_s non-finite or not after the last accepted time
    JOINT_ANGLE = 2      # non-finite, or outside the joint range + margin
    JOINT_VELOCITY = 4   # non-finite, or |qd| above the bound
    JOINT_TORQUE = 8     # non-finite, or |tau| above the bound
    QUATERNION = 16      # non-finite, or norm off 1 by more than the tolerance
    GYRO = 32            # non-finite, or |w| above the bound
    TIME_JUMP = 64       # more than time_jump_periods control periods after the last accepted time


@dataclass(frozen=True)
class SafetyLimits:
    """What the controller accepts as a reading and as a posture, and what it does otherwise."""

    joint_speed_max_rad_s: float = param(30.0, lo=1.0, hi=1000.0, unit="rad/s",
                                         doc="largest plausible joint speed (the nominal walk peaks at 3.1 rad/s)")
    gyro_max_rad_s: float = param(20.0, lo=1.0, hi=1000.0, unit="rad/s", doc="largest plausible trunk rate")
    joint_torque_max_nm: float = param(1500.0, lo=10.0, hi=1e5, unit="N m",
                                       doc="largest plausible measured joint torque (5 x the largest motor limit)")
    joint_range_margin_rad: float = param(0.2, lo=0.0, hi=3.2, unit="rad",
                                          doc="how far outside the model's joint range an angle may read")
    quat_norm_tolerance: float = param(0.01, lo=1e-9, hi=0.5, doc="largest accepted | |q| - 1 | of the IMU quaternion")
    time_jump_periods: float = param(5.0, lo=1.0, hi=1e6,
                                     doc="a reading stamped more than this many control periods after the last "
                                         "accepted one is a fault (a time jump), ridden through like a NaN")
    faults_to_safe: int = param(3, lo=1, hi=1000, doc="consecutive bad readings after which safe mode is entered")
    fall_tilt_deg: float = param(30.0, lo=1.0, hi=90.0, unit="deg",
                                 doc="estimated trunk tilt (IMU) beyond which the controller declares a fall")
    fall_com_height_m: float = param(0.45, lo=0.0, hi=1.0, unit="m",
                                     doc="estimated CoM height above the lower sole below which it declares a fall")
    safe_damping_nms_rad: float = param(20.0, lo=0.0, hi=500.0, unit="N m s/rad",
                                        doc="joint damping in safe mode, tau = -D qd")

    def __post_init__(self) -> None:
        check_fields(self, "safety.")


class SensorCheck:
    """The check, the last good reading and the fault counters of one controller."""

    def __init__(self, limits: SafetyLimits, joint_range_rad: np.ndarray, period_s: float):
        """``joint_range_rad``: (12, 2) the model's joint ranges [rad], order names.JOINTS."""
        self.limits = limits
        m = limits.joint_range_margin_rad
        # one array for the kernel: angle lower bounds (12), upper bounds (12), then the
        # joint speed, gyro rate, torque and quaternion-norm bounds and the largest time step [s]
        self.bounds = np.concatenate([joint_range_rad[:, 0] - m, joint_range_rad[:, 1] + m,
                                      [limits.joint_speed_max_rad_s, limits.gyro_max_rad_s, limits.joint_torque_max_nm,
                                       limits.quat_norm_tolerance, limits.time_jump_periods * period_s]])
        self.period_s = period_s
        n = joint_range_rad.shape[0]
        self._good = np.zeros(3 * n + 7)  # the last good reading's arrays, copied by the kernel (views below)
        self._good_arrays = (self._good[:n], self._good[n:2 * n], self._good[2 * n:3 * n], self._good[3 * n:3 * n + 4],
                             self._good[3 * n + 4:])
        self._good_time_s: float | None = None  # the last good reading's time [s]; None: none yet
        self.last_time_s = -math.inf  # the last accepted (or substituted) time [s]; -inf: no time base
        self.faults = 0               # bad readings so far
        self.consecutive = 0          # bad readings in a row, up to now
        self.last_fault = Fault.NONE  # what was wrong with the last bad reading

    @property
    def last_good(self) -> SensorReading | None:
        """The last good reading (its arrays are this check's copy: valid until the next good one), or None."""
        if self._good_time_s is None:
            return None
        return SensorReading(self._good_time_s, *self._good_arrays)

    @property
    def last_good_joint_vel_rad_s(self) -> np.ndarray | None:
        """(n,) the last good reading's joint velocities [rad/s] (this check's copy), or None before one."""
        return None if self._good_time_s is None else self._good_arrays[1]

    def admit(self, reading: SensorReading) -> SensorReading | None:
        """The reading to use this cycle: ``reading`` itself when good; else the last good
        reading at a usable time (None when there is no good one or no time base yet).
        Counts the faults."""
        r = reading
        bits = reading_faults.unchecked(r.time_s, self.last_time_s, r.joint_pos_rad, r.joint_vel_rad_s, r.joint_torque_nm,
                                        r.imu_quat_wxyz, r.imu_gyro_rad_s, self.bounds, self._good)
        if bits == 0:
            self.consecutive = 0
            self._good_time_s = self.last_time_s = reading.time_s
            return reading
        self.faults += 1
        self.consecutive += 1
        self.last_fault = Fault(bits)
        if not math.isfinite(self.last_time_s):  # no time base: nothing to ride through on
            return None
        time_ok = not bits & (Fault.TIME | Fault.TIME_JUMP)
        t = self.last_time_s = reading.time_s if time_ok else self.last_time_s + self.period_s
        if self._good_time_s is None:
            return None
        return SensorReading(t, *self._good_arrays)

    def restart(self) -> None:
        """Forget the time base (the next reading may be stamped at any time) and the faults in
        a row; the last good reading and the fault count stay."""
        self.last_time_s = -math.inf
        self.consecutive = 0

    @property
    def too_many(self) -> bool:
        """Whether the consecutive bad readings have reached ``faults_to_safe``."""
        return self.consecutive >= self.limits.faults_to_safe


@kernel("i8(f8, f8, f8[:], f8[:], f8[:], f8[:], f8[:], f8[:], f8[:])", writes=("good",))
def reading_faults(time_s, last_time_s, q, qd, tau, quat, gyro, bounds, good):
    """The :class:`Fault` bits of one reading (0: good, and its arrays then copied into
    ``good`` (3 n + 7,): q, qd, tau, quat, gyro). ``bounds``: n lower and n upper joint
    angles [rad] (n joints), then the joint speed [rad/s], gyro rate [rad/s], measured
    torque [N m] and quaternion norm bounds, and the largest step past ``last_time_s`` [s]
    (-inf there: no time base, any finite time is good). Every comparison is written so
    that NaN fails it (``not (x <= bound)``)."""
    bits = 0
    n = q.shape[0]
    if not (time_s > last_time_s and time_s < math.inf):
        bits |= 1
    elif not (time_s - last_time_s <= bounds[2 * n + 4]) and last_time_s > -math.inf:
        bits |= 64
    speed, rate, torque, norm_tol = bounds[2 * n], bounds[2 * n + 1], bounds[2 * n + 2], bounds[2 * n + 3]
    for j in range(n):
        if not (bounds[j] <= q[j] <= bounds[n + j]):
            bits |= 2
        if not (abs(qd[j]) <= speed):
            bits |= 4
        if not (abs(tau[j]) <= torque):
            bits |= 8
    norm2 = 0.0
    for i in range(4):
        norm2 += quat[i] * quat[i]
    if not (abs(math.sqrt(norm2) - 1.0) <= norm_tol):
        bits |= 16
    for i in range(3):
        if not (abs(gyro[i]) <= rate):
            bits |= 32
    if bits == 0:
        for j in range(n):
            good[j], good[n + j], good[2 * n + j] = q[j], qd[j], tau[j]
        for i in range(4):
            good[3 * n + i] = quat[i]
        for i in range(3):
            good[3 * n + 4 + i] = gyro[i]
    return bits
