"""The names the code looks up in a robot's MJCF, as one value per robot.

A :class:`RobotNames` holds the 12 leg joints in the controller's order (left leg then
right leg, each hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll), the trunk
body and the two foot bodies. Everything else the plant and the controller look up is
named after those (``<joint>_motor``, ``<joint>_pos``, ``left_sole_front_left`` ...): the
shipped TaeMu MJCF spells them so, and ``robot/adapter.py`` adds them under these names to
any other robot. ``TAEMU_NAMES`` is the shipped robot's (``robot/names.py``'s constants).
"""

from __future__ import annotations

from dataclasses import dataclass

from compliant_walk.robot import names as taemu

SIDES, LEG, CORNER_KINDS = taemu.SIDES, taemu.LEG, taemu.CORNER_KINDS


@dataclass(frozen=True)
class RobotNames:
    """Joint, body, site, sensor and motor names of one robot model.

    Attributes:
        joints: (12,) the leg joints, left leg then right leg, each in the order of
            ``names.LEG_JOINT_KINDS`` (hip yaw first).
        trunk_body: the floating base (the free joint's body), whose subtree is the robot.
        foot_bodies: (left, right) the bodies that carry each sole's corner sites.
    """

    joints: tuple[str, ...] = taemu.JOINTS
    trunk_body: str = taemu.TRUNK_BODY
    foot_bodies: tuple[str, str] = (taemu.FOOT_BODIES["left"], taemu.FOOT_BODIES["right"])

    def __post_init__(self) -> None:
        object.__setattr__(self, "joints", tuple(self.joints))
        object.__setattr__(self, "foot_bodies", tuple(self.foot_bodies))
        if len(self.joints) != 2 * LEG or len(set(self.joints)) != 2 * LEG:
            raise ValueError(f"expected {2 * LEG} distinct leg joints, got {self.joints}")
        if len(self.foot_bodies) != 2:
            raise ValueError(f"expected two foot bodies, got {self.foot_bodies}")

    # joints -------------------------------------------------------------------
    @property
    def locked_joints(self) -> tuple[str, ...]:
        """Both hip yaws (each leg's first joint): locked in the walking experiments."""
        return (self.joints[0], self.joints[LEG])

    @property
    def active_joints(self) -> tuple[str, ...]:
        return tuple(j for j in self.joints if j not in self.locked_joints)

    @property
    def leg_joints(self) -> dict[str, tuple[str, ...]]:
        return {side: self.joints[LEG * i:LEG * i + LEG] for i, side in enumerate(SIDES)}

    # fixed names --------------------------------------------------------------
    root_joint = taemu.ROOT_JOINT
    imu_site = taemu.IMU_SITE
    imu_quat_sensor = taemu.IMU_QUAT_SENSOR
    imu_gyro_sensor = taemu.IMU_GYRO_SENSOR
    stand_keyframe = taemu.STAND_KEYFRAME
    floor_geom = taemu.FLOOR_GEOM
    corner_sites = taemu.CORNER_SITES
    corner_geoms = taemu.CORNER_GEOMS
    foot_corner_sites = taemu.FOOT_CORNER_SITES
    sole_centre_sites = taemu.SOLE_CENTRE_SITES
    foot_geoms = taemu.FOOT_GEOMS

    @property
    def foot_body(self) -> dict[str, str]:
        return dict(zip(SIDES, self.foot_bodies, strict=True))

    # per joint ----------------------------------------------------------------
    @property
    def joint_pos_sensors(self) -> tuple[str, ...]:
        return tuple(f"{j}_pos" for j in self.joints)

    @property
    def joint_vel_sensors(self) -> tuple[str, ...]:
        return tuple(f"{j}_vel" for j in self.joints)

    @property
    def joint_torque_sensors(self) -> tuple[str, ...]:
        return tuple(f"{j}_torque" for j in self.joints)

    @property
    def motors(self) -> tuple[str, ...]:
        return tuple(f"{j}_motor" for j in self.joints)

    def lock_equality(self, joint: str) -> str:
        """Name of the equality constraint that locks ``joint`` (the plant can disable it)."""
        return f"lock_{joint}"


TAEMU_NAMES = RobotNames()
