"""The ground's height, from a scenario's terrain alone: the rough ground's heightfield (built
at build time from its seed, nothing downloaded) and the profile z(x, y) of every shape, for
the plant (which builds it) and for the figures (which draw it). The controller never sees it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from compliant_walk.scenarios.terrain import Placed, RoughSpec, TerrainSpec, placements

ROUGH_HALF_WIDTH_M = 1.5     # the heightfield's extent either side of y = 0
ROUGH_CELLS_PER_WAVELENGTH = 4
ROUGH_MAX_CELL_M = 0.2
ROUGH_WAVES = 16             # cosines summed into the field
ROUGH_WAVELENGTH_SPREAD = (0.7, 1.4)  # each wave's wavelength, as a factor on the typical one


@dataclass(frozen=True)
class Heightfield:
    """Heights on a regular grid: ``heights[i, j]`` [m] above the level ground at y = ``y[i]``,
    x = ``x[j]`` (world), the first row at the lowest y, as MuJoCo's hfield."""

    x: np.ndarray
    y: np.ndarray
    heights: np.ndarray

    def at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Heights at world points, bilinear between grid nodes, 0 off the grid [m]."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        dx, dy = self.x[1] - self.x[0], self.y[1] - self.y[0]
        u, v = (x - self.x[0]) / dx, (y - self.y[0]) / dy
        inside = (u >= 0) & (u <= len(self.x) - 1) & (v >= 0) & (v <= len(self.y) - 1)
        j = np.clip(np.floor(u).astype(int), 0, len(self.x) - 2)
        i = np.clip(np.floor(v).astype(int), 0, len(self.y) - 2)
        fu, fv = np.clip(u - j, 0, 1), np.clip(v - i, 0, 1)
        h = self.heights
        z = ((1 - fv) * ((1 - fu) * h[i, j] + fu * h[i, j + 1]) + fv * ((1 - fu) * h[i + 1, j] + fu * h[i + 1, j + 1]))
        return np.where(inside, z, 0.0)


def rough_field(rough: RoughSpec, x0: float) -> Heightfield:
    """The rough ground from world x ``x0`` over its extent: ``ROUGH_WAVES`` cosines of random
    direction, phase and wavelength (around ``rough.wavelength``), scaled so the largest
    |height| is ``rough.amplitude``, faded in and out over one wavelength at its ends."""
    length, lam = rough.extent_m, rough.wavelength
    cell = min(lam / ROUGH_CELLS_PER_WAVELENGTH, ROUGH_MAX_CELL_M)
    nx = int(math.ceil(length / cell)) + 1
    ny = int(math.ceil(2 * ROUGH_HALF_WIDTH_M / cell)) + 1
    x = x0 + np.linspace(0.0, length, nx)
    y = np.linspace(-ROUGH_HALF_WIDTH_M, ROUGH_HALF_WIDTH_M, ny)
    rng = np.random.default_rng(rough.seed)
    direction = rng.uniform(0.0, 2 * math.pi, ROUGH_WAVES)
    k = 2 * math.pi / (lam * rng.uniform(*ROUGH_WAVELENGTH_SPREAD, ROUGH_WAVES))
    phase = rng.uniform(0.0, 2 * math.pi, ROUGH_WAVES)
    xx, yy = np.meshgrid(x - x0, y)
    h = np.zeros_like(xx)
    for d, kk, p in zip(direction, k, phase, strict=True):
        h += np.cos(kk * (xx * math.cos(d) + yy * math.sin(d)) + p)
    h *= rough.amplitude / np.max(np.abs(h))
    s = np.clip(np.minimum(xx, length - xx) / lam, 0.0, 1.0)
    h *= s * s * (3 - 2 * s)  # smoothstep: 0 at the ends, 1 one wavelength in
    return Heightfield(x=x, y=y, heights=h)


