"""The blocks of Fig. 2 that one plan needs, built afresh for each plan by :func:`build_blocks`.

The controller (controller.py) keeps its model, its safety layer and its hooks across plans;
everything a plan's cycle reads or advances (estimator, gait sequencer, model-error estimate,
swing leg, trunk yaw reference, the gait strategy, the force distribution's weights and solver,
the torque record) is one :class:`Blocks`, replaced whole by ``reset`` and ``resume``.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from compliant_walk.controller.dcm.commanded_walk import CommandedWalk
from compliant_walk.controller.dcm.dynamic_gait import DynamicGait
from compliant_walk.controller.estimation.estimation import KinematicEstimator
from compliant_walk.controller.estimation.imu_levelling import ImuLevelling
from compliant_walk.controller.estimation.model_error import ModelErrorEstimate
from compliant_walk.controller.forces.force_distribution import DistributionWeights, VerticalSolver
from compliant_walk.controller.interface.gait import Gait, GaitContext
from compliant_walk.controller.kernels.filters import alpha_of
from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.params.gait_region import check_fast_controller
from compliant_walk.controller.params.loop_design import design_loop
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.controller.planning.gait_sequencer import GaitSequencer
from compliant_walk.controller.planning.reach import LegGeometry, walking_config
from compliant_walk.controller.planning.velocity_planner import (
    CommandLimits,
    Reach,
    command_limits,
    narrowest_stance_m,
    widest_stance_m,
)
from compliant_walk.controller.static_gait.quasi_dynamic import QuasiDynamicGait
from compliant_walk.controller.static_gait.static_gait import StaticGait
from compliant_walk.controller.swing.swing_leg import SwingLeg
from compliant_walk.controller.torques.joint_friction import FrictionFeedForward
from compliant_walk.controller.torques.joint_torques import torque_gains, torque_record
from compliant_walk.controller.torques.turning import TrunkYawReference
from compliant_walk.robot.robot_names import RobotNames

YAW_LOCK_KP_NM_RAD, YAW_LOCK_KD_NMS_RAD = 200.0, 5.0  # holds the hip yaw should the plant not lock it
STRATEGIES: dict[GaitMode, type[Gait]] = {GaitMode.STATIC: StaticGait, GaitMode.QUASI_DYNAMIC: QuasiDynamicGait,
                                          GaitMode.DYNAMIC: DynamicGait}


def gravity_m_s2(model: mujoco.MjModel) -> float:
    """The magnitude of the model's gravity [m/s^2]; it must point down (-z)."""
    g = model.opt.gravity
    if g[0] != 0.0 or g[1] != 0.0 or not g[2] < 0.0:
        raise ValueError(f"the controller assumes gravity along -z, the model has {tuple(g)}")
    return float(-g[2])


def strategy_of(gait: GaitParams, steerable: bool = False) -> type[Gait]:
    """The gait strategy of ``gait.mode`` (a dynamic plan of no steps stands as the static gait
    does, unless ``steerable``: then the dynamic gait stands, for velocity commands to start it)."""
    standing = gait.mode is GaitMode.DYNAMIC and gait.steps == 0 and not steerable
    return StaticGait if standing else STRATEGIES[gait.mode]


@dataclasses.dataclass(frozen=True)
class Blocks:
    """One plan's blocks (each advances in place; the set is replaced whole for the next plan)."""

    gait: GaitParams  # the plan walked
    config: ControllerConfig  # the gains, fitted to the plan and the legs (planning/reach.py's walking_config)
    estimator: KinematicEstimator  # sensors -> estimate
    sequencer: GaitSequencer  # the plan's phases, touchdown and lift-off
    model_error: ModelErrorEstimate  # the weight and a steady CoP offset, from the CoM error
    swing: SwingLeg  # (2) the swing leg
    trunk_yaw: TrunkYawReference  # the trunk's turn over a swing (docs/design.md, "Turning")
    strategy: Gait  # (1a) and (1b): the gait's CoM or DCM reference and its ground force
    weights: DistributionWeights  # (1c)
    vertical_solver: VerticalSolver  # (1c)
    torques: np.recarray  # (1d) eq. (6)'s record (torques/joint_torques.py)
    drive_yaw: bool  # whether the hip yaw is driven (to turn), config.torques.drive_hip_yaw
    commands: CommandedWalk | None = None  # the dynamic gait's replanning on velocity commands
    friction: FrictionFeedForward | None = None  # the joints' told Coulomb friction (None: none told)


