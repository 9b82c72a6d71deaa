"""The sweep file (``SWEEP.toml``): a base scenario, distributions over its keys, runs, a seed.

```toml
scenario = "rocker-across"     # a shipped name or a path (relative to the sweep file)
runs = 100                     # random draws per grid point (no random keys: each point once)
seed = 0
[vary]
"plant.mass_scale" = { uniform = [0.9, 1.1] }
"plant.joint_noise" = { normal = [0.0, 0.002] }   # mean, std; clipped to the key's range
"plant.friction" = { choice = [0.5, 0.7, 1.0] }
"gait.step_length" = { grid = [0.1, 0.2, 0.3] }
"plant.torque_bandwidth_hz" = { loguniform = [20.0, 200.0] }   # uniform in log(value), 0 < low
"plant.com_offset[0]" = { uniform = [-0.02, 0.02] }   # one component of a vector key
```

Every varied key is checked against the scenario schema before anything runs: an unknown
key, a value out of the key's range or a scenario the values make invalid is a
:class:`ConfigError` naming the sweep file and the key.
"""

from __future__ import annotations

import copy
import dataclasses
import enum
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from compliant_walk.controller.params.config import flat_field
from compliant_walk.controller.params.flat_keys import FLAT_KEYS
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import GAIT_KEYS, PlantSpec, Scenario, SimSpec, scenario_from_dict, shipped_names
from compliant_walk.scenarios.schema import gait_field
from compliant_walk.scenarios.terrain import spec_class

TOP_KEYS = ("scenario", "runs", "seed", "vary")
MAX_RUNS = 1_000_000
_KEY = re.compile(r"^([a-z_][a-z0-9_]*)\.([a-z_][a-z0-9_]*)(?:\[(\d+)\])?$")


class Distribution(enum.Enum):
    """How a varied key takes its values."""

    UNIFORM = "uniform"  # [low, high]
    LOGUNIFORM = "loguniform"  # [low, high], 0 < low: uniform in log(value)
    NORMAL = "normal"  # [mean, std], clipped to the key's range
    CHOICE = "choice"  # [v1, v2, ...], drawn with equal probability
    GRID = "grid"  # [v1, v2, ...], every value, crossed with every other grid key

    @property
    def is_random(self) -> bool:
        return self is not Distribution.GRID


@dataclass(frozen=True)
class Vary:
    """One varied key: its dotted name, distribution and the distribution's numbers.

    ``lo``/``hi`` are the key's valid range from the schema (None: unbounded), used to clip
    normal draws.
    """

    key: str
    kind: Distribution
    values: tuple
    lo: float | None = None
    hi: float | None = None


@dataclass(frozen=True)
class SweepConfig:
    """A validated sweep: the base scenario's TOML data, what varies, how many runs, the seed."""

    source: str
    scenario_ref: str
    scenario_path: str
    base: dict
    runs: int
    seed: int
    vary: tuple[Vary, ...]

    @property
    def random_keys(self) -> tuple[Vary, ...]:
        return tuple(v for v in self.vary if v.kind.is_random)

    @property
    def grid_keys(self) -> tuple[Vary, ...]:
        return tuple(v for v in self.vary if v.kind is Distribution.GRID)


def scenario_file(ref: str, sweep_dir: Path) -> Path:
    """The TOML file of a shipped scenario name, or a path (relative to the sweep file's folder)."""
    if ref in shipped_names():
        return Path(str(resources.files("compliant_walk.scenarios") / f"{ref}.toml"))
    path = Path(ref)
    return path if path.is_absolute() else sweep_dir / path


def _schema_field(section: str, name: str, base: Mapping[str, Any]) -> dataclasses.Field | None:
    """The dataclass field behind ``section.name`` (None when there is none)."""
    if section == "gait":
        return gait_field(name) if name in GAIT_KEYS else None
    if section == "controller":
        return flat_field(name) if name in FLAT_KEYS else None
    if section == "terrain":
        kind = dict(base.get("terrain") or {}).get("type", "flat")
        spec = spec_class(kind)
        classes = (spec,) if spec else ()
    else:
        classes = {"plant": (PlantSpec,), "sim": (SimSpec,)}.get(section, ())
    for cls in classes:
        for f in dataclasses.fields(cls):
            if f.name == name and "lo" in f.metadata:
                return f
    return None


def with_value(base: Mapping[str, Any], key: str, value: Any) -> dict:
    """A deep copy of the scenario data ``base`` with the dotted ``key`` set to ``value``."""
    data = copy.deepcopy(dict(base))
    section, name, index = _KEY.match(key).groups()
    table = dict(data.get(section) or {})
    if index is not None:
        current = table.get(name)
        if current is None:
            current = _schema_field(section, name, data).default
        items = list(current)
        items[int(index)] = value
        value = items
    table[name] = value
    data[section] = table
    return data


