"""Calling every compiled kernel once before the first real cycle.

A kernel's first call in a process costs 10-130 us (numba's dispatcher builds its caches
for the argument types), which would make the first cycle, and the first swing, several
times slower than the others. :func:`warm_up` runs a throwaway controller through one
double-support cycle and one late-swing cycle (touchdown observer, swing trajectory, IK and
servo included) on a standing reading, once per process.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from compliant_walk.controller.forces.contact_schedule import ramped_bounds
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.planning.gait_sequencer import SINGLE
from compliant_walk.controller.static_gait.com_trajectory import new_com_reference
from compliant_walk.controller.static_gait.lift_off import capture_error
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames

_done = False


def standing_reading(model: mujoco.MjModel, time_s: float = 0.0, robot: RobotNames = TAEMU_NAMES) -> SensorReading:
    """What a still robot in the model's standing keyframe (or qpos0) would measure."""
    try:
        qpos = model.key(robot.stand_keyframe).qpos
    except KeyError:
        qpos = model.qpos0
    joints = np.array([qpos[model.jnt_qposadr[model.joint(j).id]] for j in robot.joints])
    zeros = np.zeros(12)
    return SensorReading(time_s, joints, zeros, zeros.copy(), np.array(qpos[3:7], dtype=float), np.zeros(3))


def warm_up(controller) -> None:
    """Run a copy of ``controller`` (a CompliantWalkController) through the kernels, once per process."""
    global _done
    if _done:
        return
    twin = type(controller)(controller.gait, controller.config, model=controller.model,
                            control_period_s=controller.control_period_s, warm_up=False, robot=controller.names)
    reading = standing_reading(twin.model, robot=twin.names)
    twin.step(reading)
    ramped_bounds(0.5, 2.0, 0.9, 10.0, 600.0, 0, 1)  # used only while a contact ramps
    capture_error(new_com_reference(), np.zeros(3), np.zeros(3), np.zeros((8, 3)), 0, 1.0)  # only before a lift-off
    swings = [i for i, phase in enumerate(twin.sequencer.phases) if phase.kind == SINGLE]
    if swings:
        swing = twin.sequencer.start_phase(swings[0], reading.time_s)
        twin.enter_phase(reading.time_s, twin.estimator.update(reading))
        twin.step(dataclasses.replace(reading, time_s=reading.time_s + 0.9 * swing.duration_s))
    _done = True
