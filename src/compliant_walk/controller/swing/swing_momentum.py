"""The swing leg's centroidal angular momentum rate, from the model and the planned joint motion.

The DCM law's linear inverted pendulum carries no angular momentum: it puts the CoP where the
CoM's acceleration alone asks. A swing leg that accelerates forward below the CoM needs a moment
about the CoM, k_dot, that the ground gives only if the CoP moves too (by -k_dot_y / f_z
forward and +k_dot_x / f_z to the left; dcm/dcm_regulator.py's ``swing_momentum``). Without it
the swing hip's reaction pitches the trunk, and the trunk's PD moves the CoP after it, late.

Each link of the swing leg is placed by the leg's forward kinematics at the planned joints a
control period before, at and after now (swing_cycle.planned_joints), with the trunk held:

    k_dot = sum_i m_i (r_i - c) x a_i + I_i alpha_i + omega_i x I_i omega_i

with r_i the link's CoM, c the robot's CoM, a_i = (r_i(t + h) - 2 r_i(t) + r_i(t - h)) / h^2 and
the link's angular rates from its orientations the same way. The trunk's own acceleration
drops out: it moves every body alike, and sum_i m_i (r_i - c) = 0 over the whole robot. The chain
(each body's offset, joint axis, mass and inertia) comes from the controller's MjModel at
construction (:func:`leg_chain`), so it is any biped's; tests/test_swing_momentum.py checks the
rate against MuJoCo's own angular momentum (mj_subtreeVel) differenced in time.
"""

from __future__ import annotations

import mujoco
import numpy as np

from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import new_record, record_dtype
from compliant_walk.robot import names, require_id
from compliant_walk.robot.robot_names import RobotNames

MAX_BODIES = 8  # bodies of one leg's chain, its hip's first (TaeMu: 6)
# both legs' chains (kernels/records.py), fixed at construction (:func:`new_chain`)
LEG_CHAIN = record_dtype(
    ("n", "i8", 2),                            # bodies in each leg's chain
    ("parent", "i8", (2, MAX_BODIES)),         # each body's parent's slot (-1: the trunk)
    ("joint", "i8", (2, MAX_BODIES)),          # the hinge that turns it: its slot among the leg's names.LEG (-1: welded)
    ("pos", "f8", (2, MAX_BODIES, 3)),         # its offset in the parent [m]
    ("rot", "f8", (2, MAX_BODIES, 3, 3)),      # its rotation in the parent
    ("anchor", "f8", (2, MAX_BODIES, 3)),      # the hinge's anchor in the body [m]
    ("axis", "f8", (2, MAX_BODIES, 3)),        # its unit axis in the body
    ("mass", "f8", (2, MAX_BODIES)),           # [kg]
    ("ipos", "f8", (2, MAX_BODIES, 3)),        # its CoM in the body [m]
    ("inertia", "f8", (2, MAX_BODIES, 3, 3)),  # its inertia about the CoM, in the body [kg m^2]
)


def new_chain(model: mujoco.MjModel, robot: RobotNames) -> np.recarray:
    """Both legs' chains of ``model`` as a :data:`LEG_CHAIN` record: for each leg every body under
    its hip joint's body, parents first.

    Raises:
        ValueError: a body of a leg with more than one joint, a joint not a hinge or not one of
            the robot's leg joints, or more than MAX_BODIES bodies in a leg.
    """
    record = new_record(LEG_CHAIN)
    c = record[0]
    for side in range(2):
        joints = [require_id(model, mujoco.mjtObj.mjOBJ_JOINT, j)
                  for j in robot.joints[names.LEG * side:names.LEG * side + names.LEG]]
        root = int(model.jnt_bodyid[joints[0]])
        bodies = [b for b in range(model.nbody) if _under(model, b, root)]
        if len(bodies) > MAX_BODIES:
            raise ValueError(f"the {names.SIDES[side]} leg has {len(bodies)} bodies; the swing momentum takes at "
                             f"most {MAX_BODIES}")
        c.n[side] = len(bodies)
        c.parent[side, :], c.joint[side, :] = -1, -1
        c.rot[side, :] = np.eye(3)
        for slot, b in enumerate(bodies):
            parent = int(model.body_parentid[b])
            c.parent[side, slot] = bodies.index(parent) if parent in bodies else -1
            c.pos[side, slot], c.rot[side, slot] = model.body_pos[b], _matrix(model.body_quat[b])
            n, first = int(model.body_jntnum[b]), int(model.body_jntadr[b])
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b)
            if n > 1 or (n == 1 and model.jnt_type[first] != mujoco.mjtJoint.mjJNT_HINGE):
                raise ValueError(f"leg body {name!r}: the swing momentum takes one hinge per body")
            if n == 1:
                if first not in joints:
                    raise ValueError(f"leg body {name!r}: its joint is not one of the robot's leg joints "
                                     f"{robot.joints[names.LEG * side:names.LEG * side + names.LEG]}")
                c.joint[side, slot] = joints.index(first)
                c.anchor[side, slot], c.axis[side, slot] = model.jnt_pos[first], model.jnt_axis[first]
            c.mass[side, slot], c.ipos[side, slot] = model.body_mass[b], model.body_ipos[b]
            r = _matrix(model.body_iquat[b])
            c.inertia[side, slot] = r @ np.diag(model.body_inertia[b]) @ r.T
    record.flags.writeable = False
    return record


