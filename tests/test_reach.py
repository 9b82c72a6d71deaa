"""The walking height follows the swing leg's reach (controller/planning/reach.py).

The leg's lengths come from the model (0.36 m thigh and shank, hips 0.10 m off the
trunk's centre, the ankle 0.09 m above the sole and 0.025 m behind its centre). The
paper's gaits keep the walking height 0.76 m (their touchdown knee, 30 and 28 degrees, is
measured in the closed loop too: 30 and 31); a wider or longer step lowers it so that the
knee is bent at least ``touchdown_knee_min_deg`` at touchdown; a backward step does not.
"""

from __future__ import annotations

import math

import pytest

from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.planning.reach import LegGeometry, walking_config
from compliant_walk.robot import load_robot_model

LEGS = LegGeometry.from_model(load_robot_model())
CONFIG = ControllerConfig()
QD = {"mode": "quasi-dynamic", "step_width_m": 0.25, "double_support_s": 1.5, "single_support_s": 1.2}


def test_the_legs_lengths_come_from_the_model():
    assert LEGS.thigh_m == pytest.approx(0.36) and LEGS.shank_m == pytest.approx(0.36)
    assert LEGS.hip_half_width_m == pytest.approx(0.10) and LEGS.ankle_height_m == pytest.approx(0.09)
    assert LEGS.sole_ahead_m == pytest.approx(0.025)
    assert 0.0 < LEGS.com_above_hip_m < 0.03  # the standing pose: CoM 0.76 m, hips 0.748 m


def _knee_deg(gait: GaitParams, config: ControllerConfig) -> float:
    forward, inward = ((0.0, config.com_plan.quasi_dynamic_inward_m) if gait.mode == "quasi-dynamic"
                       else (config.com_plan.stance_forward_m, config.com_plan.stance_inward_m))
    dx, dy = LEGS.touchdown_offsets(gait.step_length_m, gait.step_width_m, forward, inward)
    return math.degrees(LEGS.touchdown_knee_rad(config.com_plan.height_m, dx, dy))


@pytest.mark.parametrize("values", [{}, QD])
def test_the_papers_gaits_walk_at_the_configured_height(values):
    gait = GaitParams(**values)
    assert walking_config(CONFIG, gait, LEGS) is CONFIG
    assert _knee_deg(gait, CONFIG) >= CONFIG.com_plan.touchdown_knee_min_deg


@pytest.mark.parametrize("values", [{"step_width_m": 0.45}, {"step_length_m": 0.35},
                                    {**QD, "step_width_m": 0.375}, {**QD, "step_length_m": 0.3}])
def test_a_wide_or_long_step_walks_lower_with_the_knee_bent_at_touchdown(values):
    gait = GaitParams(**values)
    assert _knee_deg(gait, CONFIG) < CONFIG.com_plan.touchdown_knee_min_deg  # out of reach at 0.76 m
    lowered = walking_config(CONFIG, gait, LEGS)
    assert 0.65 < lowered.com_plan.height_m < CONFIG.com_plan.height_m
    assert _knee_deg(gait, lowered) == pytest.approx(CONFIG.com_plan.touchdown_knee_min_deg, abs=1e-6)


def test_a_backward_step_and_standing_keep_the_height():
    assert walking_config(CONFIG, GaitParams(step_length_m=-0.2), LEGS).com_plan.height_m == CONFIG.com_plan.height_m
    assert walking_config(CONFIG, GaitParams(steps=0, step_width_m=0.45), LEGS) is CONFIG
