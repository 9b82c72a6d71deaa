"""The joints' Coulomb friction fed forward at the value the controller is told
(controller/torques/joint_friction.py, ``[controller] actuator_friction_nm``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from compliant_walk.controller.torques.joint_friction import FrictionFeedForward
from compliant_walk.experiments.robustness.sets import HARDWARE
from compliant_walk.scenarios import scenario_from_dict
from compliant_walk.sim.closed_loop import simulate
from suite_draws import hardware_draw


def test_the_feed_forward_pushes_each_joint_along_its_motion_by_the_told_friction():
    """1.5 N m, 0.1 rad/s: at rest nothing, at 0.1 rad/s 1.5 tanh(1), at +-2 rad/s +-1.5 N m (to 1e-6)."""
    friction = FrictionFeedForward(friction_nm=1.5, velocity_rad_s=0.1)
    tau = np.array([10.0, -5.0, 0.0, 0.0])
    friction.add(tau, np.array([0.0, 0.1, 2.0, -2.0]))
    np.testing.assert_allclose(tau, [10.0, -5.0 + 1.5 * math.tanh(1.0), 1.5, -1.5], atol=1e-6)


def test_no_friction_told_adds_no_block():
    from compliant_walk.controller.params.config import ControllerConfig

    assert ControllerConfig().actuator.friction_nm == 0.0
    with pytest.raises(ValueError, match="friction_nm"):
        FrictionFeedForward(friction_nm=0.0, velocity_rad_s=0.1)


def test_the_hardware_set_tells_the_middle_of_its_joint_friction_range():
    assert dict(HARDWARE.told)["controller.actuator_friction_nm"] == pytest.approx(1.5, abs=1e-12)


def test_a_hardware_draw_with_2_9_n_m_of_joint_friction_walks_when_told_the_nominal_1_5(tmp_path):
    """Seed 1's draw 15 (friction 0.55, joint friction 2.9 N m, a 21 Hz servo): told no friction it
    does not walk its 20 steps (it stops on both feet after 17, by the backward rest; it fell before
    it); told the set's 1.5 N m it walks 20."""
    data = hardware_draw(tmp_path, seed=1, index=15)
    assert data["plant"]["joint_friction"] == pytest.approx(2.8934, abs=1e-4)
    outcomes = {}
    for told in (0.0, 1.5):
        data["controller"]["actuator_friction_nm"] = told
        result = simulate(scenario_from_dict(data))
        assert result.error is None, result.error
        outcomes[told] = (result.fell, result.steps_completed)
    assert outcomes[0.0][1] < 20, outcomes
    assert outcomes[1.5] == (False, 20), outcomes
