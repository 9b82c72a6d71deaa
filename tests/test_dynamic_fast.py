"""``dynamic-fast``: the dynamic gait's largest speed that walks (README, docs/design.md "Speed
and step limits of the dynamic gait"): 20 steps of 0.45 m per 0.6 + 0.1 s without a fall,
the true CoM's speed over the middle 10 steps measured 0.646 m/s (asserted within 0.02 m/s).
The issue's 0.8 m/s is not reached; what limits it is measured, not tested."""

from __future__ import annotations

import pytest

from compliant_walk.analysis.metrics import summarize
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

SPEED_M_S = 0.646
SPEED_TOL_M_S = 0.02


def test_dynamic_fast_walks_20_steps_at_about_0_65_m_s():
    scenario = load_scenario("dynamic-fast")
    gait = scenario.gait
    assert (gait.mode, gait.steps, gait.step_length_m) == ("dynamic", 20, 0.45)
    assert gait.single_support_s + gait.double_support_s == pytest.approx(0.7)
    result = simulate(scenario)
    assert result.error is None and not result.fell, result.fall_time
    assert result.steps_completed == gait.steps
    assert summarize(result)["mean_speed_m_s"] == pytest.approx(SPEED_M_S, abs=SPEED_TOL_M_S)
