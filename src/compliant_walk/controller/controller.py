"""The compliant walking controller of the paper's Fig. 2, one call per 2 ms cycle.

Data flows one way: sensor reading -> estimate (estimation) -> references (gait sequencer,
the gait's CoM or DCM reference, swing trajectory) -> forces (the gait's (1b), the force
distribution (1c)) -> torques (eq. 6, base moments, swing IK + PD). The gait is one of three
strategies behind controller/interface/gait.py; the safety layer
(controller/safety/safety_layer.py) wraps the cycle. The controller owns its own MjModel of
the robot (never the plant's) and receives nothing but :class:`SensorReading`.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable

import mujoco
import numpy as np

from compliant_walk.controller.dcm.dynamic_gait import DynamicGait
from compliant_walk.controller.estimation.estimation import KinematicEstimator, KinematicState
from compliant_walk.controller.estimation.model_error import ModelErrorEstimate
from compliant_walk.controller.estimation.odometry import LegOdometry
from compliant_walk.controller.forces.contact_schedule import corner_bounds, ramp_buffer
from compliant_walk.controller.forces.force_distribution import DistributionWeights, VerticalSolver, distribute_forces
from compliant_walk.controller.interface.diagnostics import Diagnostics
from compliant_walk.controller.interface.enums import SINGLE, Foot
from compliant_walk.controller.interface.gait import Gait, GaitContext
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.kernels.filters import alpha_of
from compliant_walk.controller.params.config import ControllerConfig, GaitParams, default_config
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.controller.planning.gait_sequencer import SETTLE_S, GaitSequencer
from compliant_walk.controller.planning.reach import LegGeometry, walking_config
from compliant_walk.controller.safety.safety_layer import SafetyLayer, SafetyStatus
from compliant_walk.controller.safety.sensor_check import SafetyLimits
from compliant_walk.controller.static_gait.quasi_dynamic import QuasiDynamicGait
from compliant_walk.controller.static_gait.static_gait import StaticGait
from compliant_walk.controller.swing.swing_leg import SwingLeg
from compliant_walk.controller.torques.joint_torques import check_gains, cycle_torques, torque_gains, torque_record
from compliant_walk.controller.torques.turning import TrunkYawReference
from compliant_walk.controller.warm_up import warm_up as warm_up_kernels
from compliant_walk.robot import load_robot_model, require_id
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames

BLOCKS = ("estimation", "gait", "com_trajectory", "com_regulator", "force_distribution", "joint_torques", "swing_leg")
YAW_LOCK_KP_NM_RAD, YAW_LOCK_KD_NMS_RAD = 200.0, 5.0  # holds the hip yaw should the plant not lock it
STRATEGIES: dict[GaitMode, type[Gait]] = {GaitMode.STATIC: StaticGait, GaitMode.QUASI_DYNAMIC: QuasiDynamicGait,
                                          GaitMode.DYNAMIC: DynamicGait}
Observer = Callable[[SensorReading, np.ndarray], None]


def gravity_m_s2(model: mujoco.MjModel) -> float:
    """The magnitude of the model's gravity [m/s^2]; it must point down (-z)."""
    g = model.opt.gravity
    if g[0] != 0.0 or g[1] != 0.0 or not g[2] < 0.0:
        raise ValueError(f"the controller assumes gravity along -z, the model has {tuple(g)}")
    return float(-g[2])


def strategy_of(gait: GaitParams) -> type[Gait]:
    """The gait strategy of ``gait.mode`` (a dynamic plan of no steps stands as the static gait does)."""
    return StaticGait if gait.mode is GaitMode.DYNAMIC and gait.steps == 0 else STRATEGIES[gait.mode]


