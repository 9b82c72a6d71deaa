"""Each sole's four corners in its foot body's frame (the conventional one, robot/conventions.py):
from four corner sites, from a rectangle, or from a sole frame (a body or site on the sole
plane) with the length and width given or taken from the foot's collision geometry."""

from __future__ import annotations

import mujoco
import numpy as np

from compliant_walk.errors import ConfigError
from compliant_walk.robot.conventions import zero_pose
from compliant_walk.robot.import_fixes import MESH_EXTRA
from compliant_walk.robot.robot_names import CORNER_KINDS, LEG, SIDES

_SIGNS = {"front_left": (1, 1), "front_right": (1, -1), "back_right": (-1, -1), "back_left": (-1, 1)}
TILT_WARN_DEG = 5.0


def rectangle(centre: np.ndarray, length_m: float, width_m: float) -> np.ndarray:
    """(4, 3) corners of a rectangle about ``centre`` in a frame with x forward, order CORNER_KINDS."""
    hx, hy = 0.5 * length_m, 0.5 * width_m
    return np.array([[centre[0] + sx * hx, centre[1] + sy * hy, centre[2]]
                     for sx, sy in (_SIGNS[k] for k in CORNER_KINDS)])


def _rigid_bodies(model: mujoco.MjModel, foot: int) -> list[int]:
    """The foot and the bodies fixed to it (no joint on the way)."""
    out = []
    for b in range(model.nbody):
        a = b
        while a != foot and a > 0 and model.body_jntnum[a] == 0:
            a = int(model.body_parentid[a])
        if a == foot:
            out.append(b)
    return out


def _geom_points(model: mujoco.MjModel, data: mujoco.MjData, g: int) -> np.ndarray:
    """Points bounding geom ``g`` in the world (mesh vertices, box corners, ...)."""
    pos, rot = data.geom_xpos[g], data.geom_xmat[g].reshape(3, 3)
    kind, size = model.geom_type[g], model.geom_size[g]
    if kind == mujoco.mjtGeom.mjGEOM_MESH:
        m = int(model.geom_dataid[g])
        adr, num = model.mesh_vertadr[m], model.mesh_vertnum[m]
        local = model.mesh_vert[adr:adr + num]
    else:
        if kind == mujoco.mjtGeom.mjGEOM_BOX:
            half = size
        elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            half = np.full(3, size[0])
        elif kind in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
            half = np.array([size[0], size[0], size[1] + (size[0] if kind == mujoco.mjtGeom.mjGEOM_CAPSULE else 0.0)])
        elif kind == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
            half = size
        else:
            return np.zeros((0, 3))
        local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    return pos + local @ rot.T


def footprint(model: mujoco.MjModel, data: mujoco.MjData, foot: int) -> tuple[np.ndarray, np.ndarray, str]:
    """(min xy, max xy) [m] of the foot's collision geometry in the world (posed ``data``),
    and which geoms gave it ("collision" or "visual"); empty arrays when it has none."""
    bodies = set(_rigid_bodies(model, foot))
    for which, wanted in (("collision", True), ("visual", False)):
        pts = [_geom_points(model, data, g) for g in range(model.ngeom) if int(model.geom_bodyid[g]) in bodies
               and bool(model.geom_contype[g] or model.geom_conaffinity[g]) == wanted]
        pts = [p for p in pts if len(p)]
        if pts:
            allp = np.vstack(pts)
            return allp[:, :2].min(axis=0), allp[:, :2].max(axis=0), which
    return np.zeros(0), np.zeros(0), ""


def frame_corners(desc, model: mujoco.MjModel, legs: tuple[str, ...], notes: list[str]) -> list[np.ndarray]:
    """Each foot's (4, 3) corners in its body frame from the description's sole frames
    (``[sole] left``, ``right``), ``model`` posed at zero with the trunk level, x forward."""
    data = zero_pose(model)
    out = []
    for s, side in enumerate(SIDES):
        key = f"sole.{side}"
        name = desc.sole_frames[s]
        foot = int(model.jnt_bodyid[model.joint(legs[LEG * s + LEG - 1]).id])
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name) >= 0:
            sid = model.site(name).id
            origin, frame_rot, body = data.site_xpos[sid], data.site_xmat[sid].reshape(3, 3), int(model.site_bodyid[sid])
        elif mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) >= 0:
            bid = model.body(name).id
            origin, frame_rot, body = data.xpos[bid], data.xmat[bid].reshape(3, 3), bid
        else:
            raise ConfigError(f"no body or site named {name!r} (a frame on the {side} sole plane)", key=key,
                              source=desc.source)
        if body not in _rigid_bodies(model, foot):
            raise ConfigError(f"{name!r} is not fixed to the {side} foot body {model.body(foot).name!r}", key=key,
                              source=desc.source)
        tilt = np.degrees(np.arccos(min(1.0, abs(frame_rot[2, 2]))))
        if tilt > TILT_WARN_DEG:
            notes.append(f"warning: the {side} sole frame {name!r} is tilted {tilt:.0f} deg at the zero pose; "
                         "the sole plane is taken horizontal through its origin")
        if desc.sole is not None:
            centre = origin.copy()
            length, width = desc.sole.length_m, desc.sole.width_m
        else:
            lo, hi, which = footprint(model, data, foot)
            if not len(lo):
                raise ConfigError(f"the {side} foot has no geometry to measure the sole from (were its meshes dropped? "
                                  f"{MESH_EXTRA} converts them): give sole.length and sole.width [m]", key=key,
                                  source=desc.source)
            length, width = float(hi[0] - lo[0]), float(hi[1] - lo[1])
            centre = np.array([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), origin[2]])
            notes.append(f"{side} sole: {length:.3f} m x {width:.3f} m from the foot's {which} geometry, "
                         f"on the plane of {name!r}")
        world = rectangle(np.zeros(3), length, width) + centre
        rot_f, pos_f = data.xmat[foot].reshape(3, 3), data.xpos[foot]
        out.append((world - pos_f) @ rot_f)
    return out
