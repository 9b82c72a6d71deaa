"""The compliant walking controller of the paper's Fig. 2, one call per 2 ms cycle.

Data flows one way: sensor reading -> estimate (estimation) -> references (gait
sequencer, CoM trajectory, swing trajectory) -> forces (CoM regulator, force distribution)
-> torques (eq. 6, base moments, swing IK + PD). The controller owns its own MjModel of
the robot (never the plant's) and receives nothing but :class:`SensorReading`.
"""

from __future__ import annotations

import dataclasses
import math
import time

import mujoco
import numpy as np

from compliant_walk.controller.dcm.dcm_gait import DcmGait, contact_ramp_s
from compliant_walk.controller.dcm.step_recovery import StepRecovery
from compliant_walk.controller.estimation.estimation import KinematicEstimator, KinematicState
from compliant_walk.controller.estimation.model_error import ModelErrorEstimate, offset_shift
from compliant_walk.controller.estimation.odometry import LegOdometry
from compliant_walk.controller.forces.contact_schedule import corner_bounds, ramp_buffer, ramp_within
from compliant_walk.controller.forces.force_distribution import DistributionWeights, VerticalSolver, distribute_forces
from compliant_walk.controller.interface.diagnostics import Diagnostics
from compliant_walk.controller.interface.enums import DOUBLE, SINGLE, Foot
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.kernels.filters import alpha_of
from compliant_walk.controller.kernels.rotations import matrix_to_rpy
from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.planning.gait_sequencer import SETTLE_S, GaitSequencer
from compliant_walk.controller.planning.reach import LegGeometry, walking_config
from compliant_walk.controller.safety.safe_mode import (
    FALL_IN_ESTIMATE,
    SAFE,
    TORQUE_NOT_FINITE,
    ControllerMode,
    SafeReason,
    damping_torques,
    finish_torques,
)
from compliant_walk.controller.safety.sensor_check import SafetyLimits, SensorCheck
from compliant_walk.controller.static_gait import com_trajectory as ct
from compliant_walk.controller.static_gait.com_regulator import ComRegulator
from compliant_walk.controller.static_gait.floor_relief import floor_scale, trunk_gains
from compliant_walk.controller.static_gait.lift_off import capture_error
from compliant_walk.controller.swing.swing_leg import SwingLeg
from compliant_walk.controller.torques.joint_torques import (
    Y_TIME,
    check_torque_layout,
    cycle_torques,
    torque_gains,
    yaw_vector,
)
from compliant_walk.controller.torques.turning import TrunkYawReference, turned_xy
from compliant_walk.controller.warm_up import warm_up as warm_up_kernels
from compliant_walk.robot import load_robot_model, require_id
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames

BLOCKS = ("estimation", "gait", "com_trajectory", "com_regulator", "force_distribution", "joint_torques", "swing_leg")
QD_CONVERGED_M = 0.02  # quasi-dynamic: CoM error below which single support may start [m]
YAW_LOCK_KP_NM_RAD, YAW_LOCK_KD_NMS_RAD = 200.0, 5.0  # holds the hip yaw should the plant not lock it


def gravity_m_s2(model: mujoco.MjModel) -> float:
    """The magnitude of the model's gravity [m/s^2]; it must point down (-z)."""
    g = model.opt.gravity
    if g[0] != 0.0 or g[1] != 0.0 or not g[2] < 0.0:
        raise ValueError(f"the controller assumes gravity along -z, the model has {tuple(g)}")
    return float(-g[2])


