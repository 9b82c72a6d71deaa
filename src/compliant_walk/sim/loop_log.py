"""Writing the closed loop's run log, one control cycle at a time, cheaply.

A cycle costs one copy per source array (the controller's outputs, a snapshot of the plant
after the physics step), written in place into the log's current chunk (``RunLog.window``): no row dict, and no
arithmetic. What the log derives from several sources (the true CoP, the support origin,
the controller's values in its support frame S) is staged in float64 and derived a block
of rows at a time with the same numpy operations as row by row, so bit for bit the same
values: a stacked ``np.matmul`` runs the same inner product per row as the 1-D one.
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.interface.enums import Support
from compliant_walk.controller.swing.ground_estimate import FIELDS as GROUND_FIELDS
from compliant_walk.controller.swing.ground_estimate import GroundEstimate
from compliant_walk.plant.plant import TRUTH_COM, TRUTH_CORNERS, TRUTH_FORCE, MujocoPlant
from compliant_walk.sim.run_log import RunLog

BLOCK_ROWS = 500  # rows staged before their derived fields are computed (1 s of a 2 ms loop)
ONES8_COLUMN = np.ones((8, 1))

# staged per row, float64 unless said: the controller's diagnostics, inputs of derived fields
STAGED: dict[str, tuple[tuple[int, ...], type]] = {
    "supporting": ((8,), np.bool_),
    "corners_g": ((8, 3), np.float64),
    "com_desired_g": ((3,), np.float64),
    "com_estimated_g": ((3,), np.float64),
    "cop_from_com": ((3,), np.float64),
}
# each row's numbers, in LoopLog.numbers: then the controller's block_ns
NUMBERS = ("time", "support", "step_index", "controller_time_us", "physics_step_ns", "controller_mode", "sensor_fault")


class LoopLog:
    """Fills ``log`` with one call per control cycle, :meth:`after_step`, which completes a
    row: the controller's output and diagnostics, and a snapshot of the plant after the
    physics step. A snapshot ends the row whose step it was (joint angles and velocities,
    applied torques) and begins the next (the true state at its reading); the first is
    taken here, so create a LoopLog right before the loop. :meth:`flush` derives the staged
    rows' remaining fields and counts them in ``log.rows``; call it once the loop ends,
    however it ends. A row interrupted halfway is never counted."""

    def __init__(self, log: RunLog, plant: MujocoPlant, controller: CompliantWalkController, substeps: int):
        self.log, self.plant, self.controller, self.substeps = log, plant, controller, substeps
        self.cols, self.base = log.window(BLOCK_ROWS)  # row r of the log is row r - base of cols
        self.stage = {k: np.zeros((BLOCK_ROWS, *shape), dtype=dt) for k, (shape, dt) in STAGED.items()}
        self.rows = log.rows  # complete rows; from log.rows on, staged and not yet derived
        self.numbers: list[tuple] = []  # of the staged rows: NUMBERS, then the controller's block_ns
        # a snapshot copies live views: MjData's arrays are views of buffers that live as long
        # as it does, so these always show the current state
        d = plant.data
        # a robot whose joint order is not the model's (e.g. a pitch-roll-yaw hip listed as yaw, roll,
        # pitch) is read through the span its joints fill and put in order when rows are derived
        joint_qpos, self.q_order = _span(plant.joint_qpos)
        joint_dofs, self.qd_order = _span(plant.joint_dofs)
        self.qpos_now = _live(d.qpos, _joined(slice(0, 7), joint_qpos))  # trunk pose, joint angles
        self.qvel_now = _live(d.qvel, joint_dofs)
        self.truth_now = _live(d.sensordata, plant.truth_at)  # cut by plant.TRUTH_*
        self.tau_now = _live(d.actuator_force, plant.motors)  # the applied torques
        now = {"qpos": self.qpos_now, "qvel": self.qvel_now, "truth": self.truth_now, "tau": self.tau_now}
        # snapshot j + 1 is the one after row j's step; 0 the one before the block's first row
        self.snapshots = {k: np.zeros((BLOCK_ROWS + 1, v.size)) for k, v in now.items()}
        for k, v in now.items():
            self.snapshots[k][0] = v
        self.board, self.uneven = "board_angle_deg" in self.cols, "sole_rpy_deg" in self.cols
        self.ground = GroundEstimate()  # the controller's kinematics' ground under each foot (uneven ground only)
        if self.uneven:  # the true foot rotations, turned into roll, pitch, yaw a block at a time; the
            # desired corner forces in float64, for the ground estimate, also made a block at a time
            self.feet_now = [_live(d.xmat, slice(i, i + 1)) for i in plant.foot_ids]  # plant.foot_rotations
            self.stage["foot_rot"] = np.zeros((BLOCK_ROWS, 2, 9))
            self.stage["corner_force_desired"] = np.zeros((BLOCK_ROWS, 8))
        self.dcm = controller.dcm if "dcm_desired" in self.cols else None
        if self.dcm is not None:  # the dynamic gait's DCM, in G, derived into S a block at a time
            self.stage.update({k: np.zeros((BLOCK_ROWS, 3)) for k in ("dcm_desired_g", "dcm_estimated_g")})

    def after_step(self, time_s: float, torque: np.ndarray, elapsed_us: float) -> None:
        """Complete the row of this cycle (``time_s``: its reading's)."""
        i, stage, snap, controller = self.rows, self.stage, self.snapshots, self.controller
        diag = controller.diag
        j = i - self.log.rows
        if j == 0:  # a block's first row: the arrays that hold the whole block
            self.cols, self.base = self.log.window(BLOCK_ROWS)
        c, r = self.cols, i - self.base
        stage["supporting"][j] = diag.supporting_corners
        stage["corners_g"][j] = diag.corners_g
        stage["com_desired_g"][j] = diag.com_desired_g
        stage["com_estimated_g"][j] = diag.com_estimated_g
        stage["cop_from_com"][j] = diag.cop_from_com
        c["corner_force_desired"][r] = diag.corner_force_desired
        c["tau_desired"][r] = torque
        c["com_odometry"][r] = controller.odometry.com
        snap["qpos"][j + 1] = self.qpos_now
        snap["qvel"][j + 1] = self.qvel_now
        snap["truth"][j + 1] = self.truth_now
        snap["tau"][j + 1] = self.tau_now
        # numbers are immutable: kept as they are, turned into arrays a block at a time
        self.numbers.append((time_s, diag.support, diag.step, elapsed_us, self.plant.last_step_ns, controller.mode,
                             controller.reading_fault, *controller.block_ns))
        if self.board:
            c["board_angle_deg"][r] = self.plant.board_angle_deg()
        if self.uneven:
            rot = stage["foot_rot"][j]
            rot[0], rot[1] = self.feet_now[0][0], self.feet_now[1][0]
            stage["corner_force_desired"][j] = diag.corner_force_desired
        if self.dcm is not None:
            stage["dcm_desired_g"][j] = self.dcm.dcm_desired()
            stage["dcm_estimated_g"][j] = self.dcm.dcm_estimated()
        self.rows = i + 1
        if j + 1 == BLOCK_ROWS:
            self.flush()

    def flush(self) -> None:
        """Derive the staged rows' remaining fields and count them in ``log.rows``."""
        start, end = self.log.rows, self.rows
        k = end - start
        if k:
            numbers = np.array(self.numbers[:k], dtype=np.float64)  # exact: integers below 2**53
            staged = {key: v[:k] for key, v in self.stage.items()}
            shots = {key: v[:k + 1] for key, v in self.snapshots.items()}
            rows = slice(start - self.base, end - self.base)
            _derive(self.cols, rows, staged, shots, numbers, self.substeps, (self.q_order, self.qd_order))
            if "foot_rot" in staged:
                self.cols["sole_rpy_deg"][rows] = _rpy_deg(staged["foot_rot"].reshape(k, 2, 3, 3))
                self.cols["ground_estimate"][rows] = _ground_rows(self.ground, numbers[:, 0], numbers[:, 1],
                                                                  staged["corners_g"], staged["corner_force_desired"])
            self.log.rows = end
            self.numbers.clear()
            for v in self.snapshots.values():  # the next block's first row starts from the last snapshot
                v[0] = v[k]


def _joined(first: slice, second: slice | np.ndarray) -> slice | np.ndarray:
    """One slice for two adjacent slices (``second`` as it is otherwise, for _live to refuse)."""
    return slice(first.start, second.stop) if isinstance(second, slice) and second.start == first.stop else second


def _span(index: slice | np.ndarray) -> tuple[slice | np.ndarray, np.ndarray | None]:
    """``index`` as (the slice it fills, the order within it), or (slice, None) when it is one."""
    if isinstance(index, slice):
        return index, None
    start, stop = int(np.min(index)), int(np.max(index)) + 1
    if stop - start != len(index) or len(set(index.tolist())) != len(index):
        return index, None  # not a permutation of a span: _live refuses it
    return slice(start, stop), np.asarray(index) - start


def _live(array: np.ndarray, index: slice | np.ndarray) -> np.ndarray:
    """``array[index]`` as a view, which follows ``array``: ``index`` must be a slice."""
    if not isinstance(index, slice):
        raise ValueError(f"the plant's model does not hold these {len(index)} values side by side: {index}")
    return array[index]


def _derive(c: dict[str, np.ndarray], rows: slice, s: dict[str, np.ndarray], snap: dict[str, np.ndarray],
            numbers: np.ndarray, substeps: int, orders: tuple = (None, None)) -> None:
    """Fields of ``rows`` from the staged ``s``, the ``snap`` shots (one more than rows) and
    ``numbers``: what ``Diagnostics`` and ``MujocoPlant.truth`` compute for one row, e.g.
    ``force @ corners / total`` becomes a stacked matmul."""
    for k, name in enumerate(NUMBERS[:4]):
        c[name][rows] = numbers[:, k]
    c["physics_step_us"][rows] = numbers[:, 4] * 1e-3 / substeps
    c["controller_mode"][rows] = numbers[:, 5]
    c["sensor_fault"][rows] = numbers[:, 6]
    c["controller_block_us"][rows] = numbers[:, len(NUMBERS):] * 1e-3
    qpos = snap["qpos"]
    c["base_pos"][rows], c["base_quat"][rows] = qpos[:-1, :3], qpos[:-1, 3:7]  # at the reading
    q, qd = qpos[1:, 7:], snap["qvel"][1:]
    if orders[0] is not None:
        q, qd = q[:, orders[0]], qd[:, orders[1]]
    c["q"][rows], c["qd"][rows], c["tau_applied"][rows] = q, qd, snap["tau"][1:]  # after the step
    truth = snap["truth"][:-1]
    force = np.ascontiguousarray(truth[:, TRUTH_FORCE])
    corners = np.ascontiguousarray(truth[:, TRUTH_CORNERS]).reshape(-1, 8, 3)
    c["corner_force_true"][rows] = force
    c["com_true_world"][rows] = truth[:, TRUTH_COM]
    c["corner_pos_world"][rows] = corners
    total = np.matmul(force[:, None, :], ONES8_COLUMN)[:, 0]        # float(force @ ONES8)
    c["cop_true_world"][rows] = _divide(np.matmul(force[:, None, :], corners)[:, 0], total, total > 1e-6)
    supporting = s["supporting"]
    c["supporting_corners"][rows] = supporting
    weights = supporting[:, None, :].astype(np.float64)               # what sup @ corners casts it to
    count = supporting.sum(axis=1, keepdims=True).astype(np.float64)   # exact: a count of True
    c["support_origin_world"][rows] = _divide(np.matmul(weights, corners)[:, 0], count, count > 0)
    # Diagnostics.origin_g, com_desired, com_estimated and cop_desired, in S
    origin_g = np.matmul(weights, s["corners_g"])[:, 0] / count
    c["com_desired"][rows] = s["com_desired_g"] - origin_g
    c["com_estimated"][rows] = s["com_estimated_g"] - origin_g
    c["cop_desired"][rows] = s["com_estimated_g"] + s["cop_from_com"] - origin_g
    if "dcm_desired_g" in s:
        c["dcm_desired"][rows] = s["dcm_desired_g"] - origin_g
        c["dcm_estimated"][rows] = s["dcm_estimated_g"] - origin_g


def _divide(num: np.ndarray, den: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """``num / den`` where ``ok``, NaN elsewhere (row by row: ``num / den if ok else NAN3``)."""
    out = np.full(num.shape, np.nan)
    np.divide(num, den, out=out, where=ok)
    return out


def _ground_rows(ground: GroundEstimate, times: np.ndarray, support: np.ndarray, corners_g: np.ndarray,
                 corner_force: np.ndarray) -> np.ndarray:
    """(k, 2, 4) ``ground``'s value after each of k rows, as one ``ground.update`` per row gives
    it: a single-support row after one of the same support changes nothing, so it is skipped
    and takes the value of the row before."""
    codes = support.astype(np.int64)  # exact: the support codes
    called = np.ones(len(codes), dtype=np.bool_)
    called[1:] = (codes[1:] != codes[:-1]) | (codes[1:] == Support.DOUBLE)
    at = np.flatnonzero(called).tolist()
    values = np.empty((len(at), 2, GROUND_FIELDS))
    t, s = times.tolist(), codes.tolist()
    for n, i in enumerate(at):
        values[n] = ground.update(t[i], s[i], corners_g[i], corner_force[i])
    return values[np.cumsum(called) - 1]


def _rpy_deg(rot: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw [deg] of (..., 3, 3) rotation matrices (Rz Ry Rx), as
    ``kernels.rotations.matrix_to_rpy`` computes each."""
    pitch = np.arcsin(np.clip(-rot[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(rot[..., 2, 1], rot[..., 2, 2])
    yaw = np.arctan2(rot[..., 1, 0], rot[..., 0, 0])
    return np.degrees(np.stack([roll, pitch, yaw], axis=-1))
