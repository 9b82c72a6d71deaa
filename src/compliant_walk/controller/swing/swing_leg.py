"""(2) The swing-leg controller: trajectory (2a), inverse kinematics (2b), joint servo (2c),
and touchdown found from the measured joint torques (no sole sensors; touchdown_detector.py).

The swing leg's torque is the CoM controller's output for its joints (eq. 6, which
compensates its gravity) plus the PD computed here. At touchdown the PD is faded out, not
carried into double support, so the leg does not keep pressing toward a planned height
that the ground has already stopped it above (docs/design.md, "Why the swing PD drops at touchdown").
"""

from __future__ import annotations

import mujoco
import numpy as np

from compliant_walk.controller.estimation.estimation import KinematicState
from compliant_walk.controller.interface.enums import Foot
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.kernels.cubic import cubic_blend, ramp
from compliant_walk.controller.kernels.filters import alpha_of
from compliant_walk.controller.kernels.records import new_record
from compliant_walk.controller.kernels.rotations import matrix_to_rpy
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.swing import differential_ik as dik
from compliant_walk.controller.swing import retarget as rt
from compliant_walk.controller.swing import swing_cycle as sc
from compliant_walk.controller.swing.differential_ik import leg_ik
from compliant_walk.controller.swing.joint_servo import SERVO, SwingServo
from compliant_walk.controller.swing.swing_ik import LegIK
from compliant_walk.controller.swing.swing_momentum import LEG_CHAIN, new_chain
from compliant_walk.controller.swing.swing_trajectory import CLIMB_MIN_RISE_M, SwingTrajectory, new_sole_reference
from compliant_walk.controller.swing.touchdown_detector import TouchdownDetector
from compliant_walk.errors import ConfigError
from compliant_walk.robot import names
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames

CLIMB_CLEARANCE_M = 0.001  # the dynamic gait's climb: the sole this far above a higher goal before it moves on (2 cm fell)
# with ``predict_anchor``, whether a leg the differential IK solves predicts its anchor too (swing_cycle.sole_target):
# not, since the G1's derived dynamic gait walks with the low-passed anchor, whose lag puts each foot v tau (3 cm)
# beyond its planned foothold, and falls with the prediction (docs/design.md, "Swing IK for any leg")
DIFFERENTIAL_PREDICTS_ANCHOR = False


