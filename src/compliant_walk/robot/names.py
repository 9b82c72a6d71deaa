"""Every MJCF name the code refers to, in one place.

Joint order is the order of ``JOINTS``: left leg then right leg, each hip yaw, hip roll,
hip pitch, knee, ankle pitch, ankle roll. The walking scenarios lock both hip-yaw joints,
so the controller's active joints are ``ACTIVE_JOINTS`` (10).
"""

from __future__ import annotations

SIDES = ("left", "right")
LEG_JOINT_KINDS = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
LEG = len(LEG_JOINT_KINDS)  # joints per leg: leg s holds JOINTS[LEG * s:LEG * s + LEG], its hip yaw first

JOINTS = tuple(f"{side}_{kind}" for side in SIDES for kind in LEG_JOINT_KINDS)
LOCKED_JOINTS = ("left_hip_yaw", "right_hip_yaw")
ACTIVE_JOINTS = tuple(j for j in JOINTS if j not in LOCKED_JOINTS)
LEG_JOINTS = {side: JOINTS[LEG * i:LEG * i + LEG] for i, side in enumerate(SIDES)}  # each leg's, hip yaw first

TRUNK_BODY = "trunk"
ROOT_JOINT = "root"
FOOT_BODIES = {"left": "left_foot", "right": "right_foot"}
HIP_BODIES = {"left": "left_hip_yaw_link", "right": "right_hip_yaw_link"}
SHANK_BODIES = {"left": "left_shank", "right": "right_shank"}
ANKLE_BODIES = {"left": "left_ankle_link", "right": "right_ankle_link"}

# Sole corners: toe-outer, toe-inner, heel-inner, heel-outer would depend on side, so
# corners are named by direction instead: front/back (x) and left/right (y).
CORNER_KINDS = ("front_left", "front_right", "back_right", "back_left")
FOOT_CORNER_SITES = {side: tuple(f"{side}_sole_{c}" for c in CORNER_KINDS) for side in SIDES}
CORNER_SITES = FOOT_CORNER_SITES["left"] + FOOT_CORNER_SITES["right"]
CORNER_GEOMS = tuple(f"{side}_contact_{c}" for side in SIDES for c in CORNER_KINDS)
SOLE_CENTRE_SITES = {"left": "left_sole_centre", "right": "right_sole_centre"}
ANKLE_SITES = {"left": "left_ankle", "right": "right_ankle"}
FOOT_GEOMS = {"left": "left_sole", "right": "right_sole"}

IMU_SITE = "imu"
IMU_QUAT_SENSOR = "imu_quat"
IMU_GYRO_SENSOR = "imu_gyro"
JOINT_POS_SENSORS = tuple(f"{j}_pos" for j in JOINTS)
JOINT_VEL_SENSORS = tuple(f"{j}_vel" for j in JOINTS)
JOINT_TORQUE_SENSORS = tuple(f"{j}_torque" for j in JOINTS)
MOTORS = tuple(f"{j}_motor" for j in JOINTS)

STAND_KEYFRAME = "stand"
FLOOR_GEOM = "floor"
