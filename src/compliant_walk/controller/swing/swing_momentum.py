"""The swing leg's centroidal angular momentum rate, from the model and the planned joint motion.

The DCM law's linear inverted pendulum carries no angular momentum: it puts the CoP where the
CoM's acceleration alone asks. A swing leg that accelerates forward below the CoM needs a moment
about the CoM, k_dot, that the ground gives only if the CoP moves too (by -k_dot_y / f_z
forward and +k_dot_x / f_z to the left; the DCM law's ``moment``, dcm/dcm_regulator.py). Without it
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
from compliant_walk.robot import names, require_id, subtree_bodies
from compliant_walk.robot.frames import mat_of_quat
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
        bodies = subtree_bodies(model, root)
        if len(bodies) > MAX_BODIES:
            raise ValueError(f"the {names.SIDES[side]} leg has {len(bodies)} bodies; the swing momentum takes at "
                             f"most {MAX_BODIES}")
        c.n[side] = len(bodies)
        c.parent[side, :], c.joint[side, :] = -1, -1
        c.rot[side, :] = np.eye(3)
        for slot, b in enumerate(bodies):
            parent = int(model.body_parentid[b])
            c.parent[side, slot] = bodies.index(parent) if parent in bodies else -1
            c.pos[side, slot], c.rot[side, slot] = model.body_pos[b], mat_of_quat(model.body_quat[b])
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
            r = mat_of_quat(model.body_iquat[b])
            c.inertia[side, slot] = r @ np.diag(model.body_inertia[b]) @ r.T
    record.flags.writeable = False
    return record


@kernel("void(chain, i8, f8[:], f8[:, :], f8[:, :, :], f8[:, :])", writes=("com", "rot", "origin"),
        records={"chain": LEG_CHAIN})
def leg_pose(chain, side, q, com, rot, origin):
    """Forward kinematics of leg ``side``'s chain (:data:`LEG_CHAIN`) at the leg's joints ``q``
    (names.LEG, its hip yaw first) [rad], the trunk's frame fixed: each body's CoM into ``com``
    (MAX_BODIES, 3) [m] and its orientation into ``rot`` (MAX_BODIES, 3, 3), in the trunk frame;
    ``origin`` (MAX_BODIES, 3) receives the bodies' frames [m] (scratch: no allocation here)."""
    ch = chain[0]
    for s in range(ch.n[side]):
        p = ch.parent[side, s]
        body, pos = ch.rot[side, s], ch.pos[side, s]
        for i in range(3):  # x = x_parent + R_parent pos, R = R_parent R_body (the trunk's: identity)
            if p < 0:
                origin[s, i] = pos[i]
                for k in range(3):
                    rot[s, i, k] = body[i, k]
            else:
                origin[s, i] = origin[p, i] + rot[p, i, 0] * pos[0] + rot[p, i, 1] * pos[1] + rot[p, i, 2] * pos[2]
                for k in range(3):
                    rot[s, i, k] = rot[p, i, 0] * body[0, k] + rot[p, i, 1] * body[1, k] + rot[p, i, 2] * body[2, k]
        j = ch.joint[side, s]
        if j >= 0:  # the hinge H turns the body about its anchor a: x += R (a - H a), R = R H (mj_kinematics)
            c, si = np.cos(q[j]), np.sin(q[j])
            u0, u1, u2 = ch.axis[side, s, 0], ch.axis[side, s, 1], ch.axis[side, s, 2]
            a0, a1, a2 = ch.anchor[side, s, 0], ch.anchor[side, s, 1], ch.anchor[side, s, 2]
            v = 1.0 - c
            h00, h01, h02 = c + v * u0 * u0, v * u0 * u1 - si * u2, v * u0 * u2 + si * u1
            h10, h11, h12 = v * u1 * u0 + si * u2, c + v * u1 * u1, v * u1 * u2 - si * u0
            h20, h21, h22 = v * u2 * u0 - si * u1, v * u2 * u1 + si * u0, c + v * u2 * u2
            m0 = a0 - (h00 * a0 + h01 * a1 + h02 * a2)
            m1 = a1 - (h10 * a0 + h11 * a1 + h12 * a2)
            m2 = a2 - (h20 * a0 + h21 * a1 + h22 * a2)
            for i in range(3):
                r0, r1, r2 = rot[s, i, 0], rot[s, i, 1], rot[s, i, 2]
                origin[s, i] += r0 * m0 + r1 * m1 + r2 * m2
                rot[s, i, 0] = r0 * h00 + r1 * h10 + r2 * h20
                rot[s, i, 1] = r0 * h01 + r1 * h11 + r2 * h21
                rot[s, i, 2] = r0 * h02 + r1 * h12 + r2 * h22
        ipos = ch.ipos[side, s]
        for i in range(3):
            com[s, i] = origin[s, i] + rot[s, i, 0] * ipos[0] + rot[s, i, 1] * ipos[1] + rot[s, i, 2] * ipos[2]


