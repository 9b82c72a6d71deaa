"""Reading scenarios from TOML: shipped ones by name, the user's by path.

Every problem in a file (TOML syntax, unknown key, wrong type, out-of-range value) raises
one :class:`~compliant_walk.errors.ConfigError` whose message names the file, the dotted
key and what would have been valid, before anything runs.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from compliant_walk.controller.params.config import ControllerConfig, GaitParams, flat_field
from compliant_walk.controller.params.footsteps import swings_to_waypoints
from compliant_walk.controller.params.robot_defaults import robot_defaults, scaled_defaults
from compliant_walk.errors import ConfigError, UnknownScenarioError
from compliant_walk.params import check_value, from_mapping
from compliant_walk.robot.adapter import check_robot
from compliant_walk.robot.description import TAEMU, RobotDescription, load_robot
from compliant_walk.scenarios.schema import (
    COMMAND_REQUIRED,
    GAIT_KEYS,
    PUSH_REQUIRED,
    TOP_LEVEL_KEYS,
    CommandSpec,
    PlantSpec,
    PushSpec,
    Scenario,
    SimSpec,
    gait_field,
)
from compliant_walk.scenarios.terrain import terrain_from_table

_FIELD_TO_KEY = {field: key for key, field in GAIT_KEYS.items()}
# [controller] keys accepted under an older name: alias -> the field's name
CONTROLLER_KEY_ALIASES = {"joint_damping_nms": "joint_damping_nms_rad"}


def _table(data: Mapping[str, Any], key: str, source: str | None) -> dict[str, Any] | None:
    """The sub-table ``data[key]``, or None when absent; anything else than a table is an error."""
    value = data.get(key)
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise ConfigError(f"expected a table [{key}], got {value!r}", key=key, source=source)
    return dict(value)


def _robot(table: Mapping[str, Any] | None, source: str | None) -> RobotDescription:
    """The description a ``[robot]`` table names (``model``), its names checked against its file."""
    table = dict(table or {})
    for key in table:
        if key != "model":
            raise ConfigError("unknown key. Valid keys here: model", key=f"robot.{key}", source=source)
    if "model" not in table:
        return TAEMU
    robot = load_robot(table["model"], Path(source).parent if source else None, scenario=source)
    check_robot(robot)
    return robot


def _gait(table: Mapping[str, Any] | None, source: str | None, robot: RobotDescription = TAEMU) -> GaitParams:
    """GaitParams from a ``[gait]`` table, the keys not given from the mode's defaults on the
    robot (controller/params/robot_defaults.py)."""
    table = dict(table or {})
    values: dict[str, Any] = {}
    for key, value in table.items():
        if key not in GAIT_KEYS:
            raise ConfigError(f"unknown key. Valid keys here: {', '.join(sorted(GAIT_KEYS))}",
                              key=f"gait.{key}", source=source)
        if key == "goal" and _is_waypoints(value):
            values["waypoints"] = tuple(check_value(gait_field(key), v, f"gait.goal[{i}]", source)
                                        for i, v in enumerate(value))
            values[key] = values["waypoints"][-1] if values["waypoints"] else None
            if not values["waypoints"]:
                raise ConfigError("an empty list of waypoints; give [x, y, yaw] or [[x, y, yaw], ...]",
                                  key="gait.goal", source=source)
            continue
        values[key] = check_value(gait_field(key), value, f"gait.{key}", source)
    defaults = robot_defaults(robot, values.get("mode", gait_field("mode").default))
    for field, default in defaults.gait.items():
        values.setdefault(_FIELD_TO_KEY[field], default)
    if values.get("goal") is not None and "steps" not in values:  # the steps follow from the goal
        route = values.get("waypoints") or (values["goal"],)
        length, width = values["step_length"], values["step_width"]
        turn = values.get("turn_step", gait_field("turn_step").default)
        try:
            values["steps"] = swings_to_waypoints(route, length, width, turn,
                                                  values.get("mode", gait_field("mode").default))
        except ConfigError as err:
            raise ConfigError(err.detail, key=err.key, source=source) from None
    try:
        return GaitParams(**{GAIT_KEYS.get(key, key): value for key, value in values.items()}, region=defaults.region)
    except ConfigError as err:  # cross-field checks: report the TOML key, not the field name
        key = err.key
        if key and key.startswith("gait."):
            key = "gait." + _FIELD_TO_KEY.get(key[len("gait."):], key[len("gait."):])
        detail = err.detail
        derived = [_FIELD_TO_KEY[f] for f in scaled_defaults(robot)[0] if _FIELD_TO_KEY[f] not in table]
        if derived:  # a value set in [gait] with the derived ones may break a combination rule
            detail += (f" (the robot {robot.name}'s derived defaults: "
                       + ", ".join(f"{k} = {values[k]:g}" for k in derived) + "; set the key in [gait])")
        raise ConfigError(detail, key=key, source=source) from None


def _is_waypoints(value: Any) -> bool:
    """``goal = [[x, y, yaw], ...]`` (a list of lists) rather than ``[x, y, yaw]``."""
    return isinstance(value, list | tuple) and all(isinstance(v, list | tuple) for v in value)


def _tables(value: Any, name: str, spec: type, required: tuple[str, ...], source: str | None) -> tuple:
    """An ``[[name]]`` array of tables, each with its ``required`` keys, as ``spec`` objects."""
    if value is None:
        return ()
    if isinstance(value, Mapping) or not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
        raise ConfigError(f"expected an array of tables, written [[{name}]] (one per {name})", key=name,
                          source=source)
    items = []
    for i, table in enumerate(value):
        prefix = f"{name}[{i}]."
        for key in required:
            if key not in table:
                raise ConfigError(f"required key missing; every [[{name}]] states {' and '.join(required)}",
                                  key=prefix + key, source=source)
        items.append(from_mapping(spec, table, prefix=prefix, source=source))
    return tuple(items)


def _pushes(value: Any, source: str | None) -> tuple[PushSpec, ...]:
    """The ``[[push]]`` array of tables."""
    return _tables(value, "push", PushSpec, PUSH_REQUIRED, source)


def _commands(value: Any, source: str | None) -> tuple[CommandSpec, ...]:
    """The ``[[command]]`` array of tables."""
    return _tables(value, "command", CommandSpec, COMMAND_REQUIRED, source)


def check_command_limits(scenario: Scenario) -> None:
    """Each of the scenario's commands within what its gait walks on its robot (the
    controller's ``command_limits``); a ConfigError naming ``command[i].velocity`` and the ranges."""
    if not scenario.commands:
        return
    from compliant_walk.controller.blocks import limits_of
    from compliant_walk.controller.planning.reach import LegGeometry, walking_config
    from compliant_walk.controller.planning.velocity_planner import VelocityCommand
    from compliant_walk.robot import load_robot_model
    from compliant_walk.robot.adapter import robot_names

    legs = LegGeometry.from_model(load_robot_model(scenario.robot), robot_names(scenario.robot))
    limits = limits_of(scenario.gait, walking_config(scenario.controller, scenario.gait, legs), legs)
    for i, spec in enumerate(scenario.commands):
        limits.check(VelocityCommand(*spec.velocity), key=f"command[{i}].velocity", source=scenario.source)


