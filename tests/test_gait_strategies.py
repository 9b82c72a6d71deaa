"""The gaits behind one interface, the sequencer held back in one call with a reason, and the
controller's hooks for a caller (an observer, the force distribution)."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

from compliant_walk.controller.blocks import strategy_of
from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.dcm.dynamic_gait import DynamicGait
from compliant_walk.controller.forces.force_distribution import distribute_forces
from compliant_walk.controller.interface.gait import Gait, Hold, HoldReason
from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.planning.gait_sequencer import GaitSequencer
from compliant_walk.controller.static_gait.quasi_dynamic import QuasiDynamicGait
from compliant_walk.controller.static_gait.static_gait import StaticGait
from compliant_walk.controller.warm_up import standing_reading
from compliant_walk.scenarios import load_scenario

CONTROLLER = Path(__file__).parents[1] / "src" / "compliant_walk" / "controller"
QUASI = GaitParams(mode="quasi-dynamic", steps=2, step_width_m=0.25, double_support_s=1.5, single_support_s=1.2)
DYNAMIC = dataclasses.replace(load_scenario("dynamic").gait, steps=2)


@pytest.mark.parametrize(("gait", "strategy"), [
    (GaitParams(steps=2), StaticGait), (QUASI, QuasiDynamicGait),
    (DYNAMIC, DynamicGait),
    (GaitParams(mode="dynamic", steps=0), StaticGait),  # a plan of no steps stands
])
def test_each_mode_runs_its_own_gait_strategy_behind_the_one_interface(gait, strategy):
    assert strategy_of(gait) is strategy
    controller = CompliantWalkController(gait, warm_up=False)
    assert type(controller.strategy) is strategy and isinstance(controller.strategy, Gait)
    assert (controller.dcm is not None) == (strategy is DynamicGait)


def test_a_hold_runs_the_phase_clock_back_no_further_than_its_earliest_time_and_is_summed_by_reason():
    sequencer = GaitSequencer(GaitParams(steps=1))
    sequencer.update(0.0)
    sequencer.hold_back(Hold(HoldReason.LIFT_OFF, 0.004, 1.0, 0.0))
    assert sequencer.elapsed_s(1.0) == pytest.approx(0.996, abs=1e-12)
    sequencer.hold_back(Hold(HoldReason.LIFT_OFF, 0.5, 1.0, 0.9))  # no further back than 0.9 s into the phase
    assert sequencer.elapsed_s(1.0) == pytest.approx(0.9, abs=1e-12)
    assert sequencer.held_s[HoldReason.LIFT_OFF] == pytest.approx(0.1, abs=1e-12)
    assert sequencer.held_s[HoldReason.LATE_TOUCHDOWN] == sequencer.held_s[HoldReason.EARLY_TOUCHDOWN] == 0.0


def test_only_the_controller_holds_the_sequencer_back_and_only_in_one_place():
    calls = {path.relative_to(CONTROLLER).as_posix(): len(re.findall(r"\.hold_back\(", path.read_text()))
             for path in CONTROLLER.rglob("*.py")}
    assert {k: v for k, v in calls.items() if v} == {"controller.py": 1}
    assert not any(re.search(r"swing\.weight_n\s*=", path.read_text()) for path in CONTROLLER.rglob("*.py"))


def test_the_observer_sees_every_reading_and_its_torques_and_the_distribution_can_be_replaced():
    controller = CompliantWalkController(GaitParams(steps=1), warm_up=False)
    seen, solved = [], []
    controller.add_observer(lambda reading, tau: seen.append((reading.time_s, tau.copy())))

    def recorded(*args):
        solved.append(args[1][2])  # f_zP [N]
        return distribute_forces(*args)
    controller.use_force_distribution(recorded)
    reading = standing_reading(controller.model)
    taus = [controller.step(dataclasses.replace(reading, time_s=0.002 * k)) for k in range(5)]
    assert [t for t, _ in seen] == pytest.approx([0.002 * k for k in range(5)], abs=1e-15)
    assert all(np.array_equal(a, b) for (_, a), b in zip(seen, taus, strict=True))
    assert len(solved) == 5 and all(f > 0.0 for f in solved)
    controller.use_force_distribution(None)
    controller.step(dataclasses.replace(reading, time_s=0.012))
    assert len(solved) == 5 and len(seen) == 6


def test_the_dynamic_gait_hands_an_early_touchdowns_hold_over_once():
    # the first double support's rest off: it reads the sole corners, which this stand-in state lacks
    config = ControllerConfig().with_flat(recovery_first_rest=False)
    strategy = CompliantWalkController(DYNAMIC, config, warm_up=False).strategy
    hold = Hold(HoldReason.EARLY_TOUCHDOWN, 0.002, 1.0, 0.0)
    strategy.dcm._pending = hold
    state = type("State", (), {"sole_centres": np.zeros((2, 3))})()
    assert strategy.hold(1.002, state, touchdown=False) is hold
    assert strategy.hold(1.004, state, touchdown=False) is None
