"""The states the TSID peer replays (bench/tsid_peer.py): MuJoCo's free-joint state as
pinocchio's, and the (qpos, qvel, time) of a run log's rows, the base velocity differenced.

MuJoCo's qpos is (trunk position, quaternion w x y z, joints), its qvel (linear velocity of the
trunk origin in the world frame, angular velocity in the trunk frame, joints); pinocchio's q
has the quaternion x y z w, its v both velocities in the trunk (LOCAL) frame, so the linear
part is rotated by R^T.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np


def mujoco_to_pinocchio(q_mj: np.ndarray, v_mj: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo qpos (19) / qvel (18) to pinocchio q (19) / v (18); see the module docstring."""
    q_mj = np.asarray(q_mj, dtype=float)
    v_mj = np.asarray(v_mj, dtype=float)
    w, x, y, z = q_mj[3:7] / np.linalg.norm(q_mj[3:7])
    rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    q = np.concatenate([q_mj[:3], (x, y, z, w), q_mj[7:19]])
    v = np.concatenate([rot.T @ v_mj[:3], v_mj[3:6], v_mj[6:18]])
    return q, v


def log_states(log: dict[str, np.ndarray], rows: np.ndarray) -> Iterator[tuple[np.ndarray, np.ndarray, float]]:
    """MuJoCo (qpos (19), qvel (18), time [s]) of the given rows of a run log.

    The base velocity is central-differenced from ``base_pos`` [m] and ``base_quat`` (w, x, y,
    z): linear in the world frame, angular in the trunk frame (MuJoCo's free-joint convention).
    """
    pos = np.asarray(log["base_pos"], dtype=float)
    quat = np.asarray(log["base_quat"], dtype=float)
    t = np.asarray(log["time"], dtype=float)
    q_j = np.asarray(log["q"], dtype=float)
    qd_j = np.asarray(log["qd"], dtype=float)
    n = len(t)
    for i in rows:
        lo, hi = max(int(i) - 1, 0), min(int(i) + 1, n - 1)
        dt = t[hi] - t[lo]
        lin = (pos[hi] - pos[lo]) / dt if dt > 0 else np.zeros(3)
        ang = _body_rate(quat[lo], quat[hi], dt) if dt > 0 else np.zeros(3)
        qpos = np.concatenate([pos[i], quat[i], q_j[i]])
        qvel = np.concatenate([lin, ang, qd_j[i]])
        yield qpos, qvel, float(t[i])


def _body_rate(qa: np.ndarray, qb: np.ndarray, dt: float) -> np.ndarray:
    """Angular velocity [rad/s] in the body frame taking unit quaternion qa to qb in dt [s]."""
    wa, xa, ya, za = qa
    wb, xb, yb, zb = qb
    # conj(qa) * qb, the rotation from a to b in a's frame
    w = wa * wb + xa * xb + ya * yb + za * zb
    vec = np.array([wa * xb - xa * wb - ya * zb + za * yb,
                    wa * yb + xa * zb - ya * wb - za * xb,
                    wa * zb - xa * yb + ya * xb - za * wb])
    if w < 0:
        w, vec = -w, -vec
    s = np.linalg.norm(vec)
    angle = 2.0 * np.arctan2(s, w)
    return vec / s * angle / dt if s > 1e-12 else 2.0 * vec / dt
