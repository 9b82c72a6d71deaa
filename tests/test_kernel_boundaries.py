"""What crosses into the compiled kernels: the documented meaning of their packed inputs,
and the shapes their Python wrappers check (the kernels check no bounds).

Tolerance 1e-9 N.
"""

from __future__ import annotations

import numpy as np
import pytest

from compliant_walk.controller.interface.enums import Foot
from compliant_walk.controller.static_gait.com_regulator import ComRegulator
from compliant_walk.controller.static_gait.com_trajectory import ComSegment, new_com_reference
from compliant_walk.controller.static_gait.lift_off import capture_error
from compliant_walk.controller.swing.joint_servo import SwingServo
from compliant_walk.controller.swing.swing_trajectory import SwingTrajectory
from compliant_walk.controller.torques.joint_torques import torque_gains

TOL = 1e-9
MASS_KG, KD = 60.0, 12.0


def _force(feedforward: bool, field: str, value: float) -> np.ndarray:
    """f_P with the CoM on its target and at rest, one reference field (x) set to ``value``."""
    reg = ComRegulator(mass_kg=MASS_KG, gravity_m_s2=9.81, kp=(40.0, 40.0, 100.0), kd=(KD, KD, 20.0),
                       feedforward=feedforward)
    reference = new_com_reference()
    getattr(reference[0], field)[0] = value
    corners = np.zeros((8, 3))
    corners[:, 2] = -0.76
    f_p, cop = np.zeros(3), np.empty(3)
    reg.ground_force(reference, np.zeros(3), np.zeros(3), corners, np.zeros((8, 3)), np.ones(8), np.ones(8, bool),
                     f_p, cop)
    return f_p


def test_feedforward_gates_both_the_desired_acceleration_and_the_desired_velocity():
    """ControllerConfig.com_regulator.feedforward: 'use the desired CoM acceleration and velocity'."""
    assert _force(True, "acc", 0.5)[0] == pytest.approx(MASS_KG * 0.5, abs=TOL)
    assert _force(True, "vel", 0.2)[0] == pytest.approx(MASS_KG * KD * 0.2, abs=TOL)
    assert _force(False, "acc", 0.5)[0] == pytest.approx(0.0, abs=TOL), "acceleration not fed forward when off"
    assert _force(False, "vel", 0.2)[0] == pytest.approx(0.0, abs=TOL), "velocity not fed forward when off"


def test_the_gains_record_is_filled_by_name():
    gains = torque_gains(1.0, 2.0, 3.0, 4.0)
    g = gains[0]
    assert [g.base_kp, g.base_kd, g.yaw_kp, g.yaw_kd] == [1.0, 2.0, 3.0, 4.0]
    assert not gains.flags.writeable


def test_wrappers_reject_arrays_of_the_wrong_shape():
    reg = ComRegulator(mass_kg=MASS_KG, gravity_m_s2=9.81, kp=(1.0, 1.0, 1.0), kd=(1.0, 1.0, 1.0))
    with pytest.raises(ValueError, match="COM_REFERENCE"):
        reg.ground_force(np.zeros((4, 3)), np.zeros(3), np.zeros(3), np.zeros((8, 3)), np.zeros((8, 3)), np.ones(8),
                         np.ones(8, bool), np.zeros(3), np.empty(3))
    with pytest.raises(ValueError, match="shapes"):
        reg.ground_force(new_com_reference(), np.zeros(2), np.zeros(3), np.zeros((8, 3)), np.zeros((8, 3)), np.ones(8),
                         np.ones(8, bool), np.zeros(3), np.empty(3))
    with pytest.raises(ValueError, match="start_rel_anchor"):
        ComSegment(anchor=Foot.LEFT, t0_s=0.0, duration_s=1.0, start_rel_anchor=np.zeros(2), goal_rel_target=np.zeros(3),
                   target=Foot.RIGHT, target_rel_anchor_entry=np.zeros(3))
    segment = ComSegment(anchor=Foot.LEFT, t0_s=0.0, duration_s=1.0, start_rel_anchor=np.zeros(3),
                         goal_rel_target=np.zeros(3), target=Foot.RIGHT, target_rel_anchor_entry=np.zeros(3))
    with pytest.raises(ValueError, match="COM_REFERENCE"):
        segment.desired_into(0.5, np.zeros((2, 3)), np.empty((4, 3)))
    with pytest.raises(ValueError, match="start_roll_pitch"):
        SwingTrajectory(t0_s=0.0, duration_s=1.0, start=np.zeros(3), goal=np.zeros(3), lift_height_m=0.1,
                        horizontal_fraction=0.8, start_roll_pitch=np.zeros(3))
    with pytest.raises(ValueError, match="kp"):
        SwingServo(kp=np.ones(4), kd=np.ones(5))


def test_the_unchecked_entry_point_is_the_same_machine_code_and_still_rejects_a_wrong_dtype():
    """The cycle calls ``kernel.unchecked`` (controller/kernels/jit.py): the same result as the
    checked call, bit for bit; a float32 array is still refused (a TypeError, not garbage)."""
    rng = np.random.default_rng(0)
    rows, com, com_vel, corner_vel = rng.normal(size=(4, 3)), rng.normal(size=3), rng.normal(size=3), \
        rng.normal(size=(8, 3))
    reference = new_com_reference()
    r = reference[0]
    r.rel, r.vel, r.acc, r.pos = rows
    checked = capture_error(reference, com, com_vel, corner_vel, 1, 3.6)
    assert capture_error.unchecked(reference, com, com_vel, corner_vel, 1, 3.6) == checked
    with pytest.raises(TypeError):
        capture_error.unchecked(reference, com, com_vel, corner_vel.astype(np.float32), 1, 3.6)