class CompliantWalkController(SafetyStatus):
    """Maps one :class:`SensorReading` to 12 joint torques [N m] per call of :meth:`step`."""

    def __init__(self, gait: GaitParams, config: ControllerConfig | None = None,
                 model: mujoco.MjModel | None = None, control_period_s: float = 0.002, warm_up: bool = True,
                 limits: SafetyLimits | None = None, robot: RobotNames = TAEMU_NAMES):
        """``config``: unset, the gains of the gait's mode (``default_config(gait.mode)``, as a
        scenario file without a ``[controller]`` table gets on TaeMu).
        ``warm_up``: call every compiled kernel once now (once per process), so that the
        first cycle costs what the others do (see controller/warm_up.py).
        ``limits``: what a reading may be and when to enter safe mode (controller/safety/safe_mode.py).
        ``robot``: the names in ``model`` (the shipped TaeMu's by default, with its model)."""
        self.control_period_s = control_period_s
        self.model = model if model is not None else load_robot_model()
        self.names = robot
        act = [require_id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in robot.motors]
        joints = [require_id(self.model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in robot.joints]
        torque_limit = self.model.actuator_ctrlrange[act, 1].copy()
        if torque_limit.shape != (len(robot.joints),):
            raise ValueError(f"expected {len(robot.joints)} motors, got {torque_limit.shape}")
        self.safety = SafetyLayer(limits or SafetyLimits(), self.model.jnt_range[joints], torque_limit, control_period_s)
        self._distribute = distribute_forces  # (1c) (see use_force_distribution)
        self._observers: list[Observer] = []
        self._config, self._plan = config, gait  # what reset() starts from: the plan it walks again
        self._start(gait, config or default_config(gait.mode))
        if warm_up:
            warm_up_kernels(self)

    def _start(self, gait: GaitParams, config: ControllerConfig) -> None:
        """Build every block a plan needs (all but the model and the safety layer), its clock unstarted."""
        self.gait, period, names = gait, self.control_period_s, self.names
        self.config = cfg = walking_config(config, gait, LegGeometry.from_model(self.model, names))
        self.estimator = KinematicEstimator(self.model, gyro_alpha=alpha_of(cfg.estimation.gyro_filter_s, period), robot=names)
        self.sequencer = GaitSequencer(gait)
        self.mass_kg, self.gravity_m_s2 = self.estimator.total_mass_kg, gravity_m_s2(self.model)
        self.weight_n = self.mass_kg * self.gravity_m_s2
        self.model_error = ModelErrorEstimate(  # the weight and a steady CoP offset, from the CoM error
            mass_kg=self.mass_kg, gravity_m_s2=self.gravity_m_s2, ki_xy=cfg.model_error.ki_xy, ki_z=cfg.model_error.ki_z,
            limit_xy_m_s2=cfg.model_error.integral_limit_m_s2, weight_fraction=cfg.model_error.weight_correction_limit,
            leak_s=cfg.model_error.leak_s, error_limit_m=cfg.com_regulator.error_limit_m, period_s=period)
        self.vertical_solver = VerticalSolver()
        self.weights = DistributionWeights.from_config(cfg)
        self.drive_yaw = cfg.torques.drive_hip_yaw  # turning (docs/design.md, "Turning")
        if gait.turns and not self.drive_yaw:
            raise ValueError("a plan that turns needs the hip yaw driven (ControllerConfig.torques.drive_hip_yaw)")
        self.swing = SwingLeg(self.model, cfg, gait.lift_height_m, period, self.estimator.dof_adr, names,
                              predict_anchor=gait.mode is GaitMode.DYNAMIC, drive_yaw=self.drive_yaw)
        self.trunk_yaw = TrunkYawReference()
        gains = torque_gains(cfg.torques.base_kp_nm_rad, cfg.torques.base_kd_nms_rad, YAW_LOCK_KP_NM_RAD, YAW_LOCK_KD_NMS_RAD)
        active = [names.joints.index(j) for j in (names.joints if self.drive_yaw else names.active_joints)]
        self.active = np.array(active, dtype=np.int64)
        self.active_dofs = self.estimator.dof_adr[self.active]
        self._torques = torque_record(self.active, self.estimator.dof_adr, self.model.nv, cfg.torques.joint_damping_nms_rad,
                                      self.drive_yaw, cfg.torques.trunk_yaw_kp_nm_rad, cfg.torques.trunk_yaw_kd_nms_rad)
        check_gains(gains)
        self.strategy = strategy_of(gait)(GaitContext(cfg, gait, self.sequencer, self.estimator, self.model_error,
                                                      self.swing, self.mass_kg, self.gravity_m_s2, period, gains))
        self._ramp_bounds = ramp_buffer()  # where corner_bounds writes the bounds inside a ramp
        self.landed: Foot | None = None  # the foot that touched down at this double support's start
        self.odometry = LegOdometry()  # where the robot is in the walk's start frame, from its sensors
        self.diag = Diagnostics()  # what the last cycle computed, for the log only (the controller never reads it)
        self.block_ns: tuple[int, ...] = (0,) * len(BLOCKS)  # wall time of each block last cycle [ns]
        self.safety.wrap(self._control, self.estimator.state.record)

    # ---------------------------------------------------------------- lifecycle and hooks
    def reset(self, gait: GaitParams | None = None) -> None:
        """Start a new plan, ``gait`` (default: the last one given here or to the constructor,
        not resume()'s standing), from the robot's state at the next reading, whose time stamp
        may be anything (a clock restarting at 0 too): every block starts afresh, as in a new
        controller, but the model, the hooks and the sensor check's last good reading and fault
        count are kept (no warm-up runs). Leaves safe mode. Call it between two cycles with
        both feet on the ground (say, once :attr:`finished`)."""
        self._plan = gait if gait is not None else self._plan
        self._start(self._plan, self._config or default_config(self._plan.mode))
        self.safety.restart()

    def resume(self) -> None:
        """The way back from safe mode (:attr:`safe_reason` says why it was entered): stand in
        place, from the robot's state at the next reading, with the plan's CoM height; then
        :meth:`reset` walks a plan from the start (the interrupted one is not taken up where it stopped)."""
        self._start(dataclasses.replace(self.gait, steps=0, goal=None, waypoints=None), self.config)
        self.safety.restart()

    @property
    def finished(self) -> bool:
        """Whether the plan is walked and the robot has stood ``SETTLE_S`` in its final stance
        (never, for a plan of no steps: it stands until reset). Safe mode stops the plan's
        clock: check :attr:`mode` too."""
        return self.sequencer.finished_since_s(self.safety.check.last_time_s) >= SETTLE_S

    def add_observer(self, observe: Observer) -> None:
        """Call ``observe(reading, torques)`` after every :meth:`step` (to record a run's readings, say)."""
        self._observers.append(observe)

    def use_force_distribution(self, distribute: Callable | None) -> None:
        """(1c) by ``distribute`` from the next cycle, called as ``distribute_forces`` is (to
        record its problems or compare solvers); None: ``distribute_forces`` again."""
        self._distribute = distribute_forces if distribute is None else distribute

    @property
    def dcm(self):
        """The dynamic gait's DCM reference and law (dcm/dcm_gait.py), or None in another gait."""
        return getattr(self.strategy, "dcm", None)

    @property
    def recovery(self):
        """The dynamic gait's stepping to recover (dcm/step_recovery.py), or None."""
        return getattr(self.strategy, "recovery", None)

    # ---------------------------------------------------------------- one cycle
    def step(self, reading: SensorReading) -> np.ndarray:
        """Joint torques [N m], order names.JOINTS (``robot.joints``), for one sensor reading: always finite and
        within the torque limits; never raises. A bad reading is ridden through on the last
        good one; too many in a row, a fall seen in the estimate or a failed cycle enter safe
        mode (controller/safety/safety_layer.py)."""
        tau = self.safety.step(reading)
        if self._observers:
            for observe in self._observers:
                observe(reading, tau)
        return tau

    def _control(self, reading: SensorReading) -> np.ndarray:
        """The walking controller's cycle (Fig. 2) on a checked reading (may raise; the safety layer catches)."""
        t, clock, gait, seq, swing = reading.time_s, time.perf_counter_ns, self.strategy, self.sequencer, self.swing
        t0 = clock()
        state = self.estimator.update(reading)                           # sensors -> estimate
        t1 = clock()
        weight = self.model_error.weight_n                               # the estimated weight [N] (last cycle's)
        dofs = swing.observed_dofs(t)                                    # gait sequencer: touchdown, lift-off
        touchdown = swing.touchdown(state, reading, None if dofs is None else self.estimator.momentum(dofs), weight)
        hold = gait.hold(t, state, touchdown)
        if hold is not None:
            seq.hold_back(hold)
        if seq.update(t, touchdown, ready=gait.ready()):
            self.enter_phase(t, state)
        else:
            gait.within_phase(t, state)
        phase, elapsed = seq.phase, seq.elapsed_s(t)
        bounds = corner_bounds(phase, elapsed, weight, self.config.forces.corner_floor_n, gait.ramp_s, self.landed,
                               self._ramp_bounds)
        t2 = clock()
        gait.com_reference(t, state)                                     # (1a) CoM reference, in G
        t3 = clock()
        f_p, cop, lower = gait.ground_force(t, state, phase, elapsed, bounds)  # (1b) f_P, its CoP
        t4 = clock()
        sol = self._distribute(state.corners_from_com, f_p, cop, lower, bounds.upper, self.weights,
                               self.vertical_solver)                     # (1c)
        t5 = clock()
        fz, sup, tau = sol.forces[:, 2], bounds.supporting, np.empty(12)  # (1d) eq. (6) + trunk moment + swing top-up
        cycle_torques.unchecked(tau, self._torques, gait.trunk_gains, state.record, state.jacobians, sol.forces, sup,
                                phase.swing_index, weight - f_p[2], self.trunk_yaw.at(t) if self.drive_yaw else 0.0)
        t6 = clock()
        swing.add_torque(tau, t, state, reading)                         # (2) swing leg (clamped by the safety layer)
        gait.regulator.loads_applied(fz)
        self.odometry.update(state.sole_centres, state.com, fz, sup)
        self.diag.record(phase.support, phase.step, state.corners, gait.reference[0].pos, state.com, cop, fz, sup, f_p)
        t7 = clock()
        self.block_ns = (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5, t7 - t6)
        return tau

    def enter_phase(self, t: float, state: KinematicState) -> None:
        """Set up the sequencer's current phase at ``t``: at a lift-off the swing and the
        trunk's turn, at a touchdown the landing; then the gait's own part."""
        seq, swing = self.sequencer, self.swing
        phase = seq.phase
        if phase.kind == SINGLE:
            self.landed = None
            goal_yaw = seq.planned_yaw_rad(phase.foothold)
            swing.start(t, phase.other, phase.stance, self._foothold_offset(phase), state,
                        phase.duration_s, self.estimator.foot_rotation(phase.other), goal_yaw)
            if self.drive_yaw:  # the trunk turns over the swing to between the stance foot and the foothold
                self.trunk_yaw.swing(t, phase.duration_s, seq.planned_yaw_rad(seq.stance_foothold(phase)), goal_yaw)
        else:  # double support: transfer from the loaded foot (anchor) toward `other`
            self.landed = phase.other if swing.swinging else None
            if swing.swinging:
                swing.land(t)
        self.strategy.enter_phase(t, state, phase, self.landed)

    def _foothold_offset(self, phase) -> np.ndarray:
        """The swing's goal from the stance sole [m]: the plan's, or with a goal the planned
        foothold from where the odometry has the stance foot (so each step corrects the drift
        of the steps before it; blind: at the stance foot's height)."""
        if self.gait.goal is None or not self.odometry.started:
            return self.sequencer.foothold_offset(phase)
        offset = self.sequencer.plan.positions[phase.foothold] - self.odometry.feet[phase.stance]
        offset[2] = 0.0
        return offset