def build_scenario(config_source: str, scenario_path: str, data: Mapping[str, Any], key: str | None = None) -> Scenario:
    """The scenario of ``data``; a ConfigError names the sweep file and the varied key."""
    try:
        return scenario_from_dict(data, scenario_path)
    except ConfigError as err:
        raise ConfigError(err.detail, key=key or err.key, source=config_source) from None


def _parse_vary(key: str, spec: Any, base: Mapping[str, Any], scenario_path: str, source: str) -> Vary:
    match = _KEY.match(key) if isinstance(key, str) else None
    if match is None:
        raise ConfigError("not a scenario key; use a dotted name such as \"plant.mass_scale\" or "
                          "\"plant.com_offset[0]\" (`compliant-walk describe` lists them)", key=f"vary.{key}", source=source)
    section, name, index = match.groups()
    field = _schema_field(section, name, base)
    if field is None:
        raise ConfigError("unknown scenario key (`compliant-walk describe` lists them)", key=key, source=source)
    length = field.metadata.get("length")
    if (index is None) != (length is None) or (index is not None and int(index) >= length):
        raise ConfigError(f"a vector key is varied one component at a time, {name}[0] to {name}[{(length or 1) - 1}]"
                          if length else "not a vector key; drop the [index]", key=key, source=source)
    kinds = {d.value: d for d in Distribution}
    if not isinstance(spec, Mapping) or len(spec) != 1 or next(iter(spec)) not in kinds:
        raise ConfigError("expected one of {uniform = [a, b]}, {loguniform = [a, b]}, {normal = [mean, std]}, {choice = [...]}, "
                          "{grid = [...]}", key=key, source=source)
    kind = kinds[next(iter(spec))]
    values = spec[kind.value]
    if not isinstance(values, list) or not values:
        raise ConfigError(f"{kind.value} expects a non-empty list", key=key, source=source)
    if kind in (Distribution.UNIFORM, Distribution.LOGUNIFORM, Distribution.NORMAL):
        if len(values) != 2 or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
            raise ConfigError(f"{kind.value} expects two numbers", key=key, source=source)
        if kind is Distribution.UNIFORM and values[0] > values[1]:
            raise ConfigError(f"uniform expects [low, high] with low <= high, got {values}", key=key, source=source)
        if kind is Distribution.LOGUNIFORM and not 0 < values[0] <= values[1]:
            raise ConfigError(f"loguniform expects [low, high] with 0 < low <= high, got {values}", key=key, source=source)
        if kind is Distribution.NORMAL and values[1] < 0:
            raise ConfigError(f"normal expects [mean, std] with std >= 0, got {values}", key=key, source=source)
    checked = values[:1] if kind is Distribution.NORMAL else values
    for value in checked:  # each value alone must make a valid scenario
        build_scenario(source, scenario_path, with_value(base, key, value), key)
    meta = field.metadata
    return Vary(key=key, kind=kind, values=tuple(values), lo=meta.get("lo"), hi=meta.get("hi"))


def load_sweep(path: str | Path) -> SweepConfig:
    """Read and validate a sweep file.

    Raises:
        ConfigError: the file is missing or not TOML, a key is unknown, a distribution is
            malformed, or a value is outside its key's range; the message names the file and key.
    """
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise ConfigError("no such sweep file", source=source)
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"not a readable TOML file: {err}", source=source) from None
    for key in data:
        if key not in TOP_KEYS:
            raise ConfigError(f"unknown key. Valid top-level keys: {', '.join(TOP_KEYS)}", key=key, source=source)
    ref = data.get("scenario")
    if not isinstance(ref, str) or not ref:
        raise ConfigError("required: a shipped scenario name or the path of a .toml file", key="scenario", source=source)
    runs, seed = data.get("runs", 1), data.get("seed", 0)
    for key, value, lo, hi in (("runs", runs, 1, MAX_RUNS), ("seed", seed, 0, 2**32 - 1)):
        if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
            raise ConfigError(f"expected an integer in [{lo}, {hi}], got {value!r}", key=key, source=source)
    scenario_path = scenario_file(ref, path.parent)
    if not scenario_path.is_file():
        raise ConfigError(f"no shipped scenario or file {ref!r}; shipped: {', '.join(shipped_names())}",
                          key="scenario", source=source)
    try:
        base = tomllib.loads(scenario_path.read_text())
    except (tomllib.TOMLDecodeError, OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"{scenario_path}: not a readable TOML file: {err}", key="scenario", source=source) from None
    build_scenario(source, str(scenario_path), base, "scenario")
    vary_table = data.get("vary") or {}
    if not isinstance(vary_table, Mapping):
        raise ConfigError("expected a table [vary]", key="vary", source=source)
    vary = tuple(_parse_vary(k, v, base, str(scenario_path), source) for k, v in vary_table.items())
    return SweepConfig(source=source, scenario_ref=ref, scenario_path=str(scenario_path), base=base,
                       runs=runs, seed=seed, vary=vary)