class CompliantWalkController:
    """Maps one :class:`SensorReading` to 12 joint torques [N m] per call of :meth:`step`."""

    def __init__(self, gait: GaitParams, config: ControllerConfig | None = None,
                 model: mujoco.MjModel | None = None, control_period_s: float = 0.002, warm_up: bool = True,
                 limits: SafetyLimits | None = None, robot: RobotNames = TAEMU_NAMES):
        """``warm_up``: call every compiled kernel once now (once per process), so that the
        first cycle costs what the others do (see controller/warm_up.py).
        ``limits``: what a reading may be and when to enter safe mode (controller/safety/safe_mode.py).
        ``robot``: the names in ``model`` (the shipped TaeMu's by default, with its model)."""
        self.control_period_s = control_period_s
        self.model = model if model is not None else load_robot_model()
        self.names = robot
        self.limits = limits or SafetyLimits()
        joints = [require_id(self.model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in robot.joints]
        self.sensor_check = SensorCheck(self.limits, self.model.jnt_range[joints], control_period_s)
        self.distribute = distribute_forces  # (1c); replaceable, e.g. to record or compare solvers
        self._config_in = config or ControllerConfig()
        self._start(gait, self._config_in)
        if warm_up:
            warm_up_kernels(self)

    def _start(self, gait: GaitParams, config: ControllerConfig) -> None:
        """Build what a plan needs: every block but the model and the sensor check, the plan's clock unstarted."""
        self.gait = gait
        control_period_s, names = self.control_period_s, self.names
        self.config = cfg = walking_config(config, gait, LegGeometry.from_model(self.model, names))
        self.estimator = KinematicEstimator(self.model, gyro_alpha=alpha_of(cfg.gyro_filter_s, control_period_s),
                                            robot=names)
        self.sequencer = GaitSequencer(gait)
        self.mass_kg = self.estimator.total_mass_kg
        self.gravity_m_s2 = gravity_m_s2(self.model)
        self.weight_n = self.mass_kg * self.gravity_m_s2
        self.regulator = ComRegulator(
            mass_kg=self.mass_kg, gravity_m_s2=self.gravity_m_s2, kp=(cfg.com_kp_xy, cfg.com_kp_xy, cfg.com_kp_z),
            kd=(cfg.com_kd_xy, cfg.com_kd_xy, cfg.com_kd_z),
            error_limit_m=cfg.com_error_limit_m, feedforward=cfg.feedforward, filter_s=cfg.force_filter_s,
            support_filter_s=cfg.support_filter_s,
            period_s=control_period_s)
        self.model_error = ModelErrorEstimate(  # the weight and a steady CoP offset, from the CoM error
            mass_kg=self.mass_kg, gravity_m_s2=self.gravity_m_s2, ki_xy=cfg.com_ki_xy, ki_z=cfg.com_ki_z,
            limit_xy_m_s2=cfg.com_integral_limit_m_s2, weight_fraction=cfg.weight_correction_limit,
            leak_s=cfg.com_integral_leak_s, error_limit_m=cfg.com_error_limit_m, period_s=control_period_s)
        self.vertical_solver = VerticalSolver()
        self.weights = DistributionWeights(moment_weight=cfg.moment_weight, regularisation=cfg.force_regularisation,
                                           through_com=cfg.force_through_com, smoothing=cfg.force_smoothing)
        self.quasi_dynamic = gait.mode == "quasi-dynamic"
        # the dynamic gait: a DCM reference and law instead of (1a), (1b) (docs/design.md, "Dynamic walking (DCM)")
        self.dcm = (DcmGait(self.sequencer, cfg, self.mass_kg, self.gravity_m_s2, control_period_s)
                    if gait.mode == "dynamic" and gait.steps > 0 else None)
        # stepping to recover, in the dynamic gait (docs/design.md, "Stepping to recover")
        self.recovery = (StepRecovery(cfg, self.dcm.omega_per_s, self.dcm.touchdown_error)
                         if self.dcm is not None and cfg.step_recovery else None)
        self.ramp_s = (contact_ramp_s(cfg, gait.double_support_s) if self.dcm is not None  # the corner-force ramps [s]
                       else ramp_within(cfg.contact_ramp_s, gait.double_support_s, gait.mode))
        self._ramp_bounds = ramp_buffer()  # where corner_bounds writes the bounds inside a ramp
        self.drive_yaw = cfg.drive_hip_yaw  # turning (docs/design.md, "Turning")
        if gait.turns and not self.drive_yaw:
            raise ValueError("a plan that turns needs the hip yaw driven (ControllerConfig.drive_hip_yaw)")
        self.swing = SwingLeg(self.model, cfg, gait.lift_height_m, self.weight_n, control_period_s,
                              self.estimator.dof_adr, names, predict_anchor=gait.mode == "dynamic",
                              drive_yaw=self.drive_yaw)
        self._yaw = yaw_vector(self.drive_yaw, cfg.trunk_yaw_kp_nm_rad, cfg.trunk_yaw_kd_nms_rad)
        self.trunk_yaw = TrunkYawReference(self._yaw)
        act = [require_id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in names.motors]
        self.torque_limit = self.model.actuator_ctrlrange[act, 1].copy()
        self._torque_gains = torque_gains(cfg.base_kp_nm_rad, cfg.base_kd_nms_rad, YAW_LOCK_KP_NM_RAD,
                                          YAW_LOCK_KD_NMS_RAD)
        active = [names.joints.index(j) for j in (names.joints if self.drive_yaw else names.active_joints)]
        self.active = np.array(active, dtype=np.int64)
        self.active_dofs = self.estimator.dof_adr[self.active]
        check_torque_layout(self.active, self.active_dofs, self.estimator.dof_adr, self._torque_gains, self.model.nv)
        if self.torque_limit.shape != (len(names.joints),):
            raise ValueError(f"expected {len(names.joints)} motors, got {self.torque_limit.shape}")
        self.com_segment: ct.ComSegment | None = None
        self._reference = np.zeros((ct.N_REF_ROWS, 3))  # (1a) this cycle's CoM reference (rows: com_trajectory.segment_reference)
        self._goal = np.zeros((ct.N_REF_ROWS, 3))  # quasi-dynamic: the CoM segment's end, that a lift-off waits for
        self._omega = math.sqrt(self.gravity_m_s2 / cfg.com_height_m)  # the LIP's natural frequency [1/s]
        self._waited_s = 0.0  # how long this double support's lift-off has waited [s]
        # the single-support CoM target leads in the walking direction: behind the sole walking backward
        backward = gait.step_length_m < 0 if gait.goal is None else gait.goal[0] < 0
        self._travel_sign = -1.0 if backward else 1.0
        self.lift_off_error_m = 0.0  # the capture-point error last judged before a lift-off [m]
        self.landed: Foot | None = None  # the foot that touched down at this double support's start
        self.odometry = LegOdometry()  # where the robot is in the walk's start frame, from its sensors
        self.diag = Diagnostics()  # what the last cycle computed, for the log only (the controller never reads it)
        self.block_ns: tuple[int, ...] = (0,) * len(BLOCKS)  # wall time of each block last cycle [ns]
        self.mode = ControllerMode.NORMAL
        self.safe_reason = SafeReason.NONE
        self.safe_since_s: float | None = None  # time safe mode was entered [s]
        self.failure: str | None = None         # what failed, for SafeReason.FAILURE
        self.reading_fault = False              # whether this cycle's reading was bad
        self._cos_fall_tilt = float(np.cos(np.radians(self.limits.fall_tilt_deg)))
        self._safe_tau = np.zeros(12)
        self.floor_scale = 1.0  # the corner-force floor's factor (controller/static_gait/floor_relief.py)
        self._floor_rate = control_period_s / max(cfg.floor_relief_ramp_s, 1e-9)
        self._lower = np.zeros(8)
        self._gains = self._torque_gains  # this cycle's trunk gains: the configured, or lowered (floor_relief.py)
        self._gains_now = self._torque_gains.copy()

    # ---------------------------------------------------------------- lifecycle
    def reset(self, gait: GaitParams | None = None) -> None:
        """Start a new plan, ``gait`` (default: the same one again), from the robot's state at
        the next reading, whose time stamp may be anything (a clock restarting at 0 too):
        every block starts afresh, as in a new controller, but the model, the sensor check's
        last good reading and fault count are kept (and no warm-up runs). Leaves safe mode.
        Call it between two cycles with both feet on the ground (say, once :attr:`finished`)."""
        self._start(gait if gait is not None else self.gait, self._config_in)
        self.sensor_check.restart()

    def resume(self) -> None:
        """The way back from safe mode (:attr:`safe_reason` says why it was entered): stand in
        place, from the robot's state at the next reading, with the plan's CoM height; then
        :meth:`reset` with a gait walks again. The interrupted plan is not taken up again."""
        stand = dataclasses.replace(self.gait, steps=0, goal=None, waypoints=None)
        self._start(stand, self.config)
        self.sensor_check.restart()

    @property
    def finished(self) -> bool:
        """Whether the plan is walked and the robot has stood ``SETTLE_S`` in its final stance
        (never, for a plan of no steps: it stands until reset). Safe mode stops the plan's
        clock: check :attr:`mode` too."""
        return self.sequencer.finished_since_s(self.sensor_check.last_time_s) >= SETTLE_S

    # ---------------------------------------------------------------- one cycle
    def step(self, reading: SensorReading) -> np.ndarray:
        """Joint torques [N m], order names.JOINTS (``robot.joints``), for one sensor reading: always finite and
        within the torque limits; never raises. A bad reading is ridden through on the last
        good one; too many in a row, a fall seen in the estimate or a failed cycle enter safe
        mode (controller/safety/sensor_check.py, controller/safety/safe_mode.py)."""
        check = self.sensor_check
        used = check.admit(reading)
        self.reading_fault = used is not reading
        if self.mode is SAFE:
            return self._safe_torques()
        if check.too_many:
            return self._enter_safe(SafeReason.SENSOR_FAULTS, check.last_time_s)
        if used is None:  # no good reading yet: nothing to control with
            return self._safe_torques()
        try:
            tau = self._control(used)
        except Exception as exc:  # a controller on a robot must not stop sending torques
            self.failure = f"{type(exc).__name__}: {exc}"
            return self._enter_safe(SafeReason.FAILURE, used.time_s)
        verdict = finish_torques.unchecked(tau, self.torque_limit, self.estimator.state.vectors, self._cos_fall_tilt,
                                           self.limits.fall_com_height_m)
        if verdict == TORQUE_NOT_FINITE:
            self.failure = "non-finite torque"
            return self._enter_safe(SafeReason.FAILURE, used.time_s)
        if verdict == FALL_IN_ESTIMATE:
            return self._enter_safe(SafeReason.FALL, used.time_s)
        return tau

    def _enter_safe(self, reason: SafeReason, t: float) -> np.ndarray:
        self.mode, self.safe_reason, self.safe_since_s = ControllerMode.SAFE, reason, float(t)
        return self._safe_torques()

    def _safe_torques(self) -> np.ndarray:
        """Joint damping on the last good joint velocities (zero before any), within limits."""
        good_qd = self.sensor_check.last_good_joint_vel_rad_s
        tau = self._safe_tau
        if good_qd is None:
            tau[:] = 0.0
        else:
            damping_torques(tau, good_qd, self.limits.safe_damping_nms_rad, self.torque_limit)
        return tau.copy()

    @property
    def sensor_faults(self) -> int:
        """Bad readings so far."""
        return self.sensor_check.faults

    def _control(self, reading: SensorReading) -> np.ndarray:
        """The walking controller's cycle on a checked reading (may raise; :meth:`step` catches)."""
        cfg, t, clock = self.config, reading.time_s, time.perf_counter_ns
        t0 = clock()
        state = self.estimator.update(reading)                      # sensors -> estimate
        t1 = clock()
        weight = self.swing.weight_n = self.model_error.weight_n   # the estimated weight [N] (last cycle's)
        dofs = self.swing.observed_dofs(t)                          # gait sequencer: touchdown, readiness
        touchdown = self.swing.touchdown(state, reading, None if dofs is None else self.estimator.momentum(dofs))
        if self.dcm is None:
            self._hold_lift_off(t, state)
        elif not touchdown:
            self.dcm.wait_for_touchdown(t, self.control_period_s, state.sole_centres)
        if self.sequencer.update(t, touchdown, ready=self._converged()):
            self.enter_phase(t, state)
        elif self.quasi_dynamic:
            self._quasi_dynamic_switch(t, state)
        phase, elapsed = self.sequencer.phase, self.sequencer.elapsed_s(t)
        bounds = corner_bounds(phase, elapsed, weight, cfg.corner_force_floor_n, self.ramp_s, self.landed,
                               self._ramp_bounds)
        sup = bounds.supporting
        t2 = clock()
        reference, dcm = self._reference, self.dcm                  # (1a) CoM reference, in G
        if dcm is None:
            self.com_segment.desired_into(t, state.sole_centres, reference)
            t3 = clock()
            f_p, cop = self.regulator.update(reference, state.com, state.com_vel, state.corners, state.corner_vel,
                                             sup, self.model_error)  # (1b), low-passed, + the weight and CoP-offset estimate
        else:  # the dynamic gait: its DCM reference and law, one call (docs/design.md, "Dynamic walking (DCM)")
            t3 = clock()
            recovery, remaining_s = self.recovery, -1.0  # the touchdown DCM error is predicted in the same call
            if recovery is not None and phase.kind == SINGLE and self.swing.swinging:
                remaining_s = recovery.remaining_s(elapsed, phase.duration_s)
            f_p, cop = dcm.update(t, state, sup, self.model_error, reference, remaining_s)
            if remaining_s >= 0.0:
                recovery.update(dcm.largest_error_m, elapsed, phase.duration_s, t, phase.other, self.swing)
        regulator = self.regulator if dcm is None else dcm.regulator
        lower = bounds.lower
        if dcm is None and cfg.floor_relief_least < 1.0:  # the floor gives way while the CoP asked for is outside
            # (controller/static_gait/floor_relief.py; the static and quasi-dynamic gaits only)
            self.floor_scale = s = floor_scale.unchecked(regulator.corner_loads, state.corners_from_com, cop, self.floor_scale,
                                                         cfg.floor_relief_start_m, cfg.floor_relief_span_m,
                                                         cfg.floor_relief_least, self._floor_rate)
            if s < 1.0:
                lower = np.multiply(lower, s, out=self._lower)
            if s < 1.0 or self._gains is not self._torque_gains:  # the trunk's PD gives way with it
                both = bounds.feet[0] and bounds.feet[1]  # in single support it cost backward pushes: kept there
                self._gains = trunk_gains(self._torque_gains, self._gains_now, s if both else 1.0,
                                          cfg.floor_relief_least, cfg.floor_relief_trunk_least)
        t4 = clock()
        sol = self.distribute(state.corners_from_com, f_p, cop, lower, bounds.upper, self.weights,
                              self.vertical_solver)  # (1c)
        t5 = clock()
        fz = sol.forces[:, 2]                                       # (1d) eq. (6) + trunk moment + swing top-up
        tau = np.empty(12)
        self._yaw[Y_TIME] = t  # the kernel evaluates the trunk's yaw reference at it
        cycle_torques.unchecked(tau, state.corner_minus_com_jac, sol.forces, self.active, self.estimator.dof_adr,
                                reading.joint_pos_rad, reading.joint_vel_rad_s, cfg.joint_damping_nms_rad,
                                state.trunk_rpy, state.trunk_rate, sup, phase.swing_index, state.com_jac,
                                weight - f_p[2], self._gains, self._yaw)
        t6 = clock()
        self.swing.add_torque(tau, t, state, reading)              # (2) swing leg (clamped by step)
        regulator.loads_applied(fz)
        self.odometry.update(state.sole_centres, state.com, fz, sup)
        self._record(phase, state, reference[ct.REF_POS], cop, fz, sup, f_p)
        t7 = clock()
        self.block_ns = (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5, t7 - t6)
        return tau

    # ---------------------------------------------------------------- phase entry
    def enter_phase(self, t: float, state: KinematicState) -> None:
        """Set up the sequencer's current phase at ``t``: the CoM segment, and at lift-off the swing."""
        cfg, phase = self.config, self.sequencer.phase
        if phase.kind == SINGLE:
            self.landed = None
            current = self._current_desired_rel(t, state, phase.stance)
            self.com_segment = ct.hold(phase.stance, t, current if current is not None else self._stance_goal(phase.stance))
            goal_yaw = self.sequencer.planned_yaw_rad(phase.foothold)
            self.swing.start(t, phase.other, phase.stance, self._foothold_offset(phase), state,
                             phase.duration_s, self.estimator.foot_rotation(phase.other), goal_yaw)
            if self.drive_yaw:  # the trunk turns over the swing to between the stance foot and the foothold
                stance_yaw = self.sequencer.planned_yaw_rad(self.sequencer.stance_foothold(phase))
                self.trunk_yaw.swing(t, phase.duration_s, stance_yaw, goal_yaw)
            if self.recovery is not None:
                seq = self.sequencer
                last = seq.index + 1 < len(seq.phases) and seq.phases[seq.index + 1].to_midpoint
                self.recovery.reset(self.swing.goal_rel_stance(), seq.planned_yaw_rad(seq.stance_foothold(phase)), last)
            return
        # double support: transfer from the loaded foot (anchor) toward `other`
        self._waited_s = 0.0
        self.landed = phase.other if self.swing.swinging else None
        if self.swing.swinging:
            self.swing.land(t)
        anchor, target = phase.stance, phase.other
        start = self._current_desired_rel(t, state, anchor)
        if start is None:  # first cycle: start from where the CoM is
            start = state.com - state.sole_centres[anchor]
        if phase.to_midpoint:
            goal = np.array([0.0, 0.0, cfg.com_height_m])
        else:
            goal = self._stance_goal(target)
        duration = phase.duration_s if np.isfinite(phase.duration_s) else self.gait.double_support_s
        if self.quasi_dynamic:  # a short double support still moves the CoM this slowly; its lift-off waits for it
            duration = max(duration, cfg.quasi_dynamic_transfer_s)
        self.com_segment = ct.ComSegment(anchor=anchor, t0_s=t, duration_s=duration, start_rel_anchor=start,
                                         goal_rel_target=goal, target=target,
                                         target_rel_anchor_entry=state.sole_centres[target] - state.sole_centres[anchor],
                                         midpoint=phase.to_midpoint, profile=cfg.com_profile)

    def _foothold_offset(self, phase) -> np.ndarray:
        """The swing's goal from the stance sole [m]: the plan's, or with a goal the planned
        foothold from where the odometry has the stance foot (so each step corrects the drift
        of the steps before it; blind: at the stance foot's height)."""
        if self.gait.goal is None or not self.odometry.started:
            return self.sequencer.foothold_offset(phase)
        offset = self.sequencer.plan.positions[phase.foothold] - self.odometry.feet[phase.stance]
        offset[2] = 0.0
        return offset

    def _hold_lift_off(self, t: float, state: KinematicState) -> None:
        """The foot that lifts next is unloaded (its corner bounds ramp to zero over the last
        ``ramp_s`` of the double support) and lifted only while the capture point is where
        single support needs it: within ``lift_off_capture_tolerance_m`` of the desired one
        (static gait: r_d + v_d / omega of the CoM reference of last cycle; quasi-dynamic
        gait: the end of the CoM segment, the next foot's goal once the CoM has left the
        loaded foot, as its transfer may outlast the double support). Otherwise the phase
        clock runs back (at the rate it runs), so the foot is loaded again along its ramp and
        the lift-off waits, for at most
        ``lift_off_max_wait_s``; the CoM reference goes on to its goal meanwhile. In a double
        support shorter than two ramps the clock never runs back into the first
        ``ramp_s``, where the foot that just landed is still being loaded. A push in
        double support then delays the step instead of toppling the robot; so does a CoM
        that lags its reference (e.g. a rocker board that tips under the robot)."""
        cfg, seq = self.config, self.sequencer
        phase = seq.phase
        if phase.kind != DOUBLE or phase.lifts_next is None or self._waited_s >= cfg.lift_off_max_wait_s:
            return
        # the lifting foot's ramp starts here; the clock never runs back into the landed foot's ramp
        ramp = self.ramp_s
        earliest = max(phase.duration_s - ramp, min(ramp, phase.duration_s) if self.landed is not None else 0.0)
        if seq.elapsed_s(t) < earliest:
            return
        reference = self._reference
        if self.quasi_dynamic:
            seg, reference = self.com_segment, self._goal
            seg.desired_into(seg.t0_s + seg.duration_s, state.sole_centres, reference)
        self.lift_off_error_m = error = capture_error.unchecked(reference, state.com, state.com_vel, state.corner_vel,
                                                      int(phase.lifts_next.other), self._omega)
        if error > cfg.lift_off_capture_tolerance_m:
            seq.hold_back(2.0 * self.control_period_s, t, earliest)  # back one period, and the one to come
            self._waited_s += self.control_period_s

    def _converged(self) -> bool:
        """Quasi-dynamic gait: single support starts only once the CoM has caught up (the
        regulator's horizontal error last cycle)."""
        if not self.quasi_dynamic or self.com_segment is None:
            return True
        return self.regulator.converged(QD_CONVERGED_M)

    def _quasi_dynamic_switch(self, t: float, state: KinematicState) -> None:
        """Paper III-C: once the estimated CoM leaves the loaded foot during a transfer, the
        desired CoM jumps to the centre of the next supporting foot."""
        phase, seg = self.sequencer.phase, self.com_segment
        if phase.kind != DOUBLE or phase.to_midpoint or phase.stance == phase.other or seg.duration_s <= 0.0:
            return
        anchor = phase.stance
        if ct.com_outside_foot(state.com, state.corners[4 * anchor:4 * anchor + 4]):
            self.com_segment = ct.hold(phase.other, t, self._stance_goal(phase.other))

    def _stance_goal(self, side: Foot) -> np.ndarray:
        """The CoM goal over a stance foot: its stable region (static) or near its centre
        (quasi-dynamic: ``quasi_dynamic_inward_m`` toward the other foot)."""
        cfg = self.config
        if self.quasi_dynamic:
            goal = ct.stance_target(side, 0.0, cfg.quasi_dynamic_inward_m, cfg.com_height_m)
        else:
            goal = ct.stance_target(side, self._travel_sign * cfg.stance_com_forward_m, cfg.stance_com_inward_m,
                                    cfg.com_height_m)
        if self.drive_yaw:  # in the foot's heading (it has turned)
            turned_xy(goal, matrix_to_rpy(self.estimator.foot_rotation(side))[2])
        if cfg.stance_goal_shift_limit_m > 0.0:  # the true CoM onto the goal, not the estimate
            # (docs/design.md, "Weight and CoP-offset estimate")
            goal[:2] += offset_shift(self.model_error.accel, cfg.com_height_m / self.gravity_m_s2,
                                     cfg.stance_goal_shift_limit_m)
        return goal

    def _current_desired_rel(self, t: float, state: KinematicState, foot: Foot) -> np.ndarray | None:
        """The desired CoM now, relative to ``foot``, for continuity across a phase change."""
        seg = self.com_segment
        if seg is None:
            return None
        rel, _, _ = seg.desired(t, state.sole_centres[seg.target] - state.sole_centres[seg.anchor])
        return state.sole_centres[seg.anchor] + rel - state.sole_centres[foot]

    def _record(self, phase, state, com_d, cop, fz, sup, f_p) -> None:
        """The log's view of this cycle (valid until the next; its derived values are cached on first read)."""
        self.diag.record(phase.support, phase.step, state.corners, com_d, state.com, cop, fz, sup, f_p)
