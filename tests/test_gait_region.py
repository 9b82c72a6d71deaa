"""Every accepted gait value walks, or is rejected (controller/params/gait_region.py).

Each bound of the measured region, and each combination rule: a value just outside is a
ConfigError naming the key and the valid region (and exits 2 from the command line, in
test_cli.py). A value just inside walks: the paper's values +-50 % of the most fragile
keys, and the edges of the combination rules (3 steps on level ground each; the whole
region was measured by the sweeps in docs/sweeps/, see docs/design.md, "Gait values that walk").
"""

from __future__ import annotations

import dataclasses

import pytest

from compliant_walk.controller.params.config import GaitParams
from compliant_walk.controller.params.gait_region import (
    BACKWARD_WIDTH_M,
    FAR_QD_MIN_LIFT_M,
    FAST_DYNAMIC_STEP,
    LONG_DYNAMIC_STEP_M,
    MAX_BACKWARD_LIFT_M,
    RANGES,
    SHORT_QD_LIFT_M,
    SHORT_QD_MIN_DOUBLE_SUPPORT_S,
    SHORT_STEP_LENGTH_M,
    SHORT_STEP_WIDTH_M,
    is_short_step,
)
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

FIELDS = {"step_length": "step_length_m", "step_width": "step_width_m", "lift_height": "lift_height_m",
          "double_support": "double_support_s", "single_support": "single_support_s"}
QD = "quasi-dynamic"
NOMINAL = {"static": {}, QD: {"mode": QD, "step_width_m": 0.25, "double_support_s": 1.5, "single_support_s": 1.2},
           "dynamic": {"mode": "dynamic", "step_length_m": 0.4, "step_width_m": 0.25, "lift_height_m": 0.06,
                       "double_support_s": 0.15, "single_support_s": 0.6}}
SCENARIO = {"static": "level", QD: "level", "dynamic": "dynamic"}  # the dynamic gait's own gains
PAPER = {"static": {"step_length": 0.2, "step_width": 0.3, "lift_height": 0.2, "double_support": 2.0,
                    "single_support": 1.5},
         QD: {"step_length": 0.2, "step_width": 0.25, "lift_height": 0.2, "double_support": 1.5, "single_support": 1.2}}
OUTSIDE_BY = 0.01  # m or s past a bound


def _gait(mode: str, steps: int = 3, **values) -> GaitParams:
    return GaitParams(steps=steps, **{**NOMINAL[mode], **values})


def _walks(gait: GaitParams) -> None:
    result = simulate(dataclasses.replace(load_scenario(SCENARIO[gait.mode]), gait=gait))
    assert result.error is None and not result.fell and result.steps_completed == gait.steps, (gait, result.fall_time)


BOUNDS = [(mode, key, end) for mode in RANGES for key in RANGES[mode] for end in (0, 1)]
LONG = ("dynamic", "step_length", 1)  # past it, a long step (LONG_DYNAMIC_STEP_M) is accepted when narrow enough
FAST = ("dynamic", "single_support", 0)  # past it, a fast step (FAST_DYNAMIC_STEP) is accepted when narrow enough


@pytest.mark.parametrize(("mode", "key", "end"), BOUNDS)
def test_a_value_just_outside_a_bound_is_rejected_naming_the_key(mode, key, end):
    bound = RANGES[mode][key][end]
    outside = bound - OUTSIDE_BY if end == 0 else bound + OUTSIDE_BY
    wide = {"step_width_m": LONG_DYNAMIC_STEP_M[1] + OUTSIDE_BY} if (mode, key, end) in (LONG, FAST) else {}
    with pytest.raises(ConfigError, match="valid") as info:
        _gait(mode, **{FIELDS[key]: outside}, **wide)
    assert info.value.key == f"gait.{FIELDS[key]}"


DYNAMIC_BOUNDS = [bound for bound in BOUNDS if bound[0] == "dynamic"]


@pytest.mark.parametrize(("mode", "key", "end"), DYNAMIC_BOUNDS)
def test_a_value_at_a_bound_of_the_dynamic_gait_walks(mode, key, end):
    _walks(_gait(mode, **{FIELDS[key]: RANGES[mode][key][end]}))


def test_a_long_dynamic_step_is_accepted_up_to_its_length_at_most_its_width_and_walks():
    longest, widest = LONG_DYNAMIC_STEP_M
    _walks(_gait("dynamic", step_length_m=longest, step_width_m=widest))
    # longer, a fast step (FAST_DYNAMIC_STEP, with its controller values: tests/test_dynamic_fast.py) up to its length
    for values in ({"step_length_m": FAST_DYNAMIC_STEP[0] + OUTSIDE_BY, "step_width_m": widest},
                   {"step_length_m": longest, "step_width_m": widest + OUTSIDE_BY}):
        with pytest.raises(ConfigError, match="valid") as info:
            _gait("dynamic", **values)
        assert info.value.key == "gait.step_length_m"


@pytest.mark.parametrize("mode", list(PAPER))
def test_the_region_holds_the_papers_values_plus_minus_50_percent_of_each_key_alone(mode):
    for key, paper in PAPER[mode].items():
        for factor in (0.5, 1.5):
            _gait(mode, **{FIELDS[key]: round(paper * factor, 6)})  # accepted: no ConfigError


