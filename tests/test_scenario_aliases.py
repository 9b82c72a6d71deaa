"""Older spellings of public scenario keys still load: ``[controller] joint_damping_nms`` is
the field ``joint_damping_nms_rad`` (N m s/rad); giving both is a ConfigError naming the file
and the key."""

from __future__ import annotations

from pathlib import Path

import pytest

from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import load_scenario


def _load(tmp_path: Path, body: str):
    path = tmp_path / "damped.toml"
    path.write_text("[controller]\n" + body)
    return load_scenario(path)


@pytest.mark.parametrize("key", ["joint_damping_nms_rad", "joint_damping_nms"])
def test_both_spellings_of_the_joint_damping_load(tmp_path: Path, key: str) -> None:
    assert _load(tmp_path, f"{key} = 7.5\n").controller.torques.joint_damping_nms_rad == 7.5


def test_the_joint_damping_given_twice_is_an_error_naming_file_and_key(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as info:
        _load(tmp_path, "joint_damping_nms_rad = 7.5\njoint_damping_nms = 6.0\n")
    assert info.value.key == "controller.joint_damping_nms" and "damped.toml" in str(info.value)
    assert "not both" in str(info.value)


def test_an_out_of_range_alias_is_named_as_written(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as info:
        _load(tmp_path, "joint_damping_nms = 500.0\n")
    assert info.value.key == "controller.joint_damping_nms" and "[0.0, 50.0]" in str(info.value)
