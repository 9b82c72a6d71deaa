"""The reference of the scenario format: every key's default, valid range and description.

``compliant-walk describe`` prints it; the keys are schema.py's (the ``[gait]`` keys, the
terrain's, ``[plant]``, ``[[push]]``, ``[[command]]``, ``[sim]``) and the controller's.
"""

from __future__ import annotations

from typing import Any

from compliant_walk.controller.params.config import controller_key_docs
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.controller.params.presets import MODE_CONTROLLER, STATIC_GAIT
from compliant_walk.params import describe_range, field_docs
from compliant_walk.scenarios.schema import (
    GAIT_KEYS,
    MODE_DEFAULTS,
    CommandSpec,
    PlantSpec,
    PushSpec,
    SimSpec,
    gait_field,
)
from compliant_walk.scenarios.terrain import terrain_key_docs


def _fmt_default(value: Any) -> str:
    if value is None:
        return "unset"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple):
        return "[" + ", ".join(_fmt_default(v) for v in value) + "]"
    return repr(value) if isinstance(value, float) else str(value)


def scenario_key_docs() -> list[tuple[str, str, str, str]]:
    """(dotted TOML key, default, valid range, description) of every scenario key.

    The reference of the scenario format, used by ``compliant-walk describe``.
    """
    rows: list[tuple[str, Any, str, str]] = [
        ("name", "file name stem", "letters, digits, '.', '_', '-'", "short identifier, used in output paths"),
        ("description", "", "a string", "one line for humans"),
        ("robot.model", "taemu", '"taemu", "talos", "g1" or a robot TOML path',
         "the robot (README.md, 'Use it on your own robot'); gait and gain defaults follow it"),
    ]
    for key, name in GAIT_KEYS.items():
        f = gait_field(key)
        doc = f.metadata.get("doc", "")
        for mode, defaults in MODE_DEFAULTS.items():
            if key in defaults:
                doc += f" ({mode} default {defaults[key]:g})"
        rows.append((f"gait.{key}", STATIC_GAIT.get(name, f.default), describe_range(f.metadata), doc))
    rows += terrain_key_docs()
    for section, cls in (("plant", PlantSpec), ("push", PushSpec), ("command", CommandSpec), ("sim", SimSpec)):
        rows += [(f"{section}.{name}", default, valid, doc) for name, default, valid, doc in field_docs(cls)]
    rows += [(f"controller.{name}", default, valid,
              doc + (f" (dynamic default {_fmt_default(MODE_CONTROLLER[GaitMode.DYNAMIC][name])})"
                     if name in MODE_CONTROLLER[GaitMode.DYNAMIC] else ""))
             for name, default, valid, doc in controller_key_docs()]
    return [(key, _fmt_default(default), "true or false" if isinstance(default, bool) else valid, doc)
            for key, default, valid, doc in rows]
