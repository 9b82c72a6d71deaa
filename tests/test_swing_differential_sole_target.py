"""Both swing IKs solve for one sole target (controller/swing/swing_cycle.sole_target).

The claim: on a robot whose legs have both IKs (TaeMu), a swing leg that takes the
differential IK (differential_ik.differential_cycle, compiled or in numpy) aims its sole, cycle
by cycle, where the closed-form one (swing_cycle.swing_cycle) aims it, given the same calls and
the same estimated state: the dynamic gait's predicted anchor, a retarget's shift and a reach
down's lowered foothold included. Checked by walking TaeMu with the closed-form leg and a
differential twin that receives every call the controller makes to the swing leg: positions
to 1e-9 m, angles to 1e-9 rad. The shipped differential leg does not predict its anchor
(swing_leg.DIFFERENTIAL_PREDICTS_ANCHOR, docs/design.md, "Swing IK for any leg"): the dynamic
gait's case is checked with the prediction switched on.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.controller.swing import swing_leg
from compliant_walk.controller.swing.differential_ik import DifferentialLegIK
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

TOL_M, TOL_RAD = 1e-9, 1e-9
MIRRORED = ("start", "retarget", "land_by", "keep_clear", "land", "reach_down")  # what moves a swing's target


def called_on_both(real_method, twin_method):
    """``real_method``, calling ``twin_method`` with the same arguments first."""
    def both(*args, **kwargs):
        twin_method(*args, **kwargs)
        return real_method(*args, **kwargs)
    return both


def walk_with_a_differential_twin(name: str, steps: int, predict_anchor: bool, compiled: bool,
                                  monkeypatch: pytest.MonkeyPatch) -> tuple[list[float], list[float], list[float]]:
    """Walk ``name`` for ``steps``; per swing cycle, how far the twin's sole target is from the
    closed-form leg's [m, rad], and how far the foothold is lowered (reach_down) [m]."""
    scenario = load_scenario(name)
    scenario = dataclasses.replace(scenario, gait=dataclasses.replace(scenario.gait, steps=steps))
    gaps_m, gaps_rad, lowered_m = [], [], []

    def add_twin(controller) -> None:
        real = controller.swing
        with monkeypatch.context() as patch:  # the twin's legs take the differential IK, predicting as the real ones
            patch.setattr(swing_leg, "leg_ik", lambda model, side, robot: DifferentialLegIK(model, side, robot))
            patch.setattr(swing_leg, "DIFFERENTIAL_PREDICTS_ANCHOR", True)
            twin = swing_leg.SwingLeg(controller.model, real.config, real.lift_height_m, real.period_s,
                                      controller.estimator.dof_adr, controller.names, predict_anchor=predict_anchor)
        assert not any(isinstance(ik, swing_leg.LegIK) for ik in twin.ik)
        assert all(isinstance(ik, swing_leg.LegIK) for ik in real.ik)
        for ik in twin.ik:
            ik.compiled = ik.compiled and compiled
        for method in MIRRORED:
            setattr(real, method, called_on_both(getattr(real, method), getattr(twin, method)))
        real_add = real.add_torque

        def add_torque(tau, t, state, reading):
            swinging = real.swinging
            twin.add_torque(np.zeros_like(tau), t, state, reading)
            real_add(tau, t, state, reading)
            if swinging:
                (pos, rpy), (twin_pos, twin_rpy) = real.sole_target, twin.sole_target
                gaps_m.append(float(np.abs(twin_pos - pos).max()))
                gaps_rad.append(float(np.abs(twin_rpy - rpy).max()))
                lowered_m.append(real.lowered_m)
        real.add_torque = add_torque

    result = simulate(scenario, on_controller=add_twin)
    assert result.steps_completed >= 2, f"walked {result.steps_completed} steps"
    return gaps_m, gaps_rad, lowered_m


@pytest.mark.parametrize("compiled", [True, False])
def test_in_the_dynamic_gait_the_differential_ik_aims_where_the_closed_form_aims(compiled, monkeypatch):
    """TaeMu's dynamic walk, 3 steps: the anchor predicted with the stance sole's velocity."""
    gaps_m, gaps_rad, _ = walk_with_a_differential_twin("dynamic", 3, True, compiled, monkeypatch)
    assert len(gaps_m) > 300
    assert max(gaps_m) <= TOL_M and max(gaps_rad) <= TOL_RAD, (max(gaps_m), max(gaps_rad))


def test_reaching_down_the_differential_ik_aims_at_the_lowered_foothold(monkeypatch):
    """TaeMu's blind walk down stairs, 3 steps: the second swing reaches down 10 cm for its tread."""
    gaps_m, gaps_rad, lowered_m = walk_with_a_differential_twin("stairs-down", 3, False, True, monkeypatch)
    assert max(lowered_m) > 0.05, "no swing reached down: the case is not exercised"
    assert max(gaps_m) <= TOL_M and max(gaps_rad) <= TOL_RAD, (max(gaps_m), max(gaps_rad))
