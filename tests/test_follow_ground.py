"""``[controller] swing_follow_ground``: a swing whose stance foot stood higher (lower) than its
own sole at lift-off aims half that rise above (below) the plan's flat foothold."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.controller.estimation.estimation import KinematicEstimator
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.swing.swing_leg import CLIMB_CLEARANCE_M, SwingLeg
from compliant_walk.robot import load_robot_model
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate
from found_before import AS_FOUND

PLANNED = np.array([0.3, -0.25, 0.0])  # a foothold from the stance sole [m]


def swing_leg(follow: bool) -> SwingLeg:
    model = load_robot_model()
    config = ControllerConfig.from_flat({"swing_follow_ground": follow})
    return SwingLeg(model, config, 0.06, 0.002, KinematicEstimator(model).dof_adr, predict_anchor=True)


def test_follow_ground_is_off_by_default_and_then_the_goal_is_the_plans() -> None:
    assert ControllerConfig().swing.follow_ground is False
    goal, climb = swing_leg(False).start_goal(np.array([-0.3, 0.0, -0.04]), PLANNED)
    assert np.array_equal(goal, PLANNED) and climb == CLIMB_CLEARANCE_M


@pytest.mark.parametrize(("start_z", "expected_z"), [(-0.04, 0.02), (0.06, -0.03), (-0.008, 0.0), (0.009, 0.0)])
def test_a_step_of_more_than_a_centimetre_is_half_expected_again_without_a_climb(start_z: float,
                                                                               expected_z: float) -> None:
    """The stance sole 4 cm above the swing sole: the goal 2 cm up (1e-12 m), no climb; 6 cm
    below: 3 cm down; within 1 cm (0.8, 0.9 cm): the plan's goal and the climb as it was."""
    goal, climb = swing_leg(True).start_goal(np.array([-0.3, 0.0, start_z]), PLANNED)
    assert goal[:2] == pytest.approx(PLANNED[:2], abs=0.0) and goal[2] == pytest.approx(expected_z, abs=1e-12)
    assert climb == (CLIMB_CLEARANCE_M if expected_z == 0.0 else 0.0)


def test_with_it_the_dynamic_gait_walks_up_the_5_degree_ramp_with_03_m_steps() -> None:
    """ramp-up-dynamic with 0.3 m steps, 8 steps: following the ground it walks all 8 without a
    fall; with the plan's flat goals it falls before its 8th step (with the settings it was found with,
    tests/found_before.py: with today's both walk these 8 steps)."""
    base = load_scenario("ramp-up-dynamic").with_steps(8)
    base = dataclasses.replace(base, gait=dataclasses.replace(base.gait, step_length_m=0.3))
    results = {}
    for follow in (False, True):
        ctrl = base.controller.with_flat(**AS_FOUND)
        scenario = dataclasses.replace(base, controller=dataclasses.replace(
            ctrl, swing=dataclasses.replace(ctrl.swing, follow_ground=follow)))
        results[follow] = simulate(scenario)
    assert not results[True].fell and results[True].error is None and results[True].steps_completed == 8
    assert results[False].fell
