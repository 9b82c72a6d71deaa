"""The safety layer before and after it is given the controller's cycle (SafetyLayer.wrap)."""

from __future__ import annotations

import numpy as np
import pytest

from compliant_walk.controller.estimation.estimation import KinematicState
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.safety.safe_mode import ControllerMode, SafeReason
from compliant_walk.controller.safety.safety_layer import SafetyLayer
from compliant_walk.controller.safety.sensor_check import SafetyLimits

N_JOINTS = 12


def _layer() -> SafetyLayer:
    joint_range = np.tile([-3.0, 3.0], (N_JOINTS, 1))
    return SafetyLayer(SafetyLimits(), joint_range, np.full(N_JOINTS, 100.0), 0.002)


def _reading(t: float = 0.0) -> SensorReading:
    q = np.zeros(N_JOINTS)
    return SensorReading(t, q, q.copy(), q.copy(), np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(3))


def test_a_layer_stepped_before_wrap_enters_safe_mode_saying_why_and_sends_zero_torques():
    layer = _layer()
    tau = layer.step(_reading())
    assert layer.mode == ControllerMode.SAFE and layer.reason == SafeReason.FAILURE
    assert "wrap" in layer.failure
    assert np.array_equal(tau, np.zeros(N_JOINTS))  # damping on zero joint velocities (exact)


def test_wrap_refuses_an_estimate_that_is_not_the_estimators_record():
    layer = _layer()
    with pytest.raises(ValueError, match="KinematicState.record"):
        layer.wrap(lambda reading: np.zeros(N_JOINTS), np.zeros(0))
    layer.wrap(lambda reading: np.zeros(N_JOINTS), KinematicState(18).record)
