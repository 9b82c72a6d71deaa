"""A known external force told to the dynamic gait (controller.known_external_force, [[push]] known):
the DCM law asks the ground for that much less, and a push told survives where the same push untold falls."""

import dataclasses

import numpy as np
import pytest

from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.interface.enums import DOUBLE
from compliant_walk.errors import ConfigError
from compliant_walk.experiments.push_limit import PushDirection, PushPhase, base_scenario, push_time_s, survives
from compliant_walk.robot import load_robot_model
from compliant_walk.scenarios import PushSpec, load_scenario
from compliant_walk.sim.closed_loop import simulate
from law_rerun import cop_is_free, rerun_law

FORCE_TOL_N = 1e-9  # the law's arithmetic, compared with itself
KNOWN_N = np.array([40.0, -25.0, 30.0])  # a force small enough to leave the CoP inside the sole


def test_the_dcm_law_takes_a_known_force_from_the_ground_force_it_asks_for():
    """Mid-swing in `dynamic`, the law's cycle repeated on copies of its record with a known force and
    without: f_P differs by exactly that force (all three axes) where neither CoP is clipped; the
    walk itself, told nothing, holds no known force."""
    checked = []

    def hook(controller):
        def observe(reading, tau):
            if checked or controller.sequencer.phase.kind == DOUBLE or reading.time_s < 1.5:
                return
            (f_known, cop_known, _), (f_none, cop_none, _) = rerun_law(controller, "known_force", (KNOWN_N, np.zeros(3)))
            if not (cop_is_free(controller, cop_known) and cop_is_free(controller, cop_none)):
                return  # another cycle
            assert f_known == pytest.approx(f_none - KNOWN_N, abs=FORCE_TOL_N)
            assert np.array_equal(controller.dcm.regulator.law[0].known_force, np.zeros(3))
            checked.append(reading.time_s)
        controller.add_observer(observe)

    simulate(load_scenario("dynamic").with_steps(2), on_controller=hook)
    assert checked


def test_telling_a_gait_without_a_dcm_law_or_a_bad_force_is_a_config_error():
    static = load_scenario("level")
    controller = CompliantWalkController(static.gait, static.controller, model=load_robot_model(), warm_up=False)
    with pytest.raises(ConfigError, match="gait.mode.*dynamic"):
        controller.known_external_force((10.0, 0.0, 0.0))
    dynamic = load_scenario("dynamic")
    controller = CompliantWalkController(dynamic.gait, dynamic.controller, model=load_robot_model(), warm_up=False)
    with pytest.raises(ConfigError, match="3 finite numbers"):
        controller.known_external_force((np.nan, 0.0, 0.0))
    with pytest.raises(ConfigError, match="3 finite numbers"):
        controller.known_external_force((1.0, 2.0))
    with pytest.raises(ConfigError, match="push.known.*static"):
        dataclasses.replace(static, pushes=(PushSpec(start=1.0, force=(50.0, 0.0, 0.0), known=True),))


def test_a_forward_push_in_double_support_told_to_the_controller_is_survived_where_untold_it_falls():
    """`push-limit dynamic --phase double --direction forward`: 27 N s (0.5 of the 53.4 N s bound) falls
    when the controller must find the push in its DCM error, and is survived when it is told the force
    (the upper bound of a push observer; docs/design.md, "Told the push")."""
    scenario = base_scenario("dynamic", PushPhase.DOUBLE)
    at = push_time_s(simulate(scenario).log, PushPhase.DOUBLE)
    assert not survives(scenario, at, PushDirection.FORWARD, 27.0, 0.1)
    assert survives(scenario, at, PushDirection.FORWARD, 27.0, 0.1, known=True)


def test_a_steady_forward_pull_told_to_the_controller_is_walked_through_where_untold_it_falls():
    """A 40 N pull forward on the trunk from 0.5 s to 5.5 s (6.5 % of the weight; a tether a user's
    loop measures): told, the walk's 10 steps are walked; untold, they are not: the walk stops on both
    feet after its first step (a rest of controller/dcm/double_support_rest.py; before the backward
    and side rests it fell within the pull)."""
    base = load_scenario("dynamic").with_steps(10)
    results = {known: simulate(dataclasses.replace(base, pushes=(PushSpec(start=0.5, duration=5.0,
                                                                          force=(40.0, 0.0, 0.0), known=known),)))
               for known in (False, True)}
    assert results[False].steps_completed < 10 and (not results[False].fell or results[False].fall_time < 5.5)
    assert not results[True].fell and results[True].error is None and results[True].steps_completed == 10
