"""A TSID inverse-dynamics balance controller on the controller's own model of the robot
(TaeMu's MJCF, or another robot's, legs only, written from its description), to time
beside our controller.

TSID (``tsid`` 1.7.1 with ``pin`` 3.4.0, optional extra ``peers``) is imported lazily: without
it, :func:`peer_available` says why and :func:`measure_peer_cost` returns ``available: False``.

Model conversion (checked against MuJoCo to 1e-13 on positions, frame velocities, inertia
and gravity): ``pin.buildModelFromMJCF`` already turns ``<freejoint name="root">`` into a
free-flyer joint, but places it at the trunk's MJCF ``pos`` (0, 0, 0.81 m), whereas MuJoCo's
free-joint qpos is the trunk pose itself; the root joint placement is reset to identity so
both configurations mean the same pose. Quaternions go from MuJoCo (w, x, y, z) to pinocchio
(x, y, z, w). MuJoCo's free-joint qvel is (linear velocity of the trunk origin in the world
frame, angular velocity in the trunk frame); pinocchio's is (linear, angular), both in the
trunk (LOCAL) frame, so the linear part is rotated by R^T. The log's joints are in the robot's
names' order (``names.JOINTS`` on TaeMu), pinocchio's in its tree's (the G1's hips: pitch, roll,
yaw); the peer maps them by name. Armature (0.05 kg m^2) is parsed by pinocchio and added by its CRBA.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from compliant_walk.bench.peer_states import log_states, mujoco_to_pinocchio
from compliant_walk.robot import load_robot_model, names, require_id, robot_xml_path
from compliant_walk.robot.adapter import robot_names
from compliant_walk.robot.robot_names import RobotNames

INSTALL_HINT = "pip install 'compliant-walk[peers]' (Python 3.11: tsid 1.7.1, pin 3.4.0)"
WHAT = ("TSID 1.7.1 InverseDynamicsFormulationAccForce: 2 Contact6d, CoM, trunk orientation, posture; "
        "eiquadprog (SolverHQuadProgFast); the controller's own model of the robot")

# Sole corners in each foot frame [m], columns: front-left, front-right, back-right, back-left.
SOLE_CORNERS_M = np.array([[0.15, 0.15, -0.10, -0.10], [0.075, -0.075, -0.075, 0.075], [-0.09] * 4])
MU = 0.6
F_MIN_N, F_MAX_N = 0.0, 1000.0
KP_COM = 40.0          # [1/s^2]
KP_CONTACT = 10.0      # [1/s^2]
KP_TRUNK = 40.0        # [1/s^2]
KP_POSTURE = 10.0      # [1/s^2]
W_COM, W_TRUNK, W_POSTURE, W_FORCE_REG = 1.0, 1.0, 1e-3, 1e-5
WARMUP_CYCLES = 10


@contextlib.contextmanager
def _robot_mjcf(robot: Any) -> Iterator[Path]:
    """The MJCF file of ``robot``'s controller model: TaeMu's shipped file, or a temporary
    one written from the robot description (removed afterwards)."""
    if robot is None or robot.prepared:
        yield robot_xml_path()
        return
    from compliant_walk.robot.adapter import robot_spec

    with tempfile.TemporaryDirectory(prefix="cw-tsid-") as tmp:
        path = Path(tmp) / "robot.xml"
        path.write_text(robot_spec(robot, visual=False).to_xml())
        yield path


def _sole_corners_in_feet(model: mujoco.MjModel, rn: RobotNames) -> dict[str, np.ndarray]:
    """Each foot's four corner sites in its body frame [m], (3, 4) columns front-left,
    front-right, back-right, back-left, from the controller's model (TaeMu's equal
    SOLE_CORNERS_M)."""
    out = {}
    for side in names.SIDES:
        foot = require_id(model, mujoco.mjtObj.mjOBJ_BODY, rn.foot_body[side])
        sites = [require_id(model, mujoco.mjtObj.mjOBJ_SITE, n) for n in rn.foot_corner_sites[side]]
        if any(int(model.site_bodyid[i]) != foot for i in sites):
            raise ValueError(f"the {side} corner sites are not on the foot body {rn.foot_body[side]}")
        out[side] = np.array([model.site_pos[i] for i in sites]).T.copy()
    return out


def _backends() -> tuple[Any, Any]:
    """(tsid.tsid_pywrap, pinocchio); raises ImportError (or OSError) when they cannot load."""
    with warnings.catch_warnings():  # pin 3.4 imports hppfcl, which asks to be called coal
        warnings.simplefilter("ignore", DeprecationWarning)
        import pinocchio as pin
        import tsid.tsid_pywrap as tsid
    return tsid, pin


def peer_available() -> tuple[bool, str]:
    """(True, versions) when TSID and pinocchio import, else (False, why and how to install)."""
    try:
        tsid, pin = _backends()
    except (ImportError, OSError) as exc:
        return False, f"tsid is not installed ({type(exc).__name__}: {exc}): {INSTALL_HINT}"
    if not hasattr(pin, "buildModelFromMJCF") or not hasattr(tsid, "InverseDynamicsFormulationAccForce"):
        return False, f"tsid/pinocchio too old (no buildModelFromMJCF): {INSTALL_HINT}"
    return True, f"tsid {_version('tsid')}, pin {pin.__version__}"


def _version(dist: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return "unknown"


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Silence C++ writes to fd 1 (pinocchio's MJCF parser warns about textures on stdout)."""
    try:
        libc: Any = ctypes.CDLL(None)
    except OSError:  # not a POSIX libc: leave stdout alone
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
        yield
    finally:
        libc.fflush(None)
        os.dup2(saved, 1)
        os.close(saved)


