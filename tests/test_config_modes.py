"""The gait mode and the CoM profile are str-valued enums: a string given (in Python or a
scenario file) becomes the member, equal to its string, and written as the plain string.

Comparisons are exact (``is`` / ==): no numbers are involved.
"""

from __future__ import annotations

import csv
import io
import json

import pytest

from compliant_walk.controller.params.com_params import ComPlanParams
from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.params.modes import ComProfile, GaitMode
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import load_scenario, scenario_from_dict


@pytest.mark.parametrize("mode", ["static", "quasi-dynamic", "dynamic"])
def test_a_mode_given_as_its_string_is_the_member_and_equals_the_string(mode):
    gait = GaitParams(mode=mode)
    assert gait.mode is GaitMode(mode) and gait.mode == mode
    assert GaitParams(mode=GaitMode(mode)) == gait
    assert scenario_from_dict({"gait": {"mode": mode}}).gait.mode is GaitMode(mode)


def test_the_shipped_dynamic_scenario_reads_its_mode_as_the_member():
    assert load_scenario("dynamic").gait.mode is GaitMode.DYNAMIC
    assert load_scenario("level").gait.mode is GaitMode.STATIC


def test_a_mode_and_a_profile_write_as_their_plain_strings():
    mode, profile = GaitMode.QUASI_DYNAMIC, ComProfile.CUBIC
    assert (str(mode), f"{mode}", str(profile)) == ("quasi-dynamic", "quasi-dynamic", "cubic")
    assert json.dumps({"mode": mode, "profile": profile}) == '{"mode": "quasi-dynamic", "profile": "cubic"}'
    out = io.StringIO()
    csv.writer(out).writerow([mode, profile])
    assert out.getvalue().strip() == "quasi-dynamic,cubic"


def test_the_com_profile_key_gives_the_member():
    assert ControllerConfig().com_plan.profile is ComProfile.QUINTIC
    assert ControllerConfig.from_flat({"com_profile": "cubic"}).com_plan.profile is ComProfile.CUBIC
    assert ComPlanParams(profile="cubic") == ComPlanParams(profile=ComProfile.CUBIC)


@pytest.mark.parametrize("build, key, valid", [
    (lambda: GaitParams(mode="running"), "gait.mode", '"static", "quasi-dynamic", "dynamic"'),
    (lambda: GaitParams(mode=2), "gait.mode", '"static", "quasi-dynamic", "dynamic"'),
    (lambda: ComPlanParams(profile="linear"), "controller.com_plan.profile", '"cubic", "quintic"'),
    (lambda: ControllerConfig.from_flat({"com_profile": "linear"}), "controller.com_profile", '"cubic", "quintic"'),
    (lambda: scenario_from_dict({"gait": {"mode": "Dynamic"}}), "gait.mode", '"static", "quasi-dynamic", "dynamic"'),
])
def test_a_value_that_is_no_member_is_a_config_error_naming_the_key_and_the_valid_values(build, key, valid):
    with pytest.raises(ConfigError) as caught:
        build()
    assert caught.value.key == key and valid in str(caught.value)
