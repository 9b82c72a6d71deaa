"""The scene of a run's pictures: the plant model re-posed from the log, and the cameras.

:class:`Poser` rebuilds the plant model (robot + terrain) of a scenario, with a sky and a
fill light added for the pictures, and sets the simulator state from one log row: base
position and quaternion, joint angles and board tilt. :class:`View` is a free camera that
follows a point (the true CoM).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

Log = Mapping[str, Any]

POSE_KEYS = ("time", "base_pos", "base_quat", "q")
"""Log series needed to re-pose the robot."""


def has_poses(log: Log | None) -> bool:
    """Whether ``log`` holds at least one row of every series in :data:`POSE_KEYS`."""
    return log is not None and all(k in log and np.asarray(log[k]).shape[:1] != (0,) for k in POSE_KEYS)


def _add_scenery(spec: mujoco.MjSpec) -> None:
    """A light gradient sky (the robot's model has none) and a fill light from ahead and to the right.

    Both are visual only: no mass, no contact; the model is used for pictures, never simulated.
    """
    spec.add_texture(name="render_sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, rgb1=[0.88, 0.91, 0.95],
                     rgb2=[0.55, 0.62, 0.7], width=256, height=256)
    spec.worldbody.add_light(name="render_fill", type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, pos=[0.0, 0.0, 3.0],
                             dir=[-0.7, 0.6, -0.3], diffuse=[0.5, 0.5, 0.5], specular=[0.1, 0.1, 0.1],
                             castshadow=False)


class Poser:
    """The plant model of a scenario, posed from the rows of a run's log."""

    def __init__(self, scenario: Any, log: Log, width: int, height: int):
        from compliant_walk.plant.plant import MujocoPlant
        from compliant_walk.sim.closed_loop import plant_options, terrain_of

        terrain = terrain_of(scenario)[0]

        def scene(spec: mujoco.MjSpec) -> None:
            if terrain is not None:
                terrain(spec)
            _add_scenery(spec)

        if not has_poses(log):
            raise ValueError(f"the log lacks the series needed to pose the robot: {', '.join(POSE_KEYS)}")
        plant = MujocoPlant(plant_options(scenario), terrain=scene, robot=scenario.robot)
        self.model, self.data = plant.model, plant.data
        self.model.vis.global_.offwidth = max(int(self.model.vis.global_.offwidth), width)
        self.model.vis.global_.offheight = max(int(self.model.vis.global_.offheight), height)
        self.model.vis.headlight.ambient[:] = 0.2  # the default (0.1) leaves faces away from the lights near black
        self.qpos_adr, self.board_adr = plant.qpos_adr, plant.board_qpos_adr
        self.time = np.asarray(log["time"], dtype=float)
        n = self.time.shape[0]
        self.base_pos = np.asarray(log["base_pos"], dtype=float)[:n]
        self.base_quat = np.asarray(log["base_quat"], dtype=float)[:n]
        self.q = np.asarray(log["q"], dtype=float)[:n]
        self.com = np.asarray(log["com_true_world"], dtype=float)[:n] if "com_true_world" in log else self.base_pos
        board = log.get("board_angle_deg") if self.board_adr is not None else None
        self.board_rad = None if board is None else np.radians(np.asarray(board, dtype=float)[:n])

    def index_at(self, t_s: float) -> int:
        """Log row at simulated time ``t_s`` [s] (the first at or after it, clamped to the log)."""
        return int(min(np.searchsorted(self.time, t_s - 1e-9), self.time.shape[0] - 1))

    def pose(self, i: int) -> None:
        """Set the simulator state to log row ``i`` and update positions for rendering."""
        d = self.data
        d.qpos[:3], d.qpos[3:7] = self.base_pos[i], self.base_quat[i]
        d.qpos[self.qpos_adr] = self.q[i]
        if self.board_rad is not None and math.isfinite(self.board_rad[i]):
            d.qpos[self.board_adr] = self.board_rad[i]
        mujoco.mj_forward(self.model, d)

    def tracked(self, i: int) -> np.ndarray:
        """World point a camera follows at row ``i`` [m]: the true CoM (or the base)."""
        p = self.com[i]
        return p if np.all(np.isfinite(p)) else self.base_pos[i]


@dataclass(frozen=True)
class View:
    """A free camera that follows a point: MuJoCo's azimuth and elevation [deg], distance [m], and
    how far below the followed point (the true CoM) it aims [m]."""

    azimuth_deg: float
    elevation_deg: float
    distance_m: float
    aim_below_com_m: float

    def camera(self, target: np.ndarray) -> mujoco.MjvCamera:
        """The free camera aimed ``aim_below_com_m`` below the world point ``target`` [m]."""
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.azimuth, cam.elevation, cam.distance = self.azimuth_deg, self.elevation_deg, self.distance_m
        cam.lookat[:] = [target[0], target[1], target[2] - self.aim_below_com_m]
        return cam


SIDE_VIEW = View(azimuth_deg=90.0, elevation_deg=-8.0, distance_m=2.7, aim_below_com_m=0.16)
"""The paper's pictures: looking along +y at the robot's right side; it walks left to right."""

FOLLOW_VIEW = View(azimuth_deg=140.0, elevation_deg=-14.0, distance_m=2.4, aim_below_com_m=0.15)
"""3/4 view from ahead and to the right of the robot."""