class TsidBalancePeer:
    """TSID balance QP on both feet: CoM, trunk orientation and posture tasks, 8 corner contacts.

    References (CoM [m], trunk orientation, joint posture [rad], foot placements) are taken from
    the first state given to :meth:`step`, or set with :meth:`set_reference` / :meth:`anchor`.
    """

    def __init__(self, robot: Any = None) -> None:
        """``robot``: the scenario's RobotDescription (None or TaeMu's: the shipped MJCF). Any
        other robot is converted from the controller's own MjModel of it (legs only, the
        upper body held), written as MJCF for pinocchio, so both controllers see one model."""
        ok, why = peer_available()
        if not ok:
            raise ImportError(why)
        tsid, pin = _backends()
        self._tsid, self._pin = tsid, pin
        rn = RobotNames() if robot is None else robot_names(robot)
        with _quiet_stdout(), _robot_mjcf(robot) as path:
            model = pin.buildModelFromMJCF(str(path))
        root = model.getJointId(rn.root_joint)
        if model.joints[root].shortname() != "JointModelFreeFlyer":
            raise ValueError(f"root joint became {model.joints[root].shortname()}, expected a free flyer")
        model.jointPlacements[root] = pin.SE3.Identity()
        order = [model.names[i] for i in range(root + 1, model.njoints)]
        if sorted(order) != sorted(rn.joints):
            raise ValueError(f"pinocchio's joints {order} are not the robot's leg joints {rn.joints}")
        # pinocchio orders the joints as its tree (the G1: hip pitch, roll, yaw), the log as the
        # robot's names (hip yaw, roll, pitch): pinocchio's joint i is the log's joint _to_pin[i]
        self._to_pin = np.array([rn.joints.index(j) for j in order])
        self._from_pin = np.argsort(self._to_pin)
        sole_corners = _sole_corners_in_feet(load_robot_model(robot), rn)
        self.model = model
        self._kin = model.createData()
        self.robot = tsid.RobotWrapper(model, tsid.FLOATING_BASE_SYSTEM, False)
        q0 = pin.neutral(model)
        self.form = tsid.InverseDynamicsFormulationAccForce("tsid_peer", self.robot, False)
        self.form.computeProblemData(0.0, q0, np.zeros(model.nv))
        self.contacts = {}
        for side in names.SIDES:
            foot = rn.foot_body[side]
            c = tsid.Contact6d(f"contact_{side}", self.robot, foot, sole_corners[side], np.array([0.0, 0.0, 1.0]),
                               MU, F_MIN_N, F_MAX_N)
            c.setKp(KP_CONTACT * np.ones(6))
            c.setKd(2.0 * np.sqrt(KP_CONTACT) * np.ones(6))
            self.form.addRigidContact(c, W_FORCE_REG)
            self.contacts[side] = c
        self.com_task = tsid.TaskComEquality("com", self.robot)
        self.com_task.setKp(KP_COM * np.ones(3))
        self.com_task.setKd(2.0 * np.sqrt(KP_COM) * np.ones(3))
        self.form.addMotionTask(self.com_task, W_COM, 1, 0.0)
        self.trunk_task = tsid.TaskSE3Equality("trunk", self.robot, rn.trunk_body)
        self.trunk_task.setKp(KP_TRUNK * np.ones(6))
        self.trunk_task.setKd(2.0 * np.sqrt(KP_TRUNK) * np.ones(6))
        self.trunk_task.setMask(np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]))  # (linear, angular): orientation only
        self.form.addMotionTask(self.trunk_task, W_TRUNK, 1, 0.0)
        self.posture_task = tsid.TaskJointPosture("posture", self.robot)
        self.posture_task.setKp(KP_POSTURE * np.ones(self.robot.na))
        self.posture_task.setKd(2.0 * np.sqrt(KP_POSTURE) * np.ones(self.robot.na))
        self.form.addMotionTask(self.posture_task, W_POSTURE, 1, 0.0)
        self.solver = tsid.SolverHQuadProgFast("eiquadprog")
        self.solver.resize(self.form.nVar, self.form.nEq, self.form.nIn)
        self._foot_ids = {s: model.getFrameId(rn.foot_body[s]) for s in names.SIDES}
        self._trunk_id = model.getFrameId(rn.trunk_body)
        self._referenced = False
        self._sol: Any = None
        self.status = 0

    def _sample(self, value: np.ndarray, dim: int) -> Any:
        s = self._tsid.TrajectorySample(value.size, dim)
        s.value(value)
        s.derivative(np.zeros(dim))
        s.second_derivative(np.zeros(dim))
        return s

    def anchor(self, q_mj: np.ndarray) -> None:
        """Hold the feet where they are and the CoM where it is (zero velocity reference)."""
        pin = self._pin
        q, _ = self._to_pinocchio(q_mj, np.zeros(self.model.nv))
        pin.framesForwardKinematics(self.model, self._kin, q)
        for side, c in self.contacts.items():
            c.setReference(self._kin.oMf[self._foot_ids[side]])
        self.com_task.setReference(self._sample(pin.centerOfMass(self.model, self._kin, q), 3))

    def set_reference(self, q_mj: np.ndarray) -> None:
        """All references from a MuJoCo qpos (19): feet, CoM, trunk orientation, joint posture."""
        self.anchor(q_mj)
        trunk = self._kin.oMf[self._trunk_id]
        self.trunk_task.setReference(self._sample(self._tsid.SE3ToVector(trunk), 6))
        posture = np.asarray(q_mj[7:19], dtype=float)[self._to_pin]
        self.posture_task.setReference(self._sample(posture, self.robot.na))
        self._referenced = True

    def step(self, q_mj: np.ndarray, v_mj: np.ndarray, t: float) -> tuple[np.ndarray, float, float]:
        """One control cycle from a MuJoCo state at time ``t`` [s].

        Returns (joint torques (12,) [N m] in the robot's leg-joint order, solve time [us], cycle
        time [us]); the cycle is computeProblemData + solve + getActuatorForces (the state
        conversion is not timed). ``self.status`` is the solver status (0: solved).
        """
        if not self._referenced:
            self.set_reference(q_mj)
        q, v = self._to_pinocchio(q_mj, v_mj)
        t0 = time.perf_counter_ns()
        data = self.form.computeProblemData(float(t), q, v)
        t1 = time.perf_counter_ns()
        sol = self.solver.solve(data)
        t2 = time.perf_counter_ns()
        tau = self.form.getActuatorForces(sol)
        t3 = time.perf_counter_ns()
        self._sol = sol
        self.status = int(sol.status)
        return np.asarray(tau)[self._from_pin], (t2 - t1) * 1e-3, (t3 - t0) * 1e-3

    def _to_pinocchio(self, q_mj: np.ndarray, v_mj: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:func:`mujoco_to_pinocchio` with the joints in pinocchio's order."""
        q, v = mujoco_to_pinocchio(q_mj, v_mj)
        q[7:], v[6:] = q[7:][self._to_pin], v[6:][self._to_pin]
        return q, v

    def normal_forces(self) -> dict[str, float]:
        """Normal contact force [N] of each foot in the last solution (sum of its 4 corners)."""
        out = {}
        for side, c in self.contacts.items():
            out[side] = float(c.getNormalForce(self.form.getContactForce(c.name, self._sol)))
        return out


def _stats(us: np.ndarray) -> dict[str, float]:
    return {"median": float(np.median(us)), "p99": float(np.percentile(us, 99)), "max": float(np.max(us))}


def measure_peer_cost(log: dict[str, np.ndarray], cycles: int = 2000,
                      between: Callable[[int], None] | None = None, robot: Any = None) -> dict[str, Any]:
    """Per-cycle cost [us] of the TSID peer replaying up to ``cycles`` evenly spaced log rows
    (``robot``: the run's RobotDescription; None: TaeMu).

    References come from the first row; before each row (untimed) the feet and CoM references
    are re-anchored to that row's state, so every QP is a balance problem about the replayed
    state. ``between(row)``, if given, is called before each row's step (outside the peer's
    timing): the benchmark replays its own controller there, so both are timed in the same
    minutes of a noisy machine. Never raises ImportError: without TSID returns
    ``{"available": False, "why": ...}``.
    """
    ok, why = peer_available()
    if not ok:
        return {"available": False, "why": why}
    n = len(log["time"])
    if n == 0:
        return {"available": False, "why": "the run log has no rows"}
    rows = np.unique(np.linspace(0, n - 1, min(cycles, n)).round().astype(int))
    peer = TsidBalancePeer(robot)
    states = list(log_states(log, rows))
    peer.set_reference(states[0][0])
    for _ in range(WARMUP_CYCLES):
        peer.step(states[0][0], states[0][1], states[0][2])
    total, solve = np.empty(len(states)), np.empty(len(states))
    failures = 0
    for k, (qpos, qvel, t) in enumerate(states):
        if between is not None:
            between(int(rows[k]))
        peer.anchor(qpos)
        _, solve[k], total[k] = peer.step(qpos, qvel, t)
        failures += peer.status != 0
    return {"available": True, "per_cycle_us": _stats(total), "solve_us": _stats(solve), "cycles": len(states),
            "failures": int(failures), "warmup_cycles": WARMUP_CYCLES,
            "timed": "computeProblemData + solve + getActuatorForces (state conversion not timed)",
            "versions": why, "what": WHAT}