@pytest.mark.parametrize(("mode", "values"), [
    ("static", {"step_width_m": 0.45}),      # at 0.76 m it touched down on a straight knee and fell
    ("static", {"step_width_m": 0.15}),
    ("static", {"double_support_s": 1.0}),
    (QD, {"step_width_m": 0.375}),           # walks because the quasi-dynamic lift-off waits for the CoM
    (QD, {"step_length_m": 0.3}),
    (QD, {"double_support_s": 0.75}),
    (QD, {"single_support_s": 0.6}),
])
def test_the_papers_values_plus_minus_50_percent_walk(mode, values):
    _walks(_gait(mode, **values))


# (mode, values, the key the error names, words in it)
OUTSIDE_RULES = [
    ("static", {"double_support_s": 1.0, "single_support_s": 0.99}, "gait.single_support_s", "at least 2.0 s"),
    (QD, {"double_support_s": 0.75, "single_support_s": 0.74}, "gait.single_support_s", "at least 1.5 s"),
    ("static", {"double_support_s": 1.0, "step_length_m": SHORT_STEP_LENGTH_M + 0.01}, "gait.step_length_m",
     "short step"),
    ("static", {"single_support_s": 0.75, "step_length_m": -0.05}, "gait.step_length_m", "short step"),
    ("static", {"double_support_s": 1.4, "step_width_m": SHORT_STEP_WIDTH_M["static"] + 0.01}, "gait.step_width_m",
     "short step"),
    (QD, {"single_support_s": 0.7, "step_length_m": SHORT_STEP_LENGTH_M + 0.01}, "gait.step_length_m",
     "short step"),
    (QD, {"single_support_s": 0.7, "step_width_m": SHORT_STEP_WIDTH_M[QD] + 0.01}, "gait.step_width_m", "short step"),
    (QD, {"single_support_s": 0.7, "double_support_s": SHORT_QD_MIN_DOUBLE_SUPPORT_S - 0.01},
     "gait.double_support_s", "double support"),
    (QD, {"single_support_s": 0.7, "lift_height_m": SHORT_QD_LIFT_M[0] - 0.01}, "gait.lift_height_m",
     "short step"),
    (QD, {"single_support_s": 0.7, "lift_height_m": SHORT_QD_LIFT_M[1] + 0.01}, "gait.lift_height_m",
     "short step"),
    (QD, {"step_length_m": 0.3, "step_width_m": 0.375, "lift_height_m": FAR_QD_MIN_LIFT_M - 0.01},
     "gait.lift_height_m", "lifts at least"),
    ("static", {"step_length_m": -0.1, "lift_height_m": MAX_BACKWARD_LIFT_M + 0.01}, "gait.lift_height_m",
     "backward"),
    (QD, {"step_length_m": -0.1, "step_width_m": BACKWARD_WIDTH_M[0] - 0.01}, "gait.step_width_m", "backward"),
    ("static", {"step_length_m": -0.1, "step_width_m": BACKWARD_WIDTH_M[1] + 0.01}, "gait.step_width_m", "backward"),
]


@pytest.mark.parametrize(("mode", "values", "key", "words"), OUTSIDE_RULES)
def test_a_combination_outside_the_region_is_rejected_naming_its_keys(mode, values, key, words):
    with pytest.raises(ConfigError, match=words) as info:
        _gait(mode, **values)
    message = str(info.value)
    assert info.value.key == key and "valid region" in message
    for field in values:  # every key of the combination is named
        assert f"gait.{field.removesuffix('_m').removesuffix('_s')}" in message, (field, message)


@pytest.mark.parametrize(("mode", "values"), [
    ("static", {"double_support_s": 1.0, "single_support_s": 1.0}),   # the shortest static step
    ("static", {"double_support_s": 1.45, "step_width_m": SHORT_STEP_WIDTH_M["static"]}),
    ("static", {"step_length_m": -0.2, "lift_height_m": MAX_BACKWARD_LIFT_M}),  # backward, the highest lift
    ("static", {"step_length_m": 0.35, "step_width_m": 0.45, "lift_height_m": 0.3}),
    (QD, {"double_support_s": 0.75, "single_support_s": 0.75}),         # the shortest quasi-dynamic step
    (QD, {"single_support_s": 0.6, "step_width_m": SHORT_STEP_WIDTH_M[QD], "lift_height_m": SHORT_QD_LIFT_M[0]}),
    (QD, {"step_length_m": 0.3, "step_width_m": 0.375, "lift_height_m": FAR_QD_MIN_LIFT_M, "double_support_s": 0.75}),
])
def test_a_combination_at_the_region_edge_walks(mode, values):
    gait = _gait(mode, **values)
    _walks(gait)


def test_short_steps_are_what_the_rules_say():
    assert is_short_step(_gait("static", double_support_s=1.0)) and not is_short_step(_gait("static"))
    assert is_short_step(_gait("static", single_support_s=0.9))  # 2.0 + 0.9 s < 3.0 s
    assert is_short_step(_gait(QD, single_support_s=0.6)) and not is_short_step(_gait(QD, double_support_s=0.75))


def test_standing_takes_any_value_in_the_field_ranges():
    assert GaitParams(steps=0, mode=QD, step_width_m=0.45).step_width_m == 0.45
