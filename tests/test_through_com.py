"""The horizontal ground force through the CoM (docs/design.md, "Horizontal force through the CoM").

With ``through_com`` the horizontal part of f_P is that of a force through the CoM at the
CoP the vertical forces realise. Checked: inside the support it is f_P itself (to 1e-3 of
f_xP, the QP's regularisation), outside the total force's moment about the CoM is zero
(1e-9 N m) where without it it is tens of N m, and in closed loop a standing forward push
that topples the robot without it is survived with it.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.controller.forces.force_distribution import DistributionWeights, distribute_forces
from compliant_walk.experiments.push_limit import PushDirection, PushPhase, base_scenario, survives
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

COM_HEIGHT_M = 0.76
THROUGH = DistributionWeights(through_com=True)


def corners() -> np.ndarray:
    out = []
    for y_centre in (0.15, -0.15):
        for dx, dy in ((1, 1), (1, -1), (-1, -1), (-1, 1)):
            out.append((0.125 * dx, y_centre + 0.075 * dy, -COM_HEIGHT_M))
    return np.array(out)


def moment_about_com(sol) -> np.ndarray:
    """(3,) sum of r_j x f_j over the corners [N m], r from the CoM (computed here)."""
    return np.cross(sol.corners_from_com, sol.forces).sum(axis=0)


def solve(f_p, cop_xy, weights=THROUGH):
    lower, upper = np.full(8, 10.0), np.full(8, 1e7)
    return distribute_forces(corners(), np.array(f_p), np.array([*cop_xy, -COM_HEIGHT_M]), lower, upper, weights)


@pytest.mark.parametrize("f_p", [(20.0, -15.0, 610.0), (-60.0, 40.0, 800.0)])
def test_a_feasible_cop_keeps_f_p(f_p):
    cop = -COM_HEIGHT_M * np.array(f_p[:2]) / f_p[2]
    sol = solve(f_p, cop)
    np.testing.assert_allclose(sol.forces.sum(axis=0), f_p, atol=1e-3 * abs(f_p[0]))
    np.testing.assert_allclose(moment_about_com(sol), 0.0, atol=0.05)


@pytest.mark.parametrize("f_p", [(-300.0, 0.0, 600.0), (0.0, 450.0, 600.0), (-250.0, -300.0, 700.0)])
def test_a_cop_outside_the_support_gets_the_force_through_the_com(f_p):
    cop = -COM_HEIGHT_M * np.array(f_p[:2]) / f_p[2]  # 0.38-0.57 m out: beyond the toes or the outer edges
    sol = solve(f_p, cop)
    assert np.abs(moment_about_com(sol)).max() < 1e-9
    total = sol.forces.sum(axis=0)
    assert total[2] == pytest.approx(f_p[2], abs=1e-6)
    assert np.all(np.abs(total[:2]) <= np.abs(f_p[:2]) + 1e-9)  # never more than asked, never reversed
    assert np.all(total[:2] * np.array(f_p[:2]) >= 0.0)
    np.testing.assert_allclose(sol.desired_total, total, atol=1e-9)  # what was distributed is reported
    old = solve(f_p, cop, DistributionWeights(through_com=False))
    assert np.abs(moment_about_com(old)).max() > 20.0  # the guard: without it the force misses the CoM


def _standing(through_com: bool):
    scenario = base_scenario("level", PushPhase.STANDING)
    return dataclasses.replace(scenario, controller=scenario.controller.with_flat(force_through_com=through_com))


def test_a_standing_forward_push_is_survived_only_with_the_force_through_the_com():
    """17 N s forward (0.61 of the 28 N s bound): without the force through the CoM it falls."""
    assert survives(_standing(True), 1.0, PushDirection.FORWARD, 17.0, 0.1)
    assert not survives(_standing(False), 1.0, PushDirection.FORWARD, 17.0, 0.1)


def _off_nominal(name: str, steps: int, plant: dict, gait: dict, through_com: bool):
    base = load_scenario(name).with_steps(steps)
    return dataclasses.replace(base, plant=dataclasses.replace(base.plant, **plant),
                               gait=dataclasses.replace(base.gait, **gait),
                               controller=base.controller.with_flat(force_through_com=through_com))


# off-nominal cases that walk only with the force through the CoM: (scenario, steps, plant, gait)
OFF_NOMINAL = {
    "rocker-across-com-3cm-forward": ("rocker-across", 6, {"com_offset": (0.03, 0.0, 0.0)}, {}),
    "level-mass-0.8-step-back-0.2": ("level", 4, {"mass_scale": 0.8}, {"step_length_m": -0.2}),
}


@pytest.mark.parametrize("case", list(OFF_NOMINAL))
def test_off_nominal_cases_walk_with_the_force_through_the_com_and_fell_without(case):
    """Without the force through the CoM (and the later aids that also help these cases) each falls,
    at step 5 (rocker-across) or step 3 (level)."""
    name, steps, plant, gait = OFF_NOMINAL[case]
    result = simulate(_off_nominal(name, steps, plant, gait, True))
    assert result.error is None and not result.fell, f"fell at {result.fall_time} s"
    assert result.steps_completed == steps
    old = _off_nominal(name, steps, plant, gait, False)
    # without the other aids: the corner floor held and no CoM goal shift (both also help this case)
    old = dataclasses.replace(old, controller=old.controller.with_flat(floor_relief_least=1.0,
                                                                  stance_goal_shift_limit_m=0.0))
    if gait.get("step_length_m", 0.0) < 0:  # and the stance CoM target in front while walking backward
        old = dataclasses.replace(old, controller=old.controller.with_flat(stance_com_forward_m=-0.04))
    assert simulate(old).fell, "the guard: without the force through the CoM this case fell"
