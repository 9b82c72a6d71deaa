"""The swing leg's joint PD softens before touchdown (controller/swing/joint_servo.py).

The claim: through the swing the PD gains are constant, except after ``soften_from``
(0.75) of it, where the hip and knee gains fall linearly to ``soften_leg_scale`` (0.3) and
the ankle gains to ``soften_ankle_scale`` (0.1) at touchdown (swing phase 1); the PD is
ramped in linearly over ``swing_pd_ramp_s`` (0.1 s) after lift-off. Checked on the servo
built as the swing leg builds it, from the shipped ControllerConfig, with a fixed joint
error: torques to 1e-9 N m.
"""

from __future__ import annotations

import numpy as np
import pytest

from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.swing.joint_servo import SwingServo

CONFIG = ControllerConfig()
TOL_NM = 1e-9
Q_DES = np.array([0.02, -0.40, 0.80, -0.35, 0.01])   # rad
Q = Q_DES - np.array([0.05, -0.04, 0.03, 0.06, -0.02])   # rad: a 2-6 cm error at the sole
QD_DES = np.array([0.1, 0.8, -1.2, 0.5, 0.0])          # rad/s
QD = np.array([0.0, 0.5, -1.0, 0.2, 0.1])              # rad/s
HIP_KNEE, ANKLE = slice(0, 3), slice(3, 5)
AFTER_RAMP_IN_S = 0.5


def servo() -> SwingServo:
    swing = CONFIG.swing
    return SwingServo(kp=np.array(swing.kp), kd=np.array(swing.kd), soften_from=swing.soften_from,
                      leg_scale=swing.soften_leg_scale, ankle_scale=swing.soften_ankle_scale, ramp_in_s=swing.pd_ramp_s)


def full_pd() -> np.ndarray:
    return np.array(CONFIG.swing.kp) * (Q_DES - Q) + np.array(CONFIG.swing.kd) * (QD_DES - QD)


def torque(phase: float, since_lift_off_s: float = AFTER_RAMP_IN_S) -> np.ndarray:
    return servo().torque(Q_DES, QD_DES, Q, QD, phase, since_lift_off_s)


def test_the_shipped_softening_is_the_documented_one():
    assert (CONFIG.swing.soften_from, CONFIG.swing.soften_leg_scale, CONFIG.swing.soften_ankle_scale) == (0.75, 0.3, 0.1)
    assert np.all(np.abs(full_pd()) > 1.0), "every joint's PD must be large enough to see its scale"


@pytest.mark.parametrize("phase", [0.3, 0.5, 0.6, 0.75])
def test_before_soften_from_the_swing_pd_has_its_full_gains(phase):
    np.testing.assert_allclose(torque(phase), full_pd(), rtol=0, atol=TOL_NM)


def test_at_touchdown_hip_and_knee_gains_are_soften_leg_scale_and_ankle_gains_soften_ankle_scale():
    pd = full_pd()
    np.testing.assert_allclose(torque(1.0)[HIP_KNEE], CONFIG.swing.soften_leg_scale * pd[HIP_KNEE], rtol=0, atol=TOL_NM)
    np.testing.assert_allclose(torque(1.0)[ANKLE], CONFIG.swing.soften_ankle_scale * pd[ANKLE], rtol=0, atol=TOL_NM)


@pytest.mark.parametrize("phase", [0.8, 0.85, 0.875, 0.9, 0.95])
def test_between_soften_from_and_touchdown_the_gains_fall_linearly(phase):
    w = (phase - CONFIG.swing.soften_from) / (1.0 - CONFIG.swing.soften_from)
    leg, ankle = CONFIG.swing.soften_leg_scale, CONFIG.swing.soften_ankle_scale
    scale = np.array([1.0 + w * (leg - 1.0)] * 3 + [1.0 + w * (ankle - 1.0)] * 2)
    np.testing.assert_allclose(torque(phase), scale * full_pd(), rtol=0, atol=TOL_NM)


@pytest.mark.parametrize("since_s", [0.0, 0.025, 0.05, 0.1, 0.2])
def test_after_lift_off_the_pd_ramps_in_linearly_over_swing_pd_ramp_s(since_s):
    ramp = min(1.0, since_s / CONFIG.swing.pd_ramp_s)
    np.testing.assert_allclose(torque(0.1, since_s), ramp * full_pd(), rtol=0, atol=TOL_NM)


def test_a_decoupled_servo_sends_each_joints_softened_pd_and_error_damping_through_its_map():
    """Decoupled (params/loop_design.py, 7.): ``C (s PD + D_e (qd_des - qd)) + relief qd`` with each joint's
    own softening ``s`` (half way through it here) and its error damping ``D_e``, to 1e-9 N m."""
    base = servo()
    coupling = np.eye(5) + 0.1 * np.arange(25.0).reshape(5, 5) / 25.0
    error_damping, relief = np.array([1.0, 2.0, 3.0, 0.5, 0.25]), np.array([4.0, 5.0, 6.0, 1.0, 0.5])
    decoupled = SwingServo(kp=base.kp, kd=base.kd, soften_from=base.soften_from, leg_scale=base.leg_scale,
                           ankle_scale=base.ankle_scale, ramp_in_s=base.ramp_in_s, relief=relief,
                           coupling=coupling, error_damping=error_damping)
    phase = 0.5 * (1.0 + CONFIG.swing.soften_from)
    scale = np.where(np.arange(5) < 3, 0.5 * (1.0 + CONFIG.swing.soften_leg_scale),
                     0.5 * (1.0 + CONFIG.swing.soften_ankle_scale))
    expected = coupling @ (scale * full_pd() + error_damping * (QD_DES - QD)) + relief * QD
    np.testing.assert_allclose(decoupled.torque(Q_DES, QD_DES, Q, QD, phase, AFTER_RAMP_IN_S), expected,
                               rtol=0, atol=TOL_NM)


def test_a_coupling_map_without_its_error_damping_is_refused():
    with pytest.raises(ValueError, match="coupling and error_damping come together"):
        SwingServo(kp=np.ones(5), kd=np.ones(5), coupling=np.eye(5))
