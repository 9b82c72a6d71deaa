"""The DCM plan with a heel-to-toe roll (controller/dcm/dcm_plan.py ``rolling_waypoints``,
``controller.dcm.heel_to_toe``): each single support's VRP moves at constant speed from
``roll_m`` behind its stance sole centre to as far ahead. The plan is closed-form, so
xi_dot = omega (xi - vrp) and x_dot = omega (xi - x) hold to 1e-9; 1 ms samples across phase
boundaries differ by at most 1.5 mm (no jump); the walk ends at rest between the last feet."""

from __future__ import annotations

import math

import numpy as np
import pytest

from compliant_walk.controller.dcm import dcm_plan as dp
from compliant_walk.controller.dcm.toe_off import roll_m, sole_half_length_m
from compliant_walk.controller.estimation.estimation import KinematicEstimator
from compliant_walk.controller.interface.enums import SINGLE
from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.planning.gait_sequencer import make_plan
from compliant_walk.robot import load_robot_model

DT_S = 0.001
OMEGA = math.sqrt(9.81 / 0.64)
ROLL_M = 0.06


def _gait(steps: int = 6, step_length_m: float = 0.4) -> GaitParams:
    return GaitParams(mode="dynamic", steps=steps, step_length_m=step_length_m)


def _sampled(gait: GaitParams, roll: float):
    plan, phases = make_plan(gait)
    table = dp.build_plan(plan, phases, OMEGA, roll_m=roll)
    out = dp.new_dcm_reference()
    index, rows = [], {k: [] for k in ("xi", "xi_dot", "com", "com_vel", "vrp")}
    for j, phase in enumerate(phases):
        duration = phase.duration_s if math.isfinite(phase.duration_s) else 2.0
        for t in np.arange(0.0, duration - 1e-12, DT_S):
            dp.plan_reference(table, j, t, OMEGA, out)
            index.append(j)
            for key in rows:
                rows[key].append(getattr(out[0], key)[:2].copy())
    return plan, phases, table, np.array(index), {k: np.array(v) for k, v in rows.items()}


def test_a_rolling_plan_is_continuous_obeys_the_pendulum_and_ends_at_rest_between_the_last_feet():
    plan, _, _, _, ref = _sampled(_gait(), ROLL_M)
    xi, xi_dot, vrp, com, com_vel = ref["xi"], ref["xi_dot"], ref["vrp"], ref["com"], ref["com_vel"]
    assert np.abs(np.diff(xi, axis=0)).max() < 1.5e-3 and np.abs(np.diff(com, axis=0)).max() < 1.5e-3
    assert np.abs(xi_dot - OMEGA * (xi - vrp)).max() < 1e-9
    assert np.abs(com_vel - OMEGA * (xi - com)).max() < 1e-9
    end = 0.5 * (plan.positions[-1, :2] + plan.positions[-2, :2])
    assert np.linalg.norm(xi[-1] - end) < 1e-9 and np.linalg.norm(xi_dot[-1]) < 1e-9


def test_each_single_supports_vrp_rolls_from_behind_its_sole_centre_to_as_far_ahead():
    plan, phases, table, index, ref = _sampled(_gait(), ROLL_M)
    for j, phase in enumerate(phases):
        if phase.kind != SINGLE:
            continue
        centre = table[j].vrp + np.array([ROLL_M, 0.0])  # the stance sole centre
        vrp = ref["vrp"][index == j]
        assert vrp[0] == pytest.approx(centre - [ROLL_M, 0.0], abs=1e-9)
        assert vrp[-1] == pytest.approx(centre + [ROLL_M * (1.0 - 2.0 * DT_S / phase.duration_s), 0.0], abs=1e-9)
        stance_feet = plan.positions[plan.sides == phase.stance, :2]
        assert np.min(np.linalg.norm(stance_feet - centre, axis=1)) < 1e-9


def test_without_a_roll_the_vrp_stays_on_the_sole_centre_through_each_single_support():
    _, phases, table, index, ref = _sampled(_gait(steps=3), 0.0)
    for j, phase in enumerate(phases):
        if phase.kind == SINGLE:
            assert np.abs(ref["vrp"][index == j] - table[j].vrp).max() == 0.0
            assert not table[j].vrp_rate.any()


def test_a_step_in_place_does_not_roll():
    _, phases, table, _, _ = _sampled(_gait(steps=3, step_length_m=0.0), ROLL_M)
    assert all(not table[j].vrp_rate.any() for j, p in enumerate(phases) if p.kind == SINGLE)


def test_the_roll_is_a_share_of_the_robots_half_sole_length():
    model = load_robot_model()
    half = sole_half_length_m(model, KinematicEstimator(model).corner_ids)
    assert half == pytest.approx(0.125, abs=1e-12)  # the shipped TaeMu's 0.25 m sole (robot/taemu.xml)
    assert roll_m(0.5, half) == pytest.approx(0.0625, abs=1e-12)
    assert ControllerConfig().dcm.heel_to_toe == 0.0
    with pytest.raises(ValueError):
        roll_m(1.5, half)
