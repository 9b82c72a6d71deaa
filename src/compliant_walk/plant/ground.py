"""Ramps, stairs, rough ground, patches and courses built into the plant's MjSpec.

The ground is solid boxes (and, for rough ground, a heightfield) from a floor plane lowered
below its lowest point up to the surface, so a patch is the only thing a foot on it touches.
Level ground runs before the first shape (at z = 0), between shapes and after the last (at
the height it reached). The controller is never told about any of it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from compliant_walk.plant.ground_shape import lowest_height, rough_field
from compliant_walk.plant.terrain import (
    GROUND_HALF_WIDTH_M,
    GROUND_REACH_M,
    BoardGeometry,
    add_rocker,
    add_step,
    board_geometry,
)
from compliant_walk.scenarios.terrain import Placed, TerrainSpec, placements

FLOOR_DROP_M = 0.1           # the floor plane this far below the ground's lowest point
RAMP_DEPTH_M = 0.2           # a ramp's slab, below its surface
ZONE_PREFIX = "terrain_zone_"  # a patch's geom: its friction (and solref) are its own
OWN_SOLREF = "_own_solref"   # ... and this suffix: its solref too
GROUND_RGBA = (0.45, 0.5, 0.55, 1.0)
ZONE_RGBA = (0.35, 0.55, 0.8, 1.0)
ROUGH_RGBA = (0.5, 0.45, 0.38, 1.0)


def terrain_builder(terrain: TerrainSpec) -> tuple[Callable[[mujoco.MjSpec], None] | None, BoardGeometry | None]:
    """The plant-side builder of ``terrain`` (None: the shipped flat floor) and the rocker
    board's geometry where it has one (None otherwise)."""
    if terrain.is_flat:
        return None, None
    if terrain.type == "rocker":
        board = board_geometry(terrain.rocker)
        return (lambda spec: add_rocker(spec, board)), board
    if terrain.type == "step":
        step = terrain.step
        return (lambda spec: add_step(spec, step.height, step.position, step.length)), None
    board = next((replace(board_geometry(p.spec.rocker), axis_height_m=p.z0 + p.spec.rocker.axis_height)
                  for p in placements(terrain) if p.spec.type == "rocker"), None)
    return (lambda spec: build_ground(spec, terrain)), board


def build_ground(spec: mujoco.MjSpec, terrain: TerrainSpec) -> BoardGeometry | None:
    """Add ``terrain`` (a ramp, stairs, rough ground, patches or a course) to ``spec``; the
    board's geometry when it holds a rocker board, else None."""
    placed = placements(terrain)
    floor_z = lowest_height(terrain) - FLOOR_DROP_M
    floor = next(g for g in spec.geoms if g.name == "floor")
    floor.pos = [0.0, 0.0, floor_z]
    ground = _Ground(spec, floor_z)
    ground.box("terrain_start", -GROUND_REACH_M, placed[0].x0, 0.0)
    board = None
    for i, p in enumerate(placed):
        after = placed[i + 1].x0 if i + 1 < len(placed) else p.x1 + GROUND_REACH_M
        ground.box(f"terrain_{i}_level", p.x1, after, p.z1)
        board = ground.shape(i, p) or board
    return board


