"""The leg blocks' parameters: the joint and trunk torques, the swing leg and the state estimate.

Each block's own frozen, validated dataclass, composed into
:class:`~compliant_walk.controller.params.config.ControllerConfig` (``cfg.<block>.<field>``);
the flat keys of scenario files map onto these fields in controller/params/flat_keys.py.
"""

from __future__ import annotations

from dataclasses import dataclass

from compliant_walk.errors import ConfigError
from compliant_walk.params import check_fields, param

FIVE = 5  # gains per leg, in the order hip roll, hip pitch, knee, ankle pitch, ankle roll


@dataclass(frozen=True)
class TorqueParams:
    """The joint torques of eq. (6) and the trunk's moments at the stance hips (controller/torques/)."""

    joint_damping_nms_rad: float = param(5.0, lo=0.0, hi=50.0, unit="N m s/rad",
                                         doc="D of eq. (6); damps the legs when the board stops at a limit "
                                             "(scenario files may also spell it joint_damping_nms)")
    base_kp_nm_rad: float = param(300.0, lo=0.0, hi=5000.0, unit="N m/rad", doc="trunk roll/pitch stiffness at the stance hips")
    base_kd_nms_rad: float = param(30.0, lo=0.0, hi=500.0, unit="N m s/rad", doc="trunk roll/pitch damping at the stance hips")
    drive_hip_yaw: bool = param(False, doc="the robot's hip-yaw joints are free (set from [plant] lock_hip_yaw, not "
                                           "in a file): the "
                                           "stance hips turn the trunk to its yaw reference and the swing servo "
                                           "turns the swing foot (docs/design.md, 'Turning')")
    trunk_yaw_kp_nm_rad: float = param(300.0, lo=0.0, hi=5000.0, unit="N m/rad",
                                       doc="with drive_hip_yaw: trunk yaw stiffness at the stance hips")
    trunk_yaw_kd_nms_rad: float = param(30.0, lo=0.0, hi=500.0, unit="N m s/rad",
                                        doc="with drive_hip_yaw: trunk yaw damping at the stance hips")

    def __post_init__(self) -> None:
        check_fields(self, "controller.torques.")


