"""The safety layer: the block around the walking controller's cycle.

Each reading goes through the sensor check first (sensor_check.py: a bad one is ridden
through on the last good one); the cycle's torques then through the torque finish
(safe_mode.finish_torques: clamped to the motor limits, and the estimate checked for a
fall). Too many bad readings in a row, a fall, an exception in the cycle or a non-finite
torque enter safe mode (safe_mode.py), which says why (:class:`SafeReason`) and stays until
:meth:`SafetyLayer.restart` (the controller's ``resume()`` or ``reset()``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from compliant_walk.controller.estimation.estimation import KINEMATIC_STATE
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.safety.safe_mode import (
    FALL_IN_ESTIMATE,
    SAFE,
    TORQUE_NOT_FINITE,
    ControllerMode,
    SafeReason,
    damping_torques,
    finish_torques,
)
from compliant_walk.controller.safety.sensor_check import SafetyLimits, SensorCheck


def _not_wrapped(reading: SensorReading) -> np.ndarray:
    """The cycle of a SafetyLayer not yet given one."""
    raise RuntimeError("SafetyLayer.step before SafetyLayer.wrap: no control cycle and no estimate to check")


class SafetyLayer:
    """The sensor check, safe mode and the torque finish of one controller."""

    def __init__(self, limits: SafetyLimits, joint_range_rad: np.ndarray, torque_limit_nm: np.ndarray,
                 period_s: float):
        """``joint_range_rad`` (n, 2) and ``torque_limit_nm`` (n,): the model's, order names.JOINTS."""
        self.limits = limits
        self.check = SensorCheck(limits, joint_range_rad, period_s)
        self.torque_limit = torque_limit_nm
        self._cos_fall_tilt = float(np.cos(np.radians(limits.fall_tilt_deg)))
        self._safe_tau = np.zeros(torque_limit_nm.shape[0])
        self.reading_fault = False  # whether this cycle's reading was bad
        self._cycle: Callable[[SensorReading], np.ndarray] = _not_wrapped  # until wrap()
        self._estimate: np.ndarray | None = None  # read only after the wrapped cycle ran (step)
        self.restart()

    def wrap(self, cycle: Callable[[SensorReading], np.ndarray], estimate: np.ndarray) -> None:
        """The cycle :meth:`step` runs on a checked reading (it returns the joint torques and
        may raise), and the estimator's state record (``KinematicState.record``, which the
        cycle fills) that the fall check reads. Until it is called, :meth:`step` enters safe mode
        (SafeReason.FAILURE, saying so)."""
        if estimate.dtype != KINEMATIC_STATE or estimate.shape != (1,):  # the fall check reads it unchecked
            raise ValueError(f"SafetyLayer.wrap: the estimate must be KinematicState.record, got {estimate.dtype} "
                             f"{estimate.shape}")
        self._cycle, self._estimate = cycle, estimate

    def restart(self) -> None:
        """Normal mode, and a new time base for the sensor check (its last good reading kept)."""
        self.mode = ControllerMode.NORMAL
        self.reason = SafeReason.NONE
        self.since_s: float | None = None  # time safe mode was entered [s]
        self.failure: str | None = None    # what failed, for SafeReason.FAILURE
        self.check.restart()

    def step(self, reading: SensorReading) -> np.ndarray:
        """Joint torques [N m] for ``reading``: the wrapped cycle (:meth:`wrap`) on the checked
        reading, finished; or safe mode's. Never raises."""
        check = self.check
        used = check.admit(reading)
        self.reading_fault = used is not reading
        if self.mode is SAFE:
            return self.safe_torques()
        if check.too_many:
            return self._enter(SafeReason.SENSOR_FAULTS, check.last_time_s)
        if used is None:  # no good reading yet: nothing to control with
            return self.safe_torques()
        try:
            tau = self._cycle(used)
        except Exception as exc:  # a controller on a robot must not stop sending torques
            self.failure = f"{type(exc).__name__}: {exc}"
            return self._enter(SafeReason.FAILURE, used.time_s)
        verdict = finish_torques.unchecked(tau, self.torque_limit, self._estimate, self._cos_fall_tilt,
                                           self.limits.fall_com_height_m)
        if verdict == TORQUE_NOT_FINITE:
            self.failure = "non-finite torque"
            return self._enter(SafeReason.FAILURE, used.time_s)
        if verdict == FALL_IN_ESTIMATE:
            return self._enter(SafeReason.FALL, used.time_s)
        return tau

    def _enter(self, reason: SafeReason, t: float) -> np.ndarray:
        self.mode, self.reason, self.since_s = ControllerMode.SAFE, reason, float(t)
        return self.safe_torques()

    def safe_torques(self) -> np.ndarray:
        """Joint damping on the last good joint velocities (zero before any), within limits."""
        good_qd = self.check.last_good_joint_vel_rad_s
        tau = self._safe_tau
        if good_qd is None:
            tau[:] = 0.0
        else:
            damping_torques(tau, good_qd, self.limits.safe_damping_nms_rad, self.torque_limit)
        return tau.copy()


class SafetyStatus:
    """What a controller with a :class:`SafetyLayer` (its ``safety``) says of it."""

    safety: SafetyLayer

    @property
    def mode(self) -> ControllerMode:
        """NORMAL, or SAFE (joint damping only) until ``resume()`` or ``reset()``."""
        return self.safety.mode

    @property
    def safe_reason(self) -> SafeReason:
        """Why safe mode was entered (NONE in normal mode)."""
        return self.safety.reason

    @property
    def safe_since_s(self) -> float | None:
        """The time safe mode was entered [s], or None."""
        return self.safety.since_s

    @property
    def failure(self) -> str | None:
        """What failed, for SafeReason.FAILURE (the exception, or a non-finite torque)."""
        return self.safety.failure

    @property
    def reading_fault(self) -> bool:
        """Whether this cycle's reading was bad (ridden through on the last good one)."""
        return self.safety.reading_fault

    @property
    def sensor_check(self) -> SensorCheck:
        return self.safety.check

    @property
    def sensor_faults(self) -> int:
        """Bad readings so far."""
        return self.safety.check.faults

    @property
    def limits(self) -> SafetyLimits:
        return self.safety.limits

    @property
    def torque_limit(self) -> np.ndarray:
        """(n,) the motors' torque limits [N m], order names.JOINTS."""
        return self.safety.torque_limit