def _under(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return False


def _matrix(quat: np.ndarray) -> np.ndarray:
    m = np.empty(9)
    mujoco.mju_quat2Mat(m, np.asarray(quat, dtype=float))
    return m.reshape(3, 3)


@kernel("void(chain, i8, f8[:], f8[:, :], f8[:, :, :])", writes=("com", "rot"), records={"chain": LEG_CHAIN})
def leg_pose(chain, side, q, com, rot):
    """Forward kinematics of leg ``side``'s chain (:data:`LEG_CHAIN`) at the leg's joints ``q``
    (names.LEG, its hip yaw first) [rad], the trunk's frame fixed: each body's CoM into ``com``
    (MAX_BODIES, 3) [m] and its orientation into ``rot`` (MAX_BODIES, 3, 3), in the trunk frame."""
    ch = chain[0]
    origin = np.empty((MAX_BODIES, 3))
    parent_rot = np.empty((3, 3))
    parent_pos = np.empty(3)
    hinge = np.empty((3, 3))
    moved = np.empty(3)
    for s in range(ch.n[side]):
        p = ch.parent[side, s]
        for i in range(3):
            parent_pos[i] = 0.0 if p < 0 else origin[p, i]
            for k in range(3):
                parent_rot[i, k] = (1.0 if i == k else 0.0) if p < 0 else rot[p, i, k]
        body_rot = ch.rot[side, s]
        for i in range(3):  # x = x_parent + R_parent pos, R = R_parent R_body
            origin[s, i] = parent_pos[i]
            for k in range(3):
                origin[s, i] += parent_rot[i, k] * ch.pos[side, s, k]
                rot[s, i, k] = parent_rot[i, 0] * body_rot[0, k] + parent_rot[i, 1] * body_rot[1, k] \
                    + parent_rot[i, 2] * body_rot[2, k]
        j = ch.joint[side, s]
        if j >= 0:  # the hinge turns the body about its anchor a: x += R (a - H a), R = R H (mj_kinematics)
            c, si = np.cos(q[j]), np.sin(q[j])
            u, a = ch.axis[side, s], ch.anchor[side, s]
            for i in range(3):
                for k in range(3):
                    hinge[i, k] = (c if i == k else 0.0) + (1.0 - c) * u[i] * u[k]
            hinge[0, 1] -= si * u[2]
            hinge[0, 2] += si * u[1]
            hinge[1, 0] += si * u[2]
            hinge[1, 2] -= si * u[0]
            hinge[2, 0] -= si * u[1]
            hinge[2, 1] += si * u[0]
            for i in range(3):
                moved[i] = a[i] - (hinge[i, 0] * a[0] + hinge[i, 1] * a[1] + hinge[i, 2] * a[2])
            for i in range(3):
                origin[s, i] += rot[s, i, 0] * moved[0] + rot[s, i, 1] * moved[1] + rot[s, i, 2] * moved[2]
            for i in range(3):
                r0, r1, r2 = rot[s, i, 0], rot[s, i, 1], rot[s, i, 2]
                for k in range(3):
                    rot[s, i, k] = r0 * hinge[0, k] + r1 * hinge[1, k] + r2 * hinge[2, k]
        ipos = ch.ipos[side, s]
        for i in range(3):
            com[s, i] = origin[s, i] + rot[s, i, 0] * ipos[0] + rot[s, i, 1] * ipos[1] + rot[s, i, 2] * ipos[2]


@kernel("void(f8[:, :], f8[:, :], f8, f8[:])", writes=("w",))
def _rate(later, earlier, h, w):
    """The angular rate [rad/s] that turns ``earlier`` into ``later`` in ``h`` [s] (frame of the
    rotations), from the skew part of later earlier^T (small angles)."""
    d = np.empty((3, 3))
    for i in range(3):
        for k in range(3):
            d[i, k] = later[i, 0] * earlier[k, 0] + later[i, 1] * earlier[k, 1] + later[i, 2] * earlier[k, 2]
    w[0] = 0.5 * (d[2, 1] - d[1, 2]) / h
    w[1] = 0.5 * (d[0, 2] - d[2, 0]) / h
    w[2] = 0.5 * (d[1, 0] - d[0, 1]) / h


@kernel("void(f8[:, :], f8[:, :], f8[:], f8[:])", writes=("out",))
def _world_inertia_times(rot, inertia, v, out):
    """R I R^T v into ``out``."""
    local = np.empty(3)
    for k in range(3):
        local[k] = rot[0, k] * v[0] + rot[1, k] * v[1] + rot[2, k] * v[2]
    turned = np.empty(3)
    for i in range(3):
        turned[i] = inertia[i, 0] * local[0] + inertia[i, 1] * local[1] + inertia[i, 2] * local[2]
    for i in range(3):
        out[i] = rot[i, 0] * turned[0] + rot[i, 1] * turned[1] + rot[i, 2] * turned[2]


@kernel("void(chain, i8, f8[:, :], f8[:], f8, f8[:])", writes=("out",), records={"chain": LEG_CHAIN})
def momentum_rate(chain, side, q_rows, com, period_s, out):
    """Leg ``side``'s centroidal angular momentum rate k_dot [N m] into ``out`` (3,), in the trunk
    frame, the trunk held: ``q_rows`` (3, names.LEG) the leg's joints a period ``period_s`` [s] ahead,
    now and a period behind [rad]; ``com`` (3,) the robot's CoM in the trunk frame [m] (module doc)."""
    ch = chain[0]
    n, h = ch.n[side], period_s
    coms = np.empty((3, MAX_BODIES, 3))
    rots = np.empty((3, MAX_BODIES, 3, 3))
    for row in range(3):
        leg_pose(chain, side, q_rows[row], coms[row], rots[row])
    for i in range(3):
        out[i] = 0.0
    w_ahead, w_behind, w, alpha, iw, ia = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    for s in range(n):
        m = ch.mass[side, s]
        r, a = np.empty(3), np.empty(3)
        for i in range(3):
            r[i] = coms[1, s, i] - com[i]
            a[i] = m * (coms[0, s, i] - 2.0 * coms[1, s, i] + coms[2, s, i]) / (h * h)
        out[0] += r[1] * a[2] - r[2] * a[1]
        out[1] += r[2] * a[0] - r[0] * a[2]
        out[2] += r[0] * a[1] - r[1] * a[0]
        _rate(rots[0, s], rots[1, s], h, w_ahead)  # the angular rate over each half step, in the trunk frame
        _rate(rots[1, s], rots[2, s], h, w_behind)
        for i in range(3):
            w[i] = 0.5 * (w_ahead[i] + w_behind[i])
            alpha[i] = (w_ahead[i] - w_behind[i]) / h
        _world_inertia_times(rots[1, s], ch.inertia[side, s], w, iw)  # I w and I alpha, I = R I_body R^T
        _world_inertia_times(rots[1, s], ch.inertia[side, s], alpha, ia)
        out[0] += ia[0] + w[1] * iw[2] - w[2] * iw[1]
        out[1] += ia[1] + w[2] * iw[0] - w[0] * iw[2]
        out[2] += ia[2] + w[0] * iw[1] - w[1] * iw[0]