def scenario_from_dict(data: Mapping[str, Any], source: str | None = None) -> Scenario:
    """Build a validated :class:`Scenario` from the parsed contents of a scenario file.

    Args:
        data: the TOML document as a dict (``tomllib.load`` output).
        source: file path for error messages and ``Scenario.source``; its stem is the
            default name.

    Raises:
        ConfigError: the first problem found, naming ``source``, the dotted key and the valid range.
    """
    if not isinstance(data, Mapping):
        raise ConfigError(f"expected a table of scenario keys, got {type(data).__name__}", source=source)
    for key in data:
        if key not in TOP_LEVEL_KEYS:
            raise ConfigError(f"unknown key. Valid top-level keys: {', '.join(TOP_LEVEL_KEYS)}",
                              key=str(key), source=source)
    default_name = re.sub(r"[^A-Za-z0-9._-]+", "-", Path(source).stem).strip("-.") if source else ""
    default_name = default_name or "scenario"
    name = data.get("name", default_name)
    description = data.get("description", "")
    for key, value in (("name", name), ("description", description)):
        if not isinstance(value, str):
            raise ConfigError(f"expected a string, got {value!r}", key=key, source=source)
    # Build in file order of the format, so the first error reported is the first section's.
    robot = _robot(_table(data, "robot", source), source)
    gait_table = _table(data, "gait", source)
    if data.get("command") is not None and "steps" not in (gait_table or {}):
        gait_table = {**(gait_table or {}), "steps": 0}  # a schedule plans the steps
    gait = _gait(gait_table, source, robot)
    terrain = terrain_from_table(_table(data, "terrain", source), source)
    plant = from_mapping(PlantSpec, _plant_table(_table(data, "plant", source)), prefix="plant.", source=source)
    pushes = _pushes(data.get("push"), source)
    commands = _commands(data.get("command"), source)
    sim = from_mapping(SimSpec, _table(data, "sim", source), prefix="sim.", source=source)
    table = {**robot_defaults(robot, gait.mode).controller, **_controller_table(_table(data, "controller", source),
                                                                                 source)}
    controller = ControllerConfig.from_flat(table, source=source)
    scenario = Scenario(name=name, description=description, gait=gait, terrain=terrain, plant=plant,
                        pushes=pushes, commands=commands, sim=sim, controller=controller, source=source, robot=robot)
    check_command_limits(scenario)
    return scenario