@kernel("UniTuple(f8, 3)(f8[:, :], f8[:, :], f8)")
def _rate(later, earlier, h):
    """The angular rate [rad/s] that turns ``earlier`` into ``later`` in ``h`` [s] (in the frame of
    the rotations), from the skew part of later earlier^T (small angles)."""
    d21 = later[2, 0] * earlier[1, 0] + later[2, 1] * earlier[1, 1] + later[2, 2] * earlier[1, 2]
    d12 = later[1, 0] * earlier[2, 0] + later[1, 1] * earlier[2, 1] + later[1, 2] * earlier[2, 2]
    d02 = later[0, 0] * earlier[2, 0] + later[0, 1] * earlier[2, 1] + later[0, 2] * earlier[2, 2]
    d20 = later[2, 0] * earlier[0, 0] + later[2, 1] * earlier[0, 1] + later[2, 2] * earlier[0, 2]
    d10 = later[1, 0] * earlier[0, 0] + later[1, 1] * earlier[0, 1] + later[1, 2] * earlier[0, 2]
    d01 = later[0, 0] * earlier[1, 0] + later[0, 1] * earlier[1, 1] + later[0, 2] * earlier[1, 2]
    return 0.5 * (d21 - d12) / h, 0.5 * (d02 - d20) / h, 0.5 * (d10 - d01) / h


@kernel("UniTuple(f8, 3)(f8[:, :], f8[:, :], f8, f8, f8)")
def _turned_inertia_times(rot, inertia, v0, v1, v2):
    """R I R^T v: a body's inertia ``inertia`` (in its frame) turned by ``rot``, times v."""
    l0 = rot[0, 0] * v0 + rot[1, 0] * v1 + rot[2, 0] * v2
    l1 = rot[0, 1] * v0 + rot[1, 1] * v1 + rot[2, 1] * v2
    l2 = rot[0, 2] * v0 + rot[1, 2] * v1 + rot[2, 2] * v2
    t0 = inertia[0, 0] * l0 + inertia[0, 1] * l1 + inertia[0, 2] * l2
    t1 = inertia[1, 0] * l0 + inertia[1, 1] * l1 + inertia[1, 2] * l2
    t2 = inertia[2, 0] * l0 + inertia[2, 1] * l1 + inertia[2, 2] * l2
    return (rot[0, 0] * t0 + rot[0, 1] * t1 + rot[0, 2] * t2, rot[1, 0] * t0 + rot[1, 1] * t1 + rot[1, 2] * t2,
            rot[2, 0] * t0 + rot[2, 1] * t1 + rot[2, 2] * t2)


@kernel("void(chain, i8, f8[:, :], f8[:], f8, f8[:, :, :], f8[:, :, :, :], f8[:, :], f8[:])",
        writes=("coms", "rots", "origin", "out"), records={"chain": LEG_CHAIN})
def momentum_rate(chain, side, q_rows, com, period_s, coms, rots, origin, out):
    """Leg ``side``'s centroidal angular momentum rate k_dot [N m] into ``out`` (3,), in the trunk
    frame, the trunk held: ``q_rows`` (3, names.LEG) the leg's joints a period ``period_s`` [s] ahead,
    now and a period behind [rad]; ``com`` (3,) the robot's CoM in the trunk frame [m] (module doc).
    Scratch (no allocation here): ``coms`` (3, MAX_BODIES, 3) and ``rots`` (3, MAX_BODIES, 3, 3), the
    bodies' CoMs and orientations at each row, ``origin`` (MAX_BODIES, 3) their frames."""
    ch = chain[0]
    n, h = ch.n[side], period_s
    for row in range(3):
        leg_pose(chain, side, q_rows[row], coms[row], rots[row], origin)
    k0, k1, k2 = 0.0, 0.0, 0.0
    for s in range(n):
        m = ch.mass[side, s] / (h * h)
        r0, r1, r2 = coms[1, s, 0] - com[0], coms[1, s, 1] - com[1], coms[1, s, 2] - com[2]
        a0 = m * (coms[0, s, 0] - 2.0 * coms[1, s, 0] + coms[2, s, 0])
        a1 = m * (coms[0, s, 1] - 2.0 * coms[1, s, 1] + coms[2, s, 1])
        a2 = m * (coms[0, s, 2] - 2.0 * coms[1, s, 2] + coms[2, s, 2])
        k0 += r1 * a2 - r2 * a1
        k1 += r2 * a0 - r0 * a2
        k2 += r0 * a1 - r1 * a0
        p0, p1, p2 = _rate(rots[0, s], rots[1, s], h)  # the angular rate over each half step
        q0, q1, q2 = _rate(rots[1, s], rots[2, s], h)
        w0, w1, w2 = 0.5 * (p0 + q0), 0.5 * (p1 + q1), 0.5 * (p2 + q2)
        inertia = ch.inertia[side, s]
        i0, i1, i2 = _turned_inertia_times(rots[1, s], inertia, w0, w1, w2)  # I w and I alpha
        j0, j1, j2 = _turned_inertia_times(rots[1, s], inertia, (p0 - q0) / h, (p1 - q1) / h, (p2 - q2) / h)
        k0 += j0 + w1 * i2 - w2 * i1
        k1 += j1 + w2 * i0 - w0 * i2
        k2 += j2 + w0 * i1 - w1 * i0
    out[0], out[1], out[2] = k0, k1, k2
