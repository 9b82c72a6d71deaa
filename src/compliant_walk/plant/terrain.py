"""Terrain built into the plant's MjSpec: a rocker board on a hinge, or a step.

The controller is never told about any of this: it keeps assuming flat ground.

Rocker board (paper III-B, III-C): a rigid plank whose top surface passes through its
rocking axis, ``axis_height`` above the floor, and whose thickness below the axis is just
enough for its edge to rest on the floor at ``max_slope_deg`` (the hinge's range stops it
there: a joint limit is harder than a soft edge-on-floor contact). Its centre of mass sits
slightly above the hinge, so the unloaded board rests at a limit and only the robot's
weight beyond the axis tips it. It starts tilted down toward the robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

BOARD_BODY, BOARD_HINGE, BOARD_GEOM = "rocker_board", "rocker_hinge", "rocker_top"
BOARD_COM_ABOVE_AXIS_M = 0.02
BOARD_HINGE_DAMPING = 0.5  # N m s/rad
STEP_GEOMS = ("step_platform", "step_return")
GROUND_HALF_WIDTH_M = 3.0
GROUND_REACH_M = 30.0


@dataclass(frozen=True)
class BoardGeometry:
    """Where the board is, in the world [m, rad]."""

    centre_xy: tuple[float, float]
    axis: str               # "across" (hinge along y) or "along" (hinge along x)
    axis_height_m: float
    length_m: float         # along world x
    width_m: float          # along world y
    thickness_m: float      # below the axis
    max_slope_rad: float
    mass_kg: float

    @property
    def hinge_axis(self) -> tuple[float, float, float]:
        return (0.0, 1.0, 0.0) if self.axis == "across" else (1.0, 0.0, 0.0)

    def axis_world(self) -> np.ndarray:
        """(2, 3) two points on the rocking axis, at the board's ends."""
        cx, cy = self.centre_xy
        h = self.axis_height_m
        if self.axis == "across":
            return np.array([[cx, cy - self.width_m / 2, h], [cx, cy + self.width_m / 2, h]])
        return np.array([[cx - self.length_m / 2, cy, h], [cx + self.length_m / 2, cy, h]])

    def corners_world(self) -> np.ndarray:
        """(4, 3) the top surface's corners with the board level."""
        cx, cy = self.centre_xy
        hx, hy = self.length_m / 2, self.width_m / 2
        return np.array([[cx - hx, cy - hy, self.axis_height_m], [cx + hx, cy - hy, self.axis_height_m],
                         [cx + hx, cy + hy, self.axis_height_m], [cx - hx, cy + hy, self.axis_height_m]])


def board_geometry(rocker) -> BoardGeometry:
    """From a scenario's RockerSpec."""
    return BoardGeometry(centre_xy=(float(rocker.position[0]), float(rocker.position[1])), axis=rocker.axis,
                         axis_height_m=rocker.axis_height, length_m=rocker.length, width_m=rocker.width,
                         thickness_m=rocker.underside_depth_m, max_slope_rad=math.radians(rocker.max_slope_deg),
                         mass_kg=rocker.mass)


def add_rocker(spec: mujoco.MjSpec, board: BoardGeometry) -> None:
    """Add the board, its hinge and its contact surface to ``spec``."""
    cx, cy = board.centre_xy
    body = spec.worldbody.add_body(name=BOARD_BODY, pos=[cx, cy, board.axis_height_m])
    limit = math.degrees(board.max_slope_rad) if spec.compiler.degree else board.max_slope_rad  # spec's unit
    body.add_joint(name=BOARD_HINGE, type=mujoco.mjtJoint.mjJNT_HINGE, axis=list(board.hinge_axis),
                   range=[-limit, limit], limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                   damping=BOARD_HINGE_DAMPING)
    lx, ly, lz = board.length_m, board.width_m, board.thickness_m
    body.add_geom(name=BOARD_GEOM, type=mujoco.mjtGeom.mjGEOM_BOX, size=[lx / 2, ly / 2, lz / 2],
                  pos=[0.0, 0.0, -lz / 2], contype=0, conaffinity=1, condim=3, rgba=[0.75, 0.55, 0.3, 1.0],
                  density=0.0)  # the body's explicit inertial holds all the mass
    body.explicitinertial = True
    body.mass = board.mass_kg
    body.ipos = [0.0, 0.0, BOARD_COM_ABOVE_AXIS_M]
    m = board.mass_kg
    body.inertia = [m * (ly**2 + lz**2) / 12, m * (lx**2 + lz**2) / 12, m * (lx**2 + ly**2) / 12]


def add_step(spec: mujoco.MjSpec, height_m: float, edge_x_m: float, length_m: float | None) -> None:
    """A step of ``height_m`` at world x = ``edge_x_m``: up onto a platform, or down.

    A step down lowers the floor plane to ``height_m`` and raises a platform at z = 0
    under the start, so the robot always starts at z = 0.
    """
    def box(name: str, x0: float, x1: float, top: float, bottom: float) -> None:
        spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX,
                                size=[(x1 - x0) / 2, GROUND_HALF_WIDTH_M, (top - bottom) / 2],
                                pos=[(x0 + x1) / 2, 0.0, (top + bottom) / 2], contype=0, conaffinity=1,
                                condim=3, rgba=[0.45, 0.5, 0.55, 1.0])

    end = edge_x_m + (length_m if length_m is not None else GROUND_REACH_M)
    if height_m >= 0:
        box(STEP_GEOMS[0], edge_x_m, end, height_m, 0.0)
        return
    floor = next(g for g in spec.geoms if g.name == "floor")
    floor.pos = [0.0, 0.0, height_m]
    box(STEP_GEOMS[0], -GROUND_REACH_M, edge_x_m, 0.0, height_m)
    if length_m is not None:
        box(STEP_GEOMS[1], end, end + GROUND_REACH_M, 0.0, height_m)