def _controller_table(table: Mapping[str, Any] | None, source: str | None) -> dict[str, Any]:
    """``[controller]`` with each alias (``CONTROLLER_KEY_ALIASES``) renamed to its field;
    an alias and its field both given is an error."""
    table = dict(table or {})
    if "drive_hip_yaw" in table:
        raise ConfigError("follows [plant] lock_hip_yaw (the controller drives the hip yaws where the plant leaves "
                          "them free); set plant.lock_hip_yaw instead", key="controller.drive_hip_yaw", source=source)
    for alias, field in CONTROLLER_KEY_ALIASES.items():
        if alias in table:
            if field in table:
                raise ConfigError(f"give either {field} or its older name {alias}, not both",
                                  key=f"controller.{alias}", source=source)
            table[field] = check_value(flat_field(field), table.pop(alias), f"controller.{alias}", source)  # names the alias
    return table


def _plant_table(table: Mapping[str, Any]) -> dict[str, Any]:
    """``[plant]`` with a single number for ``gyro_bias`` spread over its three axes."""
    table = dict(table or {})
    bias = table.get("gyro_bias")
    if isinstance(bias, int | float) and not isinstance(bias, bool):
        table["gyro_bias"] = [bias] * 3
    return table


def load_scenario_file(path: str | Path) -> Scenario:
    """Read and validate one scenario TOML file.

    Raises:
        UnknownScenarioError: the file does not exist.
        ConfigError: it is not valid TOML, or a value is unknown, mistyped or out of range.
    """
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise UnknownScenarioError("no such scenario file", source=source)
    try:
        with path.open("rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"not valid TOML: {err}", source=source) from None
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"cannot read the file: {err}", source=source) from None
    return scenario_from_dict(data, source)


def _shipped_files() -> dict[str, Path]:
    """Shipped scenario files by file stem."""
    folder = resources.files("compliant_walk.scenarios")
    files = {}
    for entry in folder.iterdir():
        if entry.name.endswith(".toml") and entry.is_file():
            files[entry.name[: -len(".toml")]] = Path(str(entry))
    return dict(sorted(files.items()))


def shipped_names() -> list[str]:
    """Names of the shipped scenarios, sorted."""
    return list(_shipped_files())


def shipped_scenarios() -> list[Scenario]:
    """Every shipped scenario, loaded and validated, sorted by name."""
    scenarios = [load_scenario_file(path) for path in _shipped_files().values()]
    return sorted(scenarios, key=lambda s: s.name)


def looks_like_path(text: str) -> bool:
    """Whether :func:`load_scenario` reads ``text`` as a path (a shipped name matched first)."""
    return text.endswith(".toml") or "/" in text or "\\" in text


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A shipped scenario by name (``"level"``), or the scenario in a TOML file by path.

    A shipped name wins; otherwise a :class:`~pathlib.Path`, a string ending in ``.toml`` or
    containing a path separator, or a string naming an existing file is read as a path.

    Raises:
        UnknownScenarioError: neither a shipped name nor an existing file; lists the shipped names.
        ConfigError: the file is invalid (see :func:`scenario_from_dict`).
    """
    if isinstance(name_or_path, Path):
        return load_scenario_file(name_or_path)
    text = str(name_or_path)
    shipped = _shipped_files()
    if text in shipped:
        return load_scenario_file(shipped[text])
    if looks_like_path(text) or Path(text).is_file():
        return load_scenario_file(text)
    raise UnknownScenarioError(f"unknown scenario {text!r}; shipped scenarios: {', '.join(shipped)} "
                               "(or give the path of a .toml file)")


def load_scenario_with_steps(name_or_path: str | Path, steps: int | None) -> Scenario:
    """:func:`load_scenario`, then ``steps`` swings instead of the file's when given (a
    command's ``--steps``: an error it causes names ``--steps`` as its source)."""
    scenario = load_scenario(name_or_path)
    if steps is None:
        return scenario
    try:
        return scenario.with_steps(steps)
    except ConfigError as err:
        raise ConfigError(err.detail, key=err.key, source="--steps") from None
