"""Planar geometry of support polygons: convex hulls and signed distances, numpy only.

A support polygon is the convex hull of the horizontal positions of the supporting sole
corners. Distances are in the unit of the coordinates (m in this package); the signed
distance is positive inside the hull (distance to its boundary) and negative outside
(minus the distance to the hull).
"""

from __future__ import annotations

import itertools

import numpy as np

_EPS = 1e-12
_TOL = 1e-9  # m: a point this close to an edge's line counts as on it
_CHUNK = 2048  # query points per vectorised batch


def convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """Convex hull of planar points (Andrew's monotone chain).

    Args:
        points: (M, 2) coordinates [m].

    Returns:
        (H, 2) hull vertices in counter-clockwise order, without repeated points and
        without collinear boundary points (H <= M; H < 3 for degenerate input).
    """
    pts = np.unique(np.asarray(points, dtype=float).reshape(-1, 2), axis=0)
    if len(pts) < 3:
        return pts

    def cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
        return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))

    def chain(seq: np.ndarray) -> list[np.ndarray]:
        out: list[np.ndarray] = []
        for p in seq:
            while len(out) >= 2 and cross(out[-2], out[-1], p) <= _EPS:
                out.pop()
            out.append(p)
        return out

    lower, upper = chain(pts), chain(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def signed_distances_to_hulls(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Signed distance of each point to the convex hull of its own point set, vectorised.

    Every pair of points whose line has all other points on one side is a hull edge
    (interior and repeated points simply never form one), so no hull needs building.

    Args:
        points: (N, 2) query points [m].
        vertices: (N, M, 2) the point set of each hull [m], M >= 1, in any order; may
            contain interior points.

    Returns:
        (N,) signed distances [m]: positive inside, negative outside, 0 on the boundary.
        A degenerate (zero-area) set gives at most 0 (only points on it reach 0).
    """
    c = np.asarray(points, dtype=float).reshape(-1, 2)
    v = np.asarray(vertices, dtype=float).reshape(len(c), -1, 2)
    if len(c) > _CHUNK:  # bound the (chunk, pairs, M, 2) temporaries
        return np.concatenate(
            [signed_distances_to_hulls(c[i : i + _CHUNK], v[i : i + _CHUNK]) for i in range(0, len(c), _CHUNK)]
        )
    m = v.shape[1]
    if m == 1:
        return -np.linalg.norm(c - v[:, 0], axis=1)
    pairs = np.array(list(itertools.combinations(range(m), 2)))
    a = v[:, pairs[:, 0]]  # (N, P, 2)
    d = v[:, pairs[:, 1]] - a
    length = np.linalg.norm(d, axis=2)  # (N, P)
    valid = length > _EPS
    safe = np.where(valid, length, 1.0)
    normal = np.stack((d[..., 1], -d[..., 0]), axis=2) / safe[..., None]
    side = np.einsum("npk,npmk->npm", normal, v[:, None, :, :] - a[:, :, None, :])
    all_le = valid & np.all(side <= _TOL, axis=2)  # normal points out of the hull
    all_ge = valid & np.all(side >= -_TOL, axis=2)  # -normal points out of the hull
    rel = c[:, None, :] - a  # (N, P, 2)
    slack = -np.einsum("npk,npk->np", normal, rel)  # >0 on the hull side when all_le
    inf = np.inf
    inside_dist = np.minimum(
        np.where(all_le, slack, inf).min(axis=1),
        np.where(all_ge, -slack, inf).min(axis=1),
    )
    t = np.clip(np.einsum("npk,npk->np", rel, d) / (safe**2), 0.0, 1.0)
    seg_dist = np.linalg.norm(rel - t[..., None] * d, axis=2)
    edge = all_le | all_ge
    outside_dist = np.where(edge, seg_dist, inf).min(axis=1)
    no_edge = ~edge.any(axis=1)  # all points coincide
    outside_dist = np.where(no_edge, np.linalg.norm(c - v[:, 0], axis=1), outside_dist)
    inside = np.isfinite(inside_dist) & (inside_dist >= 0.0) & ~no_edge
    return np.where(inside, inside_dist, -outside_dist)


def signed_distance_to_hull(point: np.ndarray, vertices: np.ndarray) -> float:
    """Signed distance of one point to the convex hull of a point set.

    Args:
        point: (2,) query point [m].
        vertices: (M, 2) points spanning the hull, any order [m].

    Returns:
        Distance [m] to the hull boundary, positive inside, negative outside.
    """
    v = np.asarray(vertices, dtype=float).reshape(1, -1, 2)
    return float(signed_distances_to_hulls(np.asarray(point, dtype=float).reshape(1, 2), v)[0])