@dataclass(frozen=True)
class SwingParams:
    """The swing leg's PD, its softening toward touchdown and its reference (controller/swing/)."""

    kp: tuple = param((400.0, 400.0, 400.0, 150.0, 60.0), lo=0.0, hi=5000.0, length=FIVE, unit="N m/rad",
                      doc="swing PD stiffness: hip roll, hip pitch, knee, ankle pitch, ankle roll")
    kd: tuple = param((12.0, 12.0, 12.0, 4.0, 2.0), lo=0.0, hi=200.0, length=FIVE, unit="N m s/rad",
                      doc="swing PD damping, same joint order")
    soften_from: float = param(0.75, lo=0.0, hi=1.0, doc="swing phase fraction after which the swing gains are lowered")
    soften_leg_scale: float = param(0.3, lo=0.0, hi=1.0, doc="hip and knee gain factor at touchdown")
    soften_ankle_scale: float = param(0.1, lo=0.0, hi=1.0, doc="ankle gain factor at touchdown")
    horizontal_fraction: float = param(0.85, lo=0.3, hi=1.0, doc="swing phase fraction by which the horizontal motion ends")
    slip_turn_deg: float = param(2.5, lo=0.0, hi=90.0, unit="deg",
                                 doc="dynamic gait: a stance foot that turns more than this over one single support "
                                     "slows every later swing's forward motion to slip_horizontal_fraction "
                                     "(0: never; controller/dcm/slip_watch.py)")
    slip_horizontal_fraction: float = param(0.8, lo=0.3, hi=1.0,
                                            doc="dynamic gait: the horizontal_fraction of the swings after a "
                                                "stance foot turned by slip_turn_deg")
    slip_most_fraction: float = param(0.9, lo=0.3, hi=1.0,
                                      doc="dynamic gait: each later single support whose stance foot turns by "
                                          "slip_turn_deg raises the swings' horizontal_fraction again, by as much as "
                                          "the first raise, up to this (slip_horizontal_fraction: raised once)")
    pd_ramp_s: float = param(0.1, lo=0.0, hi=1.0, unit="s", doc="swing PD ramp-in after lift-off")
    anchor_filter_s: float = param(0.05, lo=0.0, hi=0.5, unit="s",
                                   doc="time constant of the low-pass on the stance sole that anchors the swing reference")
    follow_ground: bool = param(False, doc="a swing whose stance sole stands more than 1 cm above or below its own "
                                "sole at lift-off aims follow_ground_share of that rise above (below) the planned "
                                "foothold, and in the dynamic gait a raised goal comes back down over a late "
                                "touchdown's wait (controller/swing/swing_leg.py; off: the plan's flat goal)")
    follow_ground_share: float = param(0.5, lo=0.0, hi=1.0,
                                       doc="with follow_ground: the share of the last step's rise a swing expects "
                                           "again (0.5: midway between the ground going on and levelling off; 1: "
                                           "each tread as far above the last)")
    follow_ground_climbs: bool = param(False, doc="with follow_ground: a swing whose raised goal is above its start "
                                                  "climbs first, as to a platform felt (the dynamic gait; off: it "
                                                  "moves at once, its goal a guess)")
    goal_from_odometry: bool = param(False, doc="each swing aims at its planned foothold in the walk's start frame from "
                                                "where the leg odometry has the stance foot, so each step corrects the "
                                                "drift of the steps before it (a goal walk always does; off: the "
                                                "plan's step from the stance foot)")
    yaw_kp_nm_rad: float = param(200.0, lo=0.0, hi=5000.0, unit="N m/rad",
                                 doc="with drive_hip_yaw: swing hip-yaw servo stiffness")
    yaw_kd_nms_rad: float = param(8.0, lo=0.0, hi=200.0, unit="N m s/rad",
                                  doc="with drive_hip_yaw: swing hip-yaw servo damping")

    def __post_init__(self) -> None:
        check_fields(self, "controller.swing.")
        if self.slip_most_fraction < self.slip_horizontal_fraction:
            raise ConfigError(f"{self.slip_most_fraction!r} is below slip_horizontal_fraction "
                              f"{self.slip_horizontal_fraction!r}; valid: slip_horizontal_fraction to 1.0 (equal: "
                              "the swings slow once)", key="controller.swing.slip_most_fraction")


@dataclass(frozen=True)
class EstimationParams:
    """The state estimate's filters (controller/estimation/)."""

    gyro_filter_s: float = param(0.01, lo=0.0, hi=0.1, unit="s", doc="time constant of the low-pass on the gyro (0: none)")
    level_start: bool = param(True, doc="level the IMU's roll and pitch at the start from the soles' normal, the "
                                        "floor under both feet taken as level (estimation/imu_levelling.py)")
    level_window_s: float = param(0.2, lo=0.01, hi=2.0, unit="s",
                                  doc="level_start: the soles' normal averaged over this long from the first "
                                      "cycle, the correction then blended in over as long again")
    level_min_deg: float = param(0.1, lo=0.0, hi=5.0, unit="deg",
                                 doc="level_start: a smaller tilt is left as it is (a compliant floor's)")
    level_max_deg: float = param(3.0, lo=0.1, hi=20.0, unit="deg",
                                 doc="level_start: a larger tilt is left as it is (not the IMU's: a floor not "
                                     "level, or feet not flat)")

    def __post_init__(self) -> None:
        check_fields(self, "controller.estimation.")
        if self.level_max_deg <= self.level_min_deg:
            raise ConfigError(f"{self.level_max_deg!r} is not above imu_level_min_deg {self.level_min_deg!r}; valid: "
                              f"above imu_level_min_deg up to 20 deg", key="controller.estimation.level_max_deg")
