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
from operator import attrgetter

import mujoco
import numpy as np

from compliant_walk.controller.blocks import Blocks, build_blocks, limits_of
from compliant_walk.controller.estimation.estimation import KinematicState
from compliant_walk.controller.estimation.odometry import LegOdometry
from compliant_walk.controller.forces.contact_schedule import corner_bounds, leaving_top_up, ramp_buffer
from compliant_walk.controller.forces.force_distribution import distribute_forces
from compliant_walk.controller.forces.toe_off import ToeOff
from compliant_walk.controller.interface.diagnostics import Diagnostics
from compliant_walk.controller.interface.enums import SINGLE, Foot
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.params.config import ControllerConfig, GaitParams, default_config
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.controller.planning.gait_sequencer import SETTLE_S
from compliant_walk.controller.planning.reach import LegGeometry
from compliant_walk.controller.planning.velocity_planner import VelocityCommand
from compliant_walk.controller.safety.safety_layer import SafetyLayer, SafetyStatus
from compliant_walk.controller.safety.sensor_check import SafetyLimits
from compliant_walk.controller.torques.joint_torques import N_CORNERS, add_top_up, cycle_torques
from compliant_walk.controller.warm_up import warm_up as warm_up_kernels
from compliant_walk.errors import ConfigError
from compliant_walk.robot import load_robot_model, require_id
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames

BLOCKS = ("estimation", "gait", "com_trajectory", "com_regulator", "force_distribution", "joint_torques", "swing_leg")
Observer = Callable[[SensorReading, np.ndarray], None]


