"""What the viewer draws into the scene besides the robot: the support polygon, the desired
CoM and the desired and measured CoP.

The controller's references live in its gravity-aligned frame G (``Diagnostics``); they are
placed in the world as the run log places them: relative to the support frame's origin,
the centre of the supporting sole corners, whose world position is the plant's (true)
corner positions. The measured CoP is the plant's (the centre of the true corner forces).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from compliant_walk.analysis.geometry import convex_hull_2d

EDGE_RADIUS_M = 0.004     # the support polygon's edges (capsules)
COM_RADIUS_M = 0.03       # the desired CoM (a sphere)
COP_RADIUS_M = 0.018      # each CoP (a flat disc)
COP_THICKNESS_M = 0.003
LIFT_M = 0.004            # marks on the ground sit this far above the support's mean height
POLYGON_RGBA = np.array([1.0, 0.85, 0.1, 0.9], dtype=np.float32)     # yellow
COM_RGBA = np.array([0.1, 0.8, 0.2, 0.8], dtype=np.float32)          # green
COP_DESIRED_RGBA = np.array([0.9, 0.15, 0.1, 0.9], dtype=np.float32)  # red
COP_MEASURED_RGBA = np.array([0.1, 0.35, 0.95, 0.9], dtype=np.float32)  # blue
_EYE = np.eye(3).ravel()


@dataclass(frozen=True)
class Marks:
    """World positions [m] of what is drawn: ``polygon`` (K, 3) the support polygon's vertices,
    counter-clockwise; ``com_desired``, ``cop_desired`` and ``cop_measured`` (3,), the last NaN
    without contact; ``ground_z`` the height the ground marks sit at."""

    polygon: np.ndarray
    com_desired: np.ndarray
    cop_desired: np.ndarray
    cop_measured: np.ndarray
    ground_z: float


def marks_of(diag, corners_world: np.ndarray, cop_measured: np.ndarray) -> Marks:
    """The marks of one control cycle: ``diag`` the controller's Diagnostics, ``corners_world``
    (8, 3) the plant's sole corners, ``cop_measured`` (3,) the plant's CoP."""
    supporting = np.asarray(diag.supporting_corners, dtype=bool)
    corners = np.asarray(corners_world, dtype=float)[supporting]
    origin_world = corners.mean(axis=0)
    ground_z = float(origin_world[2]) + LIFT_M
    hull = convex_hull_2d(corners[:, :2])
    polygon = np.column_stack([hull, np.full(len(hull), ground_z)])
    com = origin_world + np.asarray(diag.com_desired, dtype=float)
    cop = origin_world + np.asarray(diag.cop_desired, dtype=float)
    cop[2] = ground_z
    measured = np.array(cop_measured, dtype=float)
    if np.all(np.isfinite(measured)):
        measured[2] = ground_z
    return Marks(polygon=polygon, com_desired=com, cop_desired=cop, cop_measured=measured, ground_z=ground_z)


def _next(scene: mujoco.MjvScene) -> mujoco.MjvGeom | None:
    if scene.ngeom >= scene.maxgeom:
        return None
    scene.ngeom += 1
    return scene.geoms[scene.ngeom - 1]


def _capsule(scene: mujoco.MjvScene, a: np.ndarray, b: np.ndarray, rgba: np.ndarray) -> None:
    geom = _next(scene)
    if geom is not None:
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), _EYE, rgba)
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, EDGE_RADIUS_M, a, b)


def _blob(scene: mujoco.MjvScene, kind: int, size: np.ndarray, pos: np.ndarray, rgba: np.ndarray) -> None:
    geom = _next(scene) if np.all(np.isfinite(pos)) else None
    if geom is not None:
        mujoco.mjv_initGeom(geom, kind, size, pos, _EYE, rgba)


def draw_marks(scene: mujoco.MjvScene, marks: Marks) -> None:
    """Replace the geoms of ``scene`` (the viewer's user scene) with ``marks``: the polygon's
    edges, the desired CoM with a line down to a ring on the ground, and the two CoPs as discs."""
    scene.ngeom = 0
    poly = marks.polygon
    for i in range(len(poly) if len(poly) > 2 else len(poly) - 1):
        _capsule(scene, poly[i], poly[(i + 1) % len(poly)], POLYGON_RGBA)
    _blob(scene, mujoco.mjtGeom.mjGEOM_SPHERE, np.full(3, COM_RADIUS_M), marks.com_desired, COM_RGBA)
    foot = np.array([marks.com_desired[0], marks.com_desired[1], marks.ground_z])
    disc = np.array([COP_RADIUS_M, COP_RADIUS_M, COP_THICKNESS_M])
    if np.all(np.isfinite(marks.com_desired)):
        _capsule(scene, marks.com_desired, foot, COM_RGBA)
        _blob(scene, mujoco.mjtGeom.mjGEOM_CYLINDER, disc * [1.6, 1.6, 0.5], foot, COM_RGBA)
    _blob(scene, mujoco.mjtGeom.mjGEOM_CYLINDER, disc, marks.cop_desired, COP_DESIRED_RGBA)
    _blob(scene, mujoco.mjtGeom.mjGEOM_CYLINDER, disc, marks.cop_measured, COP_MEASURED_RGBA)
