"""Every accepted gait value walks, or is rejected (controller/gait_region.py).

Each boundary of the measured region: a value just inside walks (3 steps on level
ground), one just outside is a ConfigError naming the key and the valid region.
"""

from __future__ import annotations

import dataclasses

import pytest

from compliant_walk.controller.config import GaitParams
from compliant_walk.controller.gait_region import RANGES
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

FIELDS = {"step_length": "step_length_m", "step_width": "step_width_m", "lift_height": "lift_height_m",
          "double_support": "double_support_s", "single_support": "single_support_s"}
NOMINAL = {"static": {}, "quasi-dynamic": {"mode": "quasi-dynamic", "step_width_m": 0.25,
                                            "double_support_s": 1.5, "single_support_s": 1.2},
           "dynamic": {"mode": "dynamic", "step_length_m": 0.4, "step_width_m": 0.25, "lift_height_m": 0.06,
                       "double_support_s": 0.15, "single_support_s": 0.6}}
SCENARIO = {"static": "level", "quasi-dynamic": "level", "dynamic": "dynamic"}  # the dynamic gait's own gains
OUTSIDE_BY = 0.01  # m or s past a bound


def _gait(mode: str, **values) -> GaitParams:
    return GaitParams(steps=3, **{**NOMINAL[mode], **values})


BOUNDS = [(mode, key, end) for mode in RANGES for key in RANGES[mode] for end in (0, 1)]


@pytest.mark.parametrize(("mode", "key", "end"), BOUNDS)
def test_a_value_just_outside_a_bound_is_rejected_naming_the_key(mode, key, end):
    bound = RANGES[mode][key][end]
    outside = bound - OUTSIDE_BY if end == 0 else bound + OUTSIDE_BY
    with pytest.raises(ConfigError, match="valid") as info:
        _gait(mode, **{FIELDS[key]: outside})
    assert info.value.key == f"gait.{FIELDS[key]}"


@pytest.mark.parametrize(("mode", "key", "end"), BOUNDS)
def test_a_value_at_a_bound_walks(mode, key, end):
    gait = _gait(mode, **{FIELDS[key]: RANGES[mode][key][end]})
    scenario = load_scenario(SCENARIO[mode])
    result = simulate(dataclasses.replace(scenario, gait=gait))
    assert result.error is None and not result.fell and result.steps_completed == 3, (mode, key, end, result.fall_time)


@pytest.mark.parametrize(("values", "key", "words"), [
    ({"double_support_s": 1.0, "single_support_s": 0.75}, "gait.single_support_s", "below 2.0 s"),
    ({"double_support_s": 1.0, "step_length_m": 0.25}, "gait.step_length_m", "short step"),
    ({"double_support_s": 1.0, "step_length_m": -0.1}, "gait.step_length_m", "short step"),
    ({"double_support_s": 1.25, "single_support_s": 0.75, "step_width_m": 0.35}, "gait.step_width_m", "short step"),
    ({"step_length_m": -0.1, "lift_height_m": 0.25}, "gait.lift_height_m", "backward"),
])
def test_a_combination_outside_the_region_is_rejected(values, key, words):
    with pytest.raises(ConfigError, match=words) as info:
        _gait("static", **values)
    assert info.value.key == key and "valid region" in str(info.value)


@pytest.mark.parametrize("values", [
    {"double_support_s": 1.0, "single_support_s": 1.0},      # the shortest step, nominal length and width
    {"double_support_s": 1.25, "single_support_s": 0.75},
    {"step_length_m": -0.2, "lift_height_m": 0.2},           # backward, the highest lift it takes
    {"step_length_m": 0.35, "step_width_m": 0.35, "lift_height_m": 0.3},
])
def test_a_combination_at_the_region_edge_walks(values):
    gait = _gait("static", **values)
    result = simulate(dataclasses.replace(load_scenario("level"), gait=gait))
    assert result.error is None and not result.fell and result.steps_completed == 3, (values, result.fall_time)


def test_standing_takes_any_value_in_the_field_ranges():
    assert GaitParams(steps=0, mode="quasi-dynamic").step_width_m == 0.30
