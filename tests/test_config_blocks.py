"""ControllerConfig is composed of each block's own parameters; the flat keys of scenario
files map onto their fields through one table (controller/params/flat_keys.py).

Comparisons are exact: a value goes through the table unchanged.
"""

from __future__ import annotations

import dataclasses

import pytest

from compliant_walk.controller.forces.force_distribution import DistributionWeights
from compliant_walk.controller.params.config import ControllerConfig, controller_key_docs
from compliant_walk.controller.params.flat_keys import FLAT_KEYS
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import scenario_from_dict


def test_every_field_of_every_block_has_exactly_one_flat_key():
    cfg = ControllerConfig()
    fields = [(block.name, f.name) for block in dataclasses.fields(cfg) for f in dataclasses.fields(getattr(cfg, block.name))]
    assert sorted(fields) == sorted(FLAT_KEYS.values()) and len(set(FLAT_KEYS.values())) == len(FLAT_KEYS)


def test_the_flat_keys_round_trip_and_read_the_blocks_fields_with_no_second_copy():
    cfg = ControllerConfig.from_flat({"com_kp_xy": 55.0, "swing_kd": [1, 2, 3, 4, 5], "step_recovery": False})
    assert cfg.com_regulator.kp_xy == 55.0 and cfg.flat()["com_kp_xy"] == 55.0
    assert cfg.swing.kd == (1.0, 2.0, 3.0, 4.0, 5.0) and cfg.recovery.enabled is False
    assert ControllerConfig.from_flat(cfg.flat()) == cfg
    assert cfg.with_flat(com_kp_xy=40.0) == ControllerConfig.from_flat({"swing_kd": [1, 2, 3, 4, 5], "step_recovery": False})
    # one tree: a flat key is no attribute of the config (``touchdown``, the key, names its block)
    assert not [key for key in FLAT_KEYS if hasattr(cfg, key) and key != "touchdown"]
    assert isinstance(cfg.touchdown, type(ControllerConfig().touchdown))
    with pytest.raises(AttributeError):
        _ = cfg.com_kp


def test_the_blocks_are_frozen_and_validated():
    cfg = ControllerConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.com_regulator.kp_xy = 1.0
    with pytest.raises(ConfigError, match=r"controller\.com_regulator\.kp_xy.*\[0\.0, 400\.0\] 1/s\^2"):
        dataclasses.replace(cfg.com_regulator, kp_xy=-1.0)
    with pytest.raises(TypeError, match="ControllerConfig.swing must be a SwingParams"):
        ControllerConfig(swing=cfg.touchdown)


@pytest.mark.parametrize("table, key, expected", [
    ({"com_kp_xy": -1.0}, "controller.com_kp_xy", "valid range [0.0, 400.0] 1/s^2"),
    ({"com_kd_xy": 0.0}, "controller.com_kd_xy", "must be > 0 when kp_xy > 0"),
    ({"recovery_min_width_m": 0.5, "recovery_max_width_m": 0.4}, "controller.recovery_min_width_m", "must not exceed"),
    ({"com_kpxy": 1.0}, "controller.com_kpxy", "unknown key. Valid keys here: actuator_bandwidth_hz"),
])
def test_a_bad_controller_value_in_a_file_names_the_file_the_flat_key_and_what_is_valid(table, key, expected):
    with pytest.raises(ConfigError) as info:
        scenario_from_dict({"controller": table}, source="my.toml")
    message = str(info.value)
    assert info.value.key == key and info.value.source == "my.toml" and expected in message, message


def test_the_reference_lists_every_flat_key_with_the_blocks_unit_and_range():
    docs = {key: (default, valid) for key, default, valid, _ in controller_key_docs()}
    assert list(docs) == list(FLAT_KEYS)
    assert docs["com_kp_xy"] == (40.0, "[0.0, 400.0] 1/s^2") and docs["force_through_com"][0] is True


def test_the_force_distributions_weights_are_the_force_blocks():
    forces = ControllerConfig().forces
    assert DistributionWeights() == DistributionWeights(moment_weight=forces.moment_weight,
                                                        regularisation=forces.regularisation,
                                                        through_com=forces.through_com, smoothing=forces.smoothing)