class SwingLeg:
    """One swing at a time: call :meth:`start` at lift-off, then :meth:`touchdown` and
    :meth:`add_torque` every cycle; :meth:`land` at touchdown."""

    def __init__(self, model: mujoco.MjModel, config: ControllerConfig, lift_height_m: float,
                 control_period_s: float, dof_adr: np.ndarray, robot: RobotNames = TAEMU_NAMES,
                 predict_anchor: bool = False, drive_yaw: bool = False):
        """``dof_adr``: (12,) each joint's column in
        the Jacobians (order names.JOINTS); ``predict_anchor``: the stance anchor's filter
        moves with the stance sole's velocity (swing_cycle.py; the dynamic gait; for a leg the
        differential IK solves, only with DIFFERENTIAL_PREDICTS_ANCHOR), and a swing
        to a higher goal climbs first (swing_trajectory.py); ``drive_yaw``:
        the hip yaw is free and servoed to turn the foot to its foothold's yaw (the closed-form
        IK only, with the hip yaw axis through the hip point; docs/design.md, "Turning")."""
        cfg = config
        self.config = cfg
        self.horizontal_fraction = cfg.swing.horizontal_fraction  # the next swings' (dcm/slip_watch.py may raise it)
        self.lift_height_m = lift_height_m
        self.period_s = control_period_s
        self.ik = [leg_ik(model, s, robot) for s in names.SIDES]
        self.servo = SwingServo(kp=np.array(cfg.swing.kp, dtype=float), kd=np.array(cfg.swing.kd, dtype=float),
                                soften_from=cfg.swing.soften_from, leg_scale=cfg.swing.soften_leg_scale,
                                ankle_scale=cfg.swing.soften_ankle_scale, ramp_in_s=cfg.swing.pd_ramp_s)
        self._anchor_alpha = alpha_of(cfg.swing.anchor_filter_s, control_period_s)
        self._climb_m = CLIMB_CLEARANCE_M if predict_anchor else 0.0
        self.trajectory: SwingTrajectory | None = None
        self.side: Foot | None = None    # swinging leg, or the last one while its PD fades out
        self.stance: Foot | None = None
        self.landed_at_s = 0.0
        self.lowered_m = 0.0  # how far this swing's foothold was lowered below the planned one (reach_down) [m]
        self.followed_m = 0.0  # how far follow_ground raised this swing's goal above the plan's [m] (start_goal)
        self.reached_m = 0.0  # how far its reach has gone: the CoM reference's lowering (reach_down) [m]
        self._reach_servo = new_record(SERVO)  # the servo's gains while reaching (reach_down), its softening undone
        self._servo_now = None  # the servo record this cycle's PD uses (None: self.servo's)
        self._record = new_record(sc.SWING)  # swing_cycle's buffer (swing_cycle.SWING), its fields by name:
        self._swing = b = self._record[0]
        self._anchor = b.anchor  # a view
        self._scratch = new_sole_reference()  # the feedforward's planned references (swing_cycle.planned_joints)
        self._reference = new_sole_reference()  # (2a) this cycle's sole reference (swing_trajectory.SOLE_REFERENCE)
        self._sole_pos, self._sole_rpy = self._reference[0].pos, self._reference[0].rpy  # views
        self._shift = rt.new_shift()  # a retarget's (retarget.SHIFT)
        self._shift_to_s = self._shift["to_s"]  # (1,) a view: when its shift is done [s after lift-off]
        self.last_pd = b.pd  # the swing PD of the last swing cycle [N m] (faded out after touchdown)
        self._q_des = b.q_des  # a view: the differential IK's targets [rad]
        self._has_prev = self._record["has_prev"]  # (1,) a view: read by index, not as a record attribute (us each)
        self._closed_form = [isinstance(ik, LegIK) for ik in self.ik]  # per leg: False for the differential IK
        # ... as swing_cycle.lift_off takes them: thigh, shank, reach, hip (3), sole (3) [m] (empty: the differential IK)
        self._leg_geometry = [np.array([ik.thigh_m, ik.shank_m, ik.max_reach_m, *ik.hip_in_trunk_m, *ik.sole_in_foot_m])
                              if isinstance(ik, LegIK) else np.empty(0) for ik in self.ik]
        b.alpha, b.period, b.ramp_in = self._anchor_alpha, control_period_s, cfg.swing.pd_ramp_s
        # per leg, swing_cycle.SWING's ``predict`` (set at lift-off)
        self._predict = [1 if predict_anchor and (closed or DIFFERENTIAL_PREDICTS_ANCHOR) else 0
                         for closed in self._closed_form]
        if drive_yaw and not all(isinstance(ik, LegIK) and ik.yaw_through_hip for ik in self.ik):
            raise ValueError("driving the hip yaw needs the closed-form IK with the hip yaw axis through the hip point")
        self.drive_yaw = drive_yaw
        b.drive_yaw = 1 if drive_yaw else 0
        # the swing leg's centroidal angular momentum rate for the DCM law (swing_momentum.py), from the
        # closed-form IK's planned joints (a leg the differential IK solves has none)
        scale = cfg.dcm.swing_momentum
        if scale > 0.0 and not all(self._closed_form):
            raise ConfigError(f"{scale!r}: the swing momentum needs the closed-form swing IK's planned joints, and "
                              f"this robot's legs take the differential IK; valid here: 0", key="controller.dcm_swing_momentum")
        self._chain = new_chain(model, robot) if scale > 0.0 else new_record(LEG_CHAIN)
        b.momentum = scale
        b.momentum_alpha = alpha_of(cfg.dcm.swing_momentum_filter_s, control_period_s)
        # the swing leg's k_dot in G [N m], 0 when not swinging: where the swing cycle writes it (the dynamic gait
        # hands the DCM law's field, dcm_regulator.DCM_LAW's ``moment``, with use_momentum_buffer)
        self.momentum_rate = np.zeros(3)
        b.yaw_kp, b.yaw_kd = cfg.swing.yaw_kp_nm_rad, cfg.swing.yaw_kd_nms_rad
        b.climb = self._climb_m
        self._legs = [slice(names.LEG * side + 1, names.LEG * side + names.LEG) for side in Foot]  # active joints of a leg
        self._first_joint = [names.LEG * int(side) + 1 for side in Foot]  # a leg's first active joint (the hip roll)
        self._leg_dofs = [np.ascontiguousarray(dof_adr[leg], dtype=np.int64) for leg in self._legs]
        self.detector = TouchdownDetector(cfg, control_period_s, self._legs, self._leg_dofs)

    def use_momentum_buffer(self, buffer: np.ndarray) -> None:
        """Write the swing leg's centroidal angular momentum rate into ``buffer`` (3,) [N m] from now
        (zeroed now, at each lift-off and touchdown)."""
        if buffer.shape != (3,) or buffer.dtype != np.float64:
            raise ValueError(f"the momentum buffer must be a float64 array of shape (3,), got {buffer.dtype} {buffer.shape}")
        buffer[:] = 0.0
        self.momentum_rate = buffer

    @property
    def force_estimate(self) -> np.ndarray:
        """The touchdown observer's sole force estimate of the last cycle [N] (zeros: none)."""
        return self.detector.force_estimate

    @property
    def swinging(self) -> bool:
        return self.trajectory is not None

    @property
    def sole_target(self) -> tuple[np.ndarray, np.ndarray]:
        """The last swing cycle's sole target in G (swing_cycle.sole_target, for either IK): the
        sole centre [m] and its roll, pitch, yaw [rad], read-only views."""
        pos, rpy = self._sole_pos.view(), self._sole_rpy.view()
        pos.flags.writeable = rpy.flags.writeable = False
        return pos, rpy

    def start(self, t: float, swing: Foot, stance: Foot, goal_rel_stance: np.ndarray, state: KinematicState,
              duration_s: float, swing_foot_rot: np.ndarray, goal_yaw_rad: float = 0.0) -> None:
        """Lift-off: a trajectory from where the foot is now (``swing_foot_rot``: its
        orientation in G) to the planned foothold (``goal_yaw_rad``: its yaw in G, where the
        hip yaw is driven; the foot turns the shorter way to it)."""
        roll, pitch, yaw = matrix_to_rpy(swing_foot_rot)
        turn = goal_yaw_rad - yaw
        start = state.sole_centres[swing] - state.sole_centres[stance]
        goal, climb_m = self.start_goal(start, goal_rel_stance)
        self.followed_m = max(float(goal[2]) - float(goal_rel_stance[2]), 0.0)
        self.trajectory = traj = SwingTrajectory(
            t0_s=t, duration_s=duration_s, start=start, goal=goal, lift_height_m=self.lift_height_m,
            horizontal_fraction=self.horizontal_fraction, start_roll_pitch=np.array([roll, pitch]),
            climb_clearance_m=climb_m)
        self.side, self.stance = swing, stance
        scalars = (yaw, yaw + np.arctan2(np.sin(turn), np.cos(turn)), climb_m, traj.duration_s,  # sc.LIFT_OFF
                   traj.lift_height_m, traj.horizontal_fraction, int(stance), self._first_joint[swing])
        sc.lift_off.unchecked(self._record, np.array(scalars, dtype=float), traj.start, traj.goal,
                              traj.start_roll_pitch, self._leg_geometry[swing])  # swing_cycle's fields of this swing
        self._swing.predict = self._predict[swing]
        rt.clear_shift(self._shift)
        self.lowered_m = self.reached_m = 0.0
        self._servo_now = None
        self.detector.start(climb_m > 0.0 and traj.goal[2] - traj.start[2] > CLIMB_MIN_RISE_M, traj.horizontal_fraction)
        self._anchor[:] = state.sole_centres[stance]
        self.momentum_rate[:] = 0.0

    def start_goal(self, start_rel_stance: np.ndarray, goal_rel_stance: np.ndarray) -> tuple[np.ndarray, float]:
        """This swing's goal from the stance sole [m] and its climb's clearance [m] (0: no climb).

        With ``swing_follow_ground``, a stance sole more than ``CLIMB_MIN_RISE_M`` above (below)
        the swing sole at lift-off is a step the ground rose (fell) that the next foothold may
        repeat, or not: the goal is raised by ``follow_ground_share`` of it (0.5 by default,
        midway between the ground going on as it went and the ground levelling off, so the sole
        lands at most half a rise from where it meets the ground either way; 1 expects each
        tread as far above the last). Such a swing climbs first only with
        ``follow_ground_climbs`` (its goal is a guess, not a platform felt)."""
        goal = np.asarray(goal_rel_stance, dtype=float)
        rise = -float(start_rel_stance[2])
        params = self.config.swing
        if not params.follow_ground or abs(rise) <= CLIMB_MIN_RISE_M:
            return goal, self._climb_m
        goal = goal.copy()
        goal[2] += params.follow_ground_share * rise
        return goal, (self._climb_m if params.follow_ground_climbs else 0.0)

    def goal_rel_stance(self) -> np.ndarray:
        """(3,) where this swing now lands, from the stance sole [m]: its goal plus any retarget's shift."""
        goal, shift = self._swing.goal.copy(), self._shift[0].p1
        goal[0] += shift[0]
        goal[1] += shift[1]
        goal[2] += 0.0  # the shift is horizontal
        return goal

    def retarget(self, t: float, goal_rel_stance: np.ndarray, by_s: float) -> None:
        """Move this swing's goal (x, y from the stance sole [m]) from now, smoothly, to be
        there ``by_s`` [s] after lift-off (docs/design.md, "Stepping to recover")."""
        traj = self.trajectory
        if traj is None:
            return
        shift = np.asarray(goal_rel_stance, dtype=float)[:2] - self._swing.goal[:2]
        rt.retarget(self._shift, t - traj.t0_s, by_s, shift)

    def land_by(self, t: float, goal_rel_stance: np.ndarray, after_s: float) -> None:
        """Retarget to ``goal_rel_stance`` (x, y from the stance sole [m]) and touch down there
        ``after_s`` [s] from now instead of at the end of the planned swing (step-timing
        adaptation: retarget.land_by)."""
        traj = self.trajectory
        if traj is None:
            return
        elapsed = t - traj.t0_s
        self.retarget(t, goal_rel_stance, elapsed + after_s)
        rt.land_by(self._shift, elapsed, elapsed + after_s, self._swing.goal)

    def keep_clear(self, min_width_m: float, foot_length_m: float, foot_width_m: float,
                   start_m: tuple[float, float] = (0.0, 0.0)) -> None:
        """For this swing: keep its sole beside the stance sole on the way (retarget.keep_clear)."""
        if self.trajectory is not None:
            rt.keep_clear(self._shift, 1.0 if self.side == Foot.LEFT else -1.0, min_width_m, foot_length_m, foot_width_m,
                          start_m)

    def land(self, t: float) -> None:
        """Touchdown (planned or found): stop tracking; the PD fades out from here."""
        self.trajectory = None
        self.landed_at_s = t
        self.momentum_rate[:] = 0.0

    def reach_down(self, t: float, most_m: float = float("inf")) -> bool:
        """A swing whose time is up and whose foot is not yet felt on the ground reaches down
        for it: ``reached_m`` goes to ``touchdown_reach_down_m`` along a cubic blend over the
        swing's own duration (the gait lowers its CoM reference by as much), and the foothold is
        lowered by as much but never by more than ``most_m`` [m], how far the hip has come down
        (the gait's estimated CoM): the leg keeps the reach it had at the planned foothold, so it
        neither straightens nor pulls the sole back. The gains come back from their touchdown
        softening over ``swing_pd_ramp_s`` (the PD's ramp-in): the sole is in the air and must
        stay over its foothold and flat (soft, it swung 2-4 cm back and forth and landed short).
        True while it may still reach (a gait then holds its single support once its time is up,
        static_gait.py); False when off, not swinging or at its lowest."""
        traj, reach_m = self.trajectory, self.config.touchdown.reach_down_m
        if traj is None or reach_m <= 0.0:
            return False
        blend, _, _ = cubic_blend(t - traj.t0_s - traj.duration_s, traj.duration_s)
        if self._servo_now is None:
            self._reach_servo[0] = self.servo.record[0]
            self._servo_now = self._reach_servo
        gains, reaching = self.servo.record[0], self._reach_servo[0]
        back = ramp(t - traj.t0_s - traj.duration_s, self.servo.ramp_in_s)  # as the PD's ramp-in at lift-off
        for j in range(len(gains.soften_to)):  # each joint's touchdown scale (joint_servo.SERVO's soften_to) back to 1
            reaching.soften_to[j] = gains.soften_to[j] + back * (1.0 - gains.soften_to[j])
        self.reached_m = blend * reach_m
        self.lowered_m = min(self.reached_m, max(most_m, 0.0))
        self._swing.goal[2] = traj.goal[2] - self.lowered_m
        return blend < 1.0

    def expect_less(self, share: float) -> None:
        """A late touchdown (dcm_gait.wait_for_touchdown) of a swing whose goal ``follow_ground``
        raised: the goal comes back down toward the plan's, ``share`` (0-1) of the way along a
        cubic, so a rise expected and not there (the top of a flight of stairs) is met by the foot
        coming down to it rather than by a double support that starts with the foot in the air."""
        traj = self.trajectory
        if traj is None or self.followed_m <= 0.0:
            return
        blend, _, _ = cubic_blend(share, 1.0)  # clamped to [0, 1]
        self._swing.goal[2] = traj.goal[2] - blend * self.followed_m

    def observed_dofs(self, t: float) -> np.ndarray | None:
        """The swing leg's five Jacobian columns while the touchdown observer runs (late in the
        swing), else None: the caller then hands :meth:`touchdown` their momentum."""
        if self.trajectory is None:
            return None
        return self.detector.observed_dofs(self.trajectory.phase(t), self.side)

    def touchdown(self, state: KinematicState, reading: SensorReading, momentum: np.ndarray | None,
                  weight_n: float) -> bool:
        """Is the foot pressing on something? (TouchdownDetector.touchdown, from measured torques
        only: ``momentum`` is the generalised momentum M[dofs, :] qvel [kg m^2/s] of the columns
        :meth:`observed_dofs` gave, None when it gave None; ``weight_n``: the robot's weight [N].)"""
        if momentum is None:
            return self.detector.no_observation()
        return self.detector.touchdown(state, reading, momentum, weight_n, self.side, self.trajectory.duration_s,
                                       self._shift_to_s[0])

    def add_torque(self, tau: np.ndarray, t: float, state: KinematicState, reading: SensorReading) -> None:
        """Add the swing PD (or its fade-out after touchdown) to ``tau`` (12,) [N m]."""
        if self.side is None:
            return
        leg = self._legs[self.side]
        if self.trajectory is None:  # landed: fade the PD out, do not press on
            fade = 1.0 - ramp(t - self.landed_at_s, self.config.swing.pd_ramp_s)
            if fade > 0.0:
                tau[leg] += fade * self.last_pd
                if self.drive_yaw:
                    tau[names.LEG * int(self.side)] += fade * self._swing.yaw_pd
            return
        side = self.side
        if not self._closed_form[side]:  # the differential IK (differential_ik.differential_cycle)
            self._swing_steps(tau, t, state, reading, leg)
            return
        sc.swing_cycle.unchecked(t - self.trajectory.t0_s, self._record, self._shift, self._reference,
                                 self._servo_record(), state.record, tau, self._scratch, self._chain,
                                 self.momentum_rate)  # (2a)-(2c)

    def _servo_record(self) -> np.recarray:
        """The servo's record this cycle's PD uses: its own, or while reaching down the copy with
        the softening undone (reach_down)."""
        return self.servo.record if self._servo_now is None else self._servo_now

    def _swing_steps(self, tau: np.ndarray, t: float, state: KinematicState, reading: SensorReading, leg: slice) -> None:
        """(2a)-(2c) as swing_cycle does them, for a leg whose IK is not the closed-form kernel's
        (without a slow actuator's feedforward, which needs the closed-form IK: the servo's PD alone)."""
        traj, ik = self.trajectory, self.ik[self.side]
        elapsed = t - traj.t0_s
        if ik.compiled:  # the whole cycle in one kernel
            if not dik.differential_cycle.unchecked(elapsed, self._record, self._shift, state.record,
                                                    self._servo_record(), ik.buffers, tau, self._reference):
                raise np.linalg.LinAlgError("Singular matrix")
            return
        sc.sole_target.unchecked(elapsed, self._record, self._shift, state.record, self._reference)  # (2a)
        if not self._has_prev[0]:  # a new swing: from the leg as it stands, not from the last swing's landing
            ik.seed(reading.joint_pos_rad[leg])
        ik.solve_sole_in_g(self._sole_pos, self._sole_rpy, state.trunk_rot, self._q_des)  # (2b)
        sc.servo_cycle.unchecked(elapsed, self._record, self._servo_record(), state.record, tau)  # (2c)
