"""The robot: the shipped TaeMu-like biped's MJCF and names, and any other robot through a
description (``robot/description.py``) compiled by ``robot/adapter.py``."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import mujoco
import numpy as np

from compliant_walk.errors import ModelError
from compliant_walk.robot import names

__all__ = ["names", "robot_xml_path", "load_robot_model", "require_id", "as_slice", "subtree_bodies"]



def robot_xml_path() -> Path:
    """Path of the shipped MJCF of the robot alone (floor included, no terrain)."""
    return Path(str(resources.files("compliant_walk.robot").joinpath("taemu.xml")))


def load_robot_model(description=None) -> mujoco.MjModel:
    """A fresh MjModel of the robot alone, as the controller uses it: ``description`` (a
    RobotDescription; the file's own geoms dropped, they only show in pictures), or the
    shipped TaeMu when None."""
    if description is None or description.prepared:
        return mujoco.MjModel.from_xml_path(str(robot_xml_path() if description is None else description.file))
    from compliant_walk.robot.adapter import robot_spec

    return robot_spec(description, visual=False).compile()


def require_id(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str) -> int:
    """Id of a named object, or a ModelError listing the names that exist."""
    idx = mujoco.mj_name2id(model, obj, name)
    if idx < 0:
        count = {
            mujoco.mjtObj.mjOBJ_BODY: model.nbody,
            mujoco.mjtObj.mjOBJ_JOINT: model.njnt,
            mujoco.mjtObj.mjOBJ_SITE: model.nsite,
            mujoco.mjtObj.mjOBJ_GEOM: model.ngeom,
            mujoco.mjtObj.mjOBJ_SENSOR: model.nsensor,
            mujoco.mjtObj.mjOBJ_ACTUATOR: model.nu,
        }.get(obj, 0)
        available = [mujoco.mj_id2name(model, obj, i) for i in range(count)]
        available = ", ".join(n for n in available if n)
        raise ModelError(f"no {obj.name[6:].lower()} named '{name}'. Available: {available}")
    return idx


def as_slice(index: np.ndarray) -> slice | np.ndarray:
    """``index`` (ids or addresses into a model array) as a slice when they are consecutive
    and increasing (assigning through a slice is faster), else unchanged."""
    start = int(index[0])
    return slice(start, start + len(index)) if np.array_equal(index, np.arange(start, start + len(index))) else index


def subtree_bodies(model: mujoco.MjModel, root: int) -> list[int]:
    """The ids of ``root`` and every body below it, in id order (parents before children)."""
    out = []
    for b in range(model.nbody):
        a = b
        while a > 0 and a != root:
            a = int(model.body_parentid[a])
        if a == root:
            out.append(b)
    return out