def height_at(terrain: TerrainSpec, x: np.ndarray, y: np.ndarray | float = 0.0) -> np.ndarray:
    """The ground's height at world (x, y) [m]: the level ground, the shapes (a rocker board
    level), the rough ground's heightfield."""
    x = np.asarray(x, dtype=float)
    y = np.broadcast_to(np.asarray(y, dtype=float), x.shape)
    placed = placements(terrain)
    z = np.zeros_like(x)
    for p in placed:  # level ground after a shape, at its end height
        z = np.where(x >= p.x1, p.z1, z)
    for p in placed:
        inside = (x >= p.x0) & (x < p.x1)
        z = np.where(inside, _shape_height(p, x, y), z)
    return z


def _shape_height(p: Placed, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    seg = p.spec
    if seg.type == "ramp":
        return p.z0 + (x - p.x0) * math.tan(math.radians(seg.ramp.angle_deg))
    if seg.type == "stairs":
        k = np.floor((x - p.x0) / seg.stairs.run) + 1
        return p.z0 + np.minimum(k, seg.stairs.steps) * seg.stairs.rise
    if seg.type == "rough":
        return p.z0 + rough_field(seg.rough, p.x0).at(x, y)
    if seg.type == "rocker":
        return np.full_like(x, p.z0 + seg.rocker.axis_height)
    if seg.type == "step":
        return np.full_like(x, p.z0 + seg.step.height)
    return np.full_like(x, p.z0)


def lowest_height(terrain: TerrainSpec) -> float:
    """The lowest the ground goes [m] (0 or below)."""
    low = 0.0
    for p in placements(terrain):
        low = min(low, p.z0, p.z1)
        if p.spec.type == "rough":
            low = min(low, p.z0 - p.spec.rough.amplitude)
    return low


PROFILE_STEP_M = 0.005   # the logged profile's spacing along x
GRID_STEP_M = 0.02       # the logged top-view grid's spacing
PROFILE_MARGIN_M = 0.6   # the logged ground reaches this far beyond the footholds


def terrain_meta(terrain: TerrainSpec, footholds: np.ndarray) -> dict[str, np.ndarray]:
    """The ground's truth for the run log's figures (none on flat ground), over the walk's
    footholds (K, 3) [m] and a margin:

    * ``terrain_profile`` (P, 3) [m]: x, the height under the left footholds' line and under the right's;
    * ``terrain_heights`` (H, W) [m] on a grid, and ``terrain_heights_extent`` (4,): x0, x1, y0, y1 [m];
    * ``terrain_zones`` (Z, 4): each patch's x0, x1 [m], friction, solref time constant [s] (NaN: the plant's).
    """
    if terrain.is_flat:
        return {}
    plan = np.asarray(footholds, dtype=float)
    x0, x1 = float(plan[:, 0].min()) - PROFILE_MARGIN_M, float(plan[:, 0].max()) + PROFILE_MARGIN_M
    y_left = float(plan[plan[:, 1] > 0, 1].mean()) if np.any(plan[:, 1] > 0) else 0.1
    y_right = float(plan[plan[:, 1] < 0, 1].mean()) if np.any(plan[:, 1] < 0) else -0.1
    x = np.arange(x0, x1 + PROFILE_STEP_M / 2, PROFILE_STEP_M)
    profile = np.column_stack([x, height_at(terrain, x, y_left), height_at(terrain, x, y_right)])
    y0, y1 = float(plan[:, 1].min()) - PROFILE_MARGIN_M, float(plan[:, 1].max()) + PROFILE_MARGIN_M
    gx = np.arange(x0, x1 + GRID_STEP_M / 2, GRID_STEP_M)
    gy = np.arange(y0, y1 + GRID_STEP_M / 2, GRID_STEP_M)
    xx, yy = np.meshgrid(gx, gy)
    zones = [(z.position, z.position + z.length, z.friction, math.nan if z.stiffness is None else z.stiffness)
             for p in placements(terrain) if p.spec.type == "patches" for z in p.spec.patches.zones]
    return {"terrain_profile": profile, "terrain_heights": height_at(terrain, xx, yy),
            "terrain_heights_extent": np.array([gx[0], gx[-1], gy[0], gy[-1]]),
            "terrain_zones": np.array(zones, dtype=float).reshape(-1, 4)}
