"""The safety limits sized to a robot (controller/params/robot_defaults.py)."""

from __future__ import annotations

from dataclasses import replace

from compliant_walk.controller.params.robot_size import fall_com_height_m
from compliant_walk.controller.safety.sensor_check import SafetyLimits
from compliant_walk.robot.description import RobotDescription


def safety_limits(desc: RobotDescription) -> SafetyLimits:
    """The shipped limits, the fall CoM height times the leg length over TaeMu's (the shipped TaeMu's as they are)."""
    limits = SafetyLimits()
    return replace(limits, fall_com_height_m=fall_com_height_m(desc, limits.fall_com_height_m))