class CompliantWalkController(SafetyStatus):
    """Maps one :class:`SensorReading` to 12 joint torques [N m] per call of :meth:`step`."""

    def __init__(self, gait: GaitParams, config: ControllerConfig | None = None,
                 model: mujoco.MjModel | None = None, control_period_s: float = 0.002, warm_up: bool = True,
                 limits: SafetyLimits | None = None, robot: RobotNames = TAEMU_NAMES, steerable: bool = False):
        """``config``: unset, the gains of the gait's mode (``default_config(gait.mode)``, as a
        scenario file without a ``[controller]`` table gets on TaeMu).
        ``warm_up``: call every compiled kernel once now (once per process), so that the
        first cycle costs what the others do (see controller/warm_up.py).
        ``limits``: what a reading may be and when to enter safe mode (controller/safety/safe_mode.py).
        ``robot``: the names in ``model`` (the shipped TaeMu's by default, with its model).
        ``steerable``: a dynamic plan of no steps stands with the dynamic gait, ready for
        :meth:`command` to start it (otherwise it stands as the static gait does, and the
        first command rebuilds the blocks)."""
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
        self._start(gait, config or default_config(gait.mode), steerable)
        if warm_up:
            warm_up_kernels(self)

    def _start(self, gait: GaitParams, config: ControllerConfig, steerable: bool = False) -> None:
        """Build every block a plan needs (all but the model and the safety layer), its clock unstarted."""
        self.blocks: Blocks = build_blocks(self.model, self.names, gait, config, self.control_period_s, steerable)
        self._ramp_bounds = ramp_buffer()  # where corner_bounds writes the bounds inside a ramp
        forces = self.blocks.config.forces  # a leaving foot on its toe line (forces/toe_off.py), or None
        self.toe_off = (ToeOff.of(self.model, self.names, forces.toe_off_margin_rad, forces.toe_off_push_nm_rad,
                                  self.blocks.strategy.ramp_s) if forces.toe_off else None)
        self.landed: Foot | None = None  # the foot that touched down at this double support's start
        self.odometry = LegOdometry()  # where the robot is in the walk's start frame, from its sensors
        self.diag = Diagnostics()  # what the last cycle computed, for the log only (the controller never reads it)
        self.block_ns: tuple[int, ...] = (0,) * len(BLOCKS)  # wall time of each block last cycle [ns]
        self.safety.wrap(self._control, self.blocks.estimator.state.record)

    gait = property(attrgetter("blocks.gait"), doc="The plan being walked (GaitParams).")
    config = property(attrgetter("blocks.config"), doc="The gains, fitted to the plan and the legs (ControllerConfig).")
    estimator = property(attrgetter("blocks.estimator"), doc="The kinematic estimator (estimation/estimation.py).")
    sequencer = property(attrgetter("blocks.sequencer"), doc="The gait sequencer (planning/gait_sequencer.py).")
    model_error = property(attrgetter("blocks.model_error"), doc="The weight and CoP offset (estimation/model_error.py).")
    swing = property(attrgetter("blocks.swing"), doc="The swing leg (swing/swing_leg.py).")
    strategy = property(attrgetter("blocks.strategy"), doc="The gait strategy (interface/gait.py).")

    # ---------------------------------------------------------------- lifecycle and hooks
    def reset(self, gait: GaitParams | None = None) -> None:
        """Start a new plan, ``gait`` (default: the last one given here or to the constructor,
        not resume()'s standing), from the robot's state at the next reading, whose time stamp
        may be anything (a clock restarting at 0 too): every block starts afresh, as in a new
        controller, but the model, the hooks and the sensor check's last good reading and fault
        count are kept (no warm-up runs). Leaves safe mode. Call it between two cycles with
        both feet on the ground (say, once :attr:`finished`). The dynamic gait starts from its
        own stance (its CoM height and step width): a reset into it from another gait is a
        ConfigError (it falls); stand in its pose and build a controller for it instead."""
        plan = gait if gait is not None else self._plan
        if plan.mode is GaitMode.DYNAMIC and self.gait.mode is not GaitMode.DYNAMIC:
            raise ConfigError(f"reset from the {self.gait.mode} gait into the dynamic gait: it starts from its own "
                              "stance (standing_pose with the dynamic gait) and a controller built for it",
                              key="gait.mode")
        self._plan = plan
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

    def command(self, vx_m_s: float, vy_m_s: float, yaw_rate_deg_s: float) -> None:
        """Steer the dynamic gait: walk at ``vx_m_s`` forward and ``vy_m_s`` to the left [m/s]
        (the midpoint of the soles, in the robot's heading frame) turning at ``yaw_rate_deg_s``
        [deg/s, counter-clockwise], from the next double support on (at once when standing);
        all zero: a closing step, then it stands on both feet until the next command. Call it
        between two cycles, at any time; from then on the plan's footholds are replanned each
        step (dcm/commanded_walk.py), the plan it was walking given up. Standing with a
        dynamic plan of no steps built without ``steerable``, the first command rebuilds the
        blocks (as :meth:`reset`).

        Raises:
            ConfigError: not the dynamic gait (the static gaits walk their offline plan), a
                value not finite or outside :attr:`command_limits` (the message gives the valid
                ranges), or a yaw rate with the hip yaws locked.
        """
        command = VelocityCommand(vx_m_s, vy_m_s, yaw_rate_deg_s)
        if self.gait.mode is not GaitMode.DYNAMIC:
            raise ConfigError(f"velocity commands steer the dynamic gait; the {self.gait.mode} gait walks its offline "
                              'plan (valid here: mode = "dynamic")', key="gait.mode")
        if command.yaw_rate_deg_s != 0.0 and not self.blocks.drive_yaw:
            raise ConfigError(f"yaw_rate_deg_s = {command.yaw_rate_deg_s!r}: turning needs the hip-yaw joints driven "
                              "(a scenario's [plant] lock_hip_yaw = false; ControllerConfig.torques.drive_hip_yaw); "
                              "valid here: 0", key="command.yaw_rate_deg_s")
        if self.blocks.commands is None:  # standing as the static gait does: stand with the dynamic one
            self.command_limits.check(command)
            self._start(self.gait, self.config, steerable=True)
        self.blocks.commands.set(command, self.safety.check.last_time_s)

    def known_external_force(self, force_n) -> None:
        """Tell the dynamic gait an external force on the robot, (3,) [N] in the estimate's world
        axes (x, y horizontal, z up), from the next cycle until changed or :meth:`reset` (zeros:
        none): the DCM law asks the ground for that much less (dcm/dcm_regulator.py). For a force
        the robot measures (a tether's load cell); a scenario's ``[[push]] known = true`` tells it a
        push, the upper bound of what a push observer could give.

        Raises:
            ConfigError: not the dynamic gait, or not 3 finite numbers.
        """
        if self.dcm is None:
            raise ConfigError(f"a known external force goes to the dynamic gait's DCM law; the {self.gait.mode} "
                              'gait has none (valid here: mode = "dynamic")', key="gait.mode")
        try:
            self.dcm.regulator.known_force(force_n)
        except ValueError as exc:
            raise ConfigError(str(exc), key="known_external_force") from None

    @property
    def command_limits(self):
        """The velocity commands the plan walks (planning/velocity_planner.py's CommandLimits)."""
        if self.blocks.commands is not None:
            return self.blocks.commands.limits
        legs = LegGeometry.from_model(self.model, self.names)
        return limits_of(self.gait, self.config, legs)

    @property
    def steps_completed(self) -> int:
        """The plan's steps walked so far (a step counts once its swing foot has landed)."""
        return self.sequencer.steps_completed()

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
        for observe in self._observers:
            observe(reading, tau)
        return tau

    def _control(self, reading: SensorReading) -> np.ndarray:
        """The walking controller's cycle (Fig. 2) on a checked reading (may raise; the safety layer catches)."""
        t, clock, b = reading.time_s, time.perf_counter_ns, self.blocks
        gait, seq, swing = b.strategy, b.sequencer, b.swing
        t0 = clock()
        state = b.estimator.update(reading)                              # sensors -> estimate
        t1 = clock()
        weight = b.model_error.weight_n                                  # the estimated weight [N] (last cycle's)
        dofs = swing.observed_dofs(t)                                    # gait sequencer: touchdown, lift-off
        touchdown = swing.touchdown(state, reading, None if dofs is None else b.estimator.momentum(dofs), weight)
        hold = gait.hold(t, state, touchdown) if seq.started else None  # the plan's clock starts at its first cycle
        if hold is not None:
            seq.hold_back(hold)
        if seq.update(t, touchdown, ready=gait.ready()):
            self.enter_phase(t, state)
        else:
            gait.within_phase(t, state)
        phase, elapsed = seq.phase, seq.elapsed_s(t)
        forces = b.config.forces
        bounds = corner_bounds(phase, elapsed, weight, forces.corner_floor_n, gait.ramp_s, self.landed,
                               self._ramp_bounds, gait.regulator.corner_loads if forces.ramp_from_load else None,
                               forces.heel_lead)
        if self.toe_off is not None and self.toe_off.update(phase, elapsed, state.joint_pos,
                                                            gait.regulator.corner_loads) >= 0:
            bounds = self.toe_off.bounds(bounds, elapsed)
        t2 = clock()
        gait.com_reference(t, state)                                     # (1a) CoM reference, in G
        t3 = clock()
        f_p, cop, lower = gait.ground_force(t, state, phase, elapsed, bounds)  # (1b) f_P, its CoP
        t4 = clock()
        sol = self._distribute(state.corners_from_com, f_p, cop, lower, bounds.upper, b.weights,
                               b.vertical_solver)                        # (1c)
        t5 = clock()
        fz, sup, tau = sol.forces[:, 2], bounds.supporting, np.empty(12)  # (1d) eq. (6) + trunk moment + swing top-up
        cycle_torques.unchecked(tau, b.torques, gait.trunk_gains, state.record, state.jacobians, sol.forces, sup,
                                phase.swing_index, weight - f_p[2], b.trunk_yaw.at(t) if b.drive_yaw else 0.0)
        leaving, share = leaving_top_up(bounds)                          # a leaving leg's part of the swing top-up
        if leaving >= 0:
            add_top_up.unchecked(tau, state.jacobians[N_CORNERS], b.estimator.dof_adr, leaving,  # the estimator's
                                 share * (weight - f_p[2]))  # (the torque record's field: the same, 3.6 us a read)
        if self.toe_off is not None:
            self.toe_off.add_push(tau, state.joint_pos)
        t6 = clock()
        swing.add_torque(tau, t, state, reading)                         # (2) swing leg (clamped by the safety layer)
        if b.friction is not None:                                       # the told joint friction, fed forward
            b.friction.add(tau, reading.joint_vel_rad_s)
        gait.regulator.loads_applied(fz)
        self.odometry.update(state.sole_centres, state.com, fz, sup)
        self.diag.record(phase.support, phase.step, state.corners, gait.com_desired, state.com, cop, fz, sup, f_p)
        t7 = clock()
        self.block_ns = (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5, t7 - t6)
        return tau

    def enter_phase(self, t: float, state: KinematicState) -> None:
        """Set up the sequencer's current phase at ``t``: at a lift-off the swing and the
        trunk's turn, at a touchdown the landing; then the gait's own part."""
        b = self.blocks
        seq, swing, phase = b.sequencer, b.swing, b.sequencer.phase
        if phase.kind == SINGLE:
            self.landed = None
            goal_yaw = seq.planned_yaw_rad(phase.foothold)
            by_odometry = ((b.gait.goal is not None or b.config.swing.goal_from_odometry)
                           and self.odometry.started)  # each step corrects the drift before it
            offset = (self.odometry.offset_to(seq.plan.positions[phase.foothold], phase.stance) if by_odometry
                      else seq.foothold_offset(phase))  # the swing's goal from the stance sole [m]
            swing.start(t, phase.other, phase.stance, offset, state,
                        phase.duration_s, b.estimator.foot_rotation(phase.other), goal_yaw)
            if b.drive_yaw:  # the trunk turns over the swing to between the stance foot and the foothold
                b.trunk_yaw.swing(t, phase.duration_s, seq.planned_yaw_rad(seq.stance_foothold(phase)), goal_yaw)
        else:  # double support: transfer from the loaded foot (anchor) toward `other`
            self.landed = phase.other if swing.swinging else None
            if swing.swinging:
                swing.land(t)
            if b.commands is not None and b.commands.active:  # replan the swings after it from the command
                b.commands.enter_double_support(t)
        b.strategy.enter_phase(t, state, phase, self.landed)
