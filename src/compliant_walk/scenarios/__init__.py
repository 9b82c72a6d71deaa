"""Scenarios: what to simulate, as validated frozen dataclasses read from TOML files.

Shipped scenarios are the ``*.toml`` files of this package; ``compliant-walk describe``
prints every key with its default, valid range and unit.
"""

from compliant_walk.scenarios.key_docs import scenario_key_docs
from compliant_walk.scenarios.loader import (
    load_scenario,
    load_scenario_file,
    load_scenario_with_steps,
    scenario_from_dict,
    shipped_names,
    shipped_scenarios,
)
from compliant_walk.scenarios.schema import (
    DYNAMIC_DEFAULTS,
    GAIT_KEYS,
    QUASI_DYNAMIC_DEFAULTS,
    PlantSpec,
    PushSpec,
    Scenario,
    SimSpec,
)
from compliant_walk.scenarios.terrain import RockerSpec, StepSpec, TerrainSpec

__all__ = [
    "load_scenario_with_steps",
    "DYNAMIC_DEFAULTS",
    "GAIT_KEYS",
    "QUASI_DYNAMIC_DEFAULTS",
    "PlantSpec",
    "PushSpec",
    "RockerSpec",
    "Scenario",
    "SimSpec",
    "StepSpec",
    "TerrainSpec",
    "load_scenario",
    "load_scenario_file",
    "scenario_from_dict",
    "scenario_key_docs",
    "shipped_names",
    "shipped_scenarios",
]