def build_blocks(model: mujoco.MjModel, names: RobotNames, gait: GaitParams, config: ControllerConfig,
                 period_s: float, steerable: bool = False) -> Blocks:
    """Every block ``gait`` needs on the robot ``model`` (named by ``names``) at ``config``'s gains, one
    cycle every ``period_s`` [s], each clock unstarted (``steerable``: see :func:`strategy_of`)."""
    config.check_mode(gait.mode)
    check_fast_controller(gait, config)
    legs = LegGeometry.from_model(model, names)
    cfg = walking_config(config, gait, legs)
    drive_yaw = cfg.torques.drive_hip_yaw
    if gait.turns and not drive_yaw:
        raise ValueError("a plan that turns needs the hip yaw driven (ControllerConfig.torques.drive_hip_yaw)")
    est = cfg.estimation
    levelling = ImuLevelling(window_s=est.level_window_s, min_deg=est.level_min_deg, max_deg=est.level_max_deg,
                             enabled=est.level_start)
    estimator = KinematicEstimator(model, gyro_alpha=alpha_of(est.gyro_filter_s, period_s), robot=names,
                                   levelling=levelling)
    sequencer = GaitSequencer(gait)
    mass_kg, g = estimator.total_mass_kg, gravity_m_s2(model)
    model_error = ModelErrorEstimate(
        mass_kg=mass_kg, gravity_m_s2=g, ki_xy=cfg.model_error.ki_xy, ki_z=cfg.model_error.ki_z,
        limit_xy_m_s2=cfg.model_error.integral_limit_m_s2, weight_fraction=cfg.model_error.weight_correction_limit,
        leak_s=cfg.model_error.leak_s, error_limit_m=cfg.com_regulator.error_limit_m, period_s=period_s)
    swing = SwingLeg(model, cfg, gait.lift_height_m, period_s, estimator.dof_adr, names,
                     predict_anchor=gait.mode is GaitMode.DYNAMIC, drive_yaw=drive_yaw)
    relief, trunk_kp, trunk_kd = None, cfg.torques.base_kp_nm_rad, cfg.torques.base_kd_nms_rad
    if not cfg.actuator.ideal:  # the light loops within the assumed loop's budget, the rest fed forward (params/loop_design.py)
        loop = design_loop(model, names, cfg, period_s, swing.ik, gait.step_width_m, swing.servo)
        swing.servo, relief, trunk_kp, trunk_kd = loop.servo, loop.relief, loop.trunk_kp_nm_rad, loop.trunk_kd_nms_rad
    gains = torque_gains(trunk_kp, trunk_kd, YAW_LOCK_KP_NM_RAD, YAW_LOCK_KD_NMS_RAD)
    active = np.array([names.joints.index(j) for j in (names.joints if drive_yaw else names.active_joints)], dtype=np.int64)
    torques = torque_record(active, estimator.dof_adr, model.nv, cfg.torques.joint_damping_nms_rad, drive_yaw,
                            cfg.torques.trunk_yaw_kp_nm_rad, cfg.torques.trunk_yaw_kd_nms_rad, relief)
    strategy = strategy_of(gait, steerable)(GaitContext(cfg, gait, sequencer, estimator, model_error, swing, mass_kg, g,
                                                        period_s, gains))
    dcm = getattr(strategy, "dcm", None)
    commands = None if dcm is None else CommandedWalk(sequencer, dcm, limits_of(gait, cfg, legs))
    act = cfg.actuator
    friction = (FrictionFeedForward(friction_nm=act.friction_nm, velocity_rad_s=act.friction_velocity_rad_s)
                if act.friction_nm > 0.0 else None)
    return Blocks(gait, cfg, estimator, sequencer, model_error, swing, TrunkYawReference(), strategy,
                  DistributionWeights.from_config(cfg), VerticalSolver(), torques, drive_yaw, commands, friction)


def limits_of(gait: GaitParams, cfg: ControllerConfig, legs: LegGeometry) -> CommandLimits:
    """The velocity commands ``gait`` walks at ``cfg``'s CoM height on ``legs`` (planning/velocity_planner.py)."""
    plan = cfg.com_plan
    widest = widest_stance_m(legs, plan.height_m, plan.touchdown_knee_min_deg, plan.stance_inward_m)
    reach = Reach(legs, plan.height_m, plan.touchdown_knee_min_deg, plan.stance_forward_m, plan.stance_inward_m,
                  gait.cycle_s, narrowest_stance_m(gait))
    return command_limits(gait, widest, reach)