@dataclass
class _Ground:
    spec: mujoco.MjSpec
    floor_z: float

    def box(self, name: str, x0: float, x1: float, top: float, rgba=GROUND_RGBA, **kw) -> None:
        """A level slab from x0 to x1, its top at ``top``, down to the floor [m]."""
        if x1 <= x0:
            return
        self.spec.worldbody.add_geom(
            name=name, type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[(x1 - x0) / 2, GROUND_HALF_WIDTH_M, (top - self.floor_z) / 2],
            pos=[(x0 + x1) / 2, 0.0, (top + self.floor_z) / 2], contype=0, conaffinity=1, condim=3,
            rgba=list(rgba), **kw)

    def shape(self, i: int, p: Placed) -> BoardGeometry | None:
        seg, name = p.spec, f"terrain_{i}_{p.spec.type}"
        if seg.type == "ramp":
            self._ramp(name, p)
        elif seg.type == "stairs":
            st = seg.stairs
            for k in range(st.steps):
                self.box(f"{name}_{k}", p.x0 + k * st.run, p.x0 + (k + 1) * st.run, p.z0 + (k + 1) * st.rise)
        elif seg.type == "rough":
            self._rough(name, p)
        elif seg.type == "patches":
            self._patches(name, p)
        elif seg.type == "rocker":
            self.box(f"{name}_base", p.x0, p.x1, p.z0)
            board = replace(board_geometry(seg.rocker), axis_height_m=p.z0 + seg.rocker.axis_height)
            add_rocker(self.spec, board)
            return board
        return None

    def _ramp(self, name: str, p: Placed) -> None:
        theta = math.radians(p.spec.ramp.angle_deg)
        normal = np.array([-math.sin(theta), 0.0, math.cos(theta)])
        mid = np.array([(p.x0 + p.x1) / 2, 0.0, (p.z0 + p.z1) / 2])
        depth = RAMP_DEPTH_M + abs(p.z1 - p.z0)
        self.spec.worldbody.add_geom(
            name=name, type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[p.spec.ramp.length / 2, GROUND_HALF_WIDTH_M, depth / 2], pos=list(mid - normal * depth / 2),
            quat=[math.cos(-theta / 2), 0.0, math.sin(-theta / 2), 0.0],  # about y by -theta: x rises
            contype=0, conaffinity=1, condim=3, rgba=list(GROUND_RGBA))

    def _rough(self, name: str, p: Placed) -> None:
        field = rough_field(p.spec.rough, p.x0)
        h = field.heights
        low, high = float(h.min()), float(h.max())
        span = max(high - low, 1e-6)
        nrow, ncol = h.shape
        self.spec.add_hfield(name=name, nrow=nrow, ncol=ncol,
                             size=[(p.x1 - p.x0) / 2, float(field.y[-1]), span, p.z0 + low - self.floor_z],
                             userdata=((h - low) / span).ravel().tolist())
        self.spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname=name,
                                     pos=[(p.x0 + p.x1) / 2, 0.0, p.z0 + low], contype=0, conaffinity=1,
                                     condim=3, rgba=list(ROUGH_RGBA))

    def _patches(self, name: str, p: Placed) -> None:
        x = p.x0
        for k, zone in enumerate(p.spec.patches.zones):
            self.box(f"{name}_gap_{k}", x, zone.position, p.z0)
            own = {} if zone.stiffness is None else {"solref": [zone.stiffness, 1.0]}
            self.box(f"{ZONE_PREFIX}{name}_{k}" + (OWN_SOLREF if own else ""), zone.position,
                     zone.position + zone.length, p.z0, rgba=ZONE_RGBA, priority=1,
                     friction=[zone.friction, 0.005, 0.0001], **own)
            x = zone.position + zone.length


@dataclass(frozen=True)
class OwnContact:
    """The patches' own friction and solref, kept while the plant sets every geom's
    (build.py) and put back after."""

    friction_ids: np.ndarray
    friction: np.ndarray
    solref_ids: np.ndarray
    solref: np.ndarray

    @classmethod
    def of(cls, model: mujoco.MjModel) -> OwnContact:
        names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(model.ngeom)]
        zones = np.array([g for g, n in enumerate(names) if n.startswith(ZONE_PREFIX)], dtype=int)
        stiff = np.array([g for g in zones if names[g].endswith(OWN_SOLREF)], dtype=int)
        return cls(zones, model.geom_friction[zones, 0].copy(), stiff, model.geom_solref[stiff].copy())

    def restore(self, model: mujoco.MjModel) -> None:
        model.geom_friction[self.friction_ids, 0] = self.friction
        model.geom_solref[self.solref_ids] = self.solref
