"""Run a scenario: the plant and the controller in closed loop, logged every control cycle.

This is the only module that sees both sides of the sensor/torque boundary; it passes
:class:`SensorReading` objects one way and torque commands the other, and records ground
truth next to them for analysis.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from compliant_walk.controller.controller import BLOCKS, CompliantWalkController
from compliant_walk.controller.params.robot_size import fall_trunk_height_m
from compliant_walk.controller.safety.robot_limits import safety_limits
from compliant_walk.controller.safety.safe_mode import SafeReason
from compliant_walk.plant.build import PlantOptions, TerrainBuilder
from compliant_walk.plant.ground import terrain_builder
from compliant_walk.plant.ground_shape import lowest_height, terrain_meta
from compliant_walk.plant.plant import MujocoPlant, Push, push_force
from compliant_walk.plant.terrain import BoardGeometry
from compliant_walk.robot import load_robot_model
from compliant_walk.robot.adapter import robot_names
from compliant_walk.sim.collector import collect_between_cycles, pause_collector, resume_collector
from compliant_walk.sim.interrupts import caused_by_interrupt, deferred_interrupts
from compliant_walk.sim.loop_log import LoopLog
from compliant_walk.sim.run_length import check_run_length
from compliant_walk.sim.run_length import run_duration_s as run_duration_s  # re-exported for callers
from compliant_walk.sim.run_log import CHUNK_ROWS, DCM_FIELDS, TERRAIN_FIELDS, RunLog
from compliant_walk.sim.standing_pose import start_pose

ProgressFn = Callable[[float, float, int, int], None]
FALL_TRUNK_HEIGHT_M = 0.45
FALL_TILT_DEG = 45.0
COS_FALL_TILT = math.cos(math.radians(FALL_TILT_DEG))


@dataclass
class RunResult:
    """Everything a run produced."""

    scenario: object
    log: dict[str, np.ndarray]
    fell: bool
    fall_time: float | None
    steps_completed: int
    sim_time: float
    wall_time_s: float
    interrupted: bool = False
    error: str | None = None
    sensor_faults: int = 0                # bad sensor readings the controller rode through or stopped on
    safe_mode_time: float | None = None   # when the controller entered safe mode [s], or None
    safe_mode_reason: str | None = None   # why (a SafeReason name, lower case), or None
    stopped_early: bool = False           # a LoopWatcher ended the run (the viewer's window was closed)


class LoopWatcher(Protocol):
    """Something that follows the loop as it runs (the live viewer): given the plant and the
    controller once, before the first cycle, then called after every cycle; returning False
    ends the run there. It may set ``plant.disturbance`` (forces on the plant, every physics
    step); it never hands the controller anything."""

    def attach(self, plant: MujocoPlant, controller: CompliantWalkController) -> None: ...

    def after_cycle(self, time_s: float) -> bool: ...


def plant_options(scenario) -> PlantOptions:
    """The plant of ``scenario``: its ``[plant]`` and ``[sim]`` tables."""
    return PlantOptions(plant=scenario.plant, sim=scenario.sim)


def terrain_of(scenario) -> tuple[TerrainBuilder | None, BoardGeometry | None]:
    """The plant-side builder of the scenario's terrain, and the board's geometry if any."""
    return terrain_builder(scenario.terrain)


def simulate(scenario, *, progress: ProgressFn | None = None,
             on_controller: Callable[[CompliantWalkController], None] | None = None,
             watcher: LoopWatcher | None = None) -> RunResult:
    """Simulate ``scenario`` to its end, a fall, an error or Ctrl-C; always returns a result.

    ``on_controller`` is called once with the controller before the first cycle (to
    instrument it, e.g. record its force-distribution problems); ``watcher`` follows the
    loop and may end it (see :class:`LoopWatcher`). A Ctrl-C in the loop ends
    the run with ``interrupted`` set; one while the log is completed is deferred to its end.

    Raises:
        ConfigError: the gait plan runs past the longest run (``run_length.MAX_RUN_S``).
    """
    duration = check_run_length(scenario)
    sim = scenario.sim
    pushes = tuple(Push(p.start, p.duration, tuple(p.force)) for p in scenario.pushes)
    terrain, board = terrain_of(scenario)
    plant = MujocoPlant(plant_options(scenario), terrain=terrain, pushes=pushes, robot=scenario.robot)
    plant.reset(*start_pose(plant.model, scenario.gait, scenario.controller, robot=plant.names))
    known = tuple(push for push, spec in zip(pushes, scenario.pushes, strict=True) if spec.known)
    told = None
    commands = tuple(scenario.commands)  # [[command]]: given to the controller at their times
    controller = CompliantWalkController(scenario.gait, scenario.controller, model=load_robot_model(scenario.robot),
                                         control_period_s=sim.control_period, robot=robot_names(scenario.robot),
                                         steerable=bool(commands),
                                         limits=safety_limits(scenario.robot))
    fall_height = fall_trunk_height_m(scenario.robot)
    if on_controller:
        on_controller(controller)
    if watcher is not None:
        watcher.attach(plant, controller)
    substeps = max(1, round(sim.control_period / sim.physics_dt))
    cycles = int(math.ceil(duration / sim.control_period))
    uneven = not scenario.terrain.is_flat
    ground_z = lowest_height(scenario.terrain) if scenario.terrain.type not in ("flat", "rocker", "step") else 0.0
    extra = dict(TERRAIN_FIELDS) if uneven else {}
    if board:
        extra["board_angle_deg"] = ((), np.float64)
    if controller.dcm is not None:
        extra.update(DCM_FIELDS)
    log = RunLog(min(cycles + 1, CHUNK_ROWS), extra)  # grows by CHUNK_ROWS as rows arrive
    log.meta.update(_metadata(scenario, controller))
    if board:
        log.meta.update({"board_axis_world": board.axis_world(), "board_corners_world": board.corners_world()})
    log.meta.update(terrain_meta(scenario.terrain, controller.sequencer.plan.positions))
    rows = LoopLog(log, plant, controller, substeps)
    clock = time.perf_counter_ns
    fell, fall_time, interrupted, error, stopped = False, None, False, None, False
    collector = pause_collector()
    wall0 = time.perf_counter()
    next_progress = 0.0
    next_command, next_command_s = 0, commands[0].time if commands else math.inf
    try:
        for cycle in range(cycles):
            collect_between_cycles(cycle)  # the young generations (the collector is paused)
            reading = plant.read_sensors()
            if reading.time_s >= next_command_s - 1e-9:  # the schedule's command, before this cycle
                controller.command(*commands[next_command].velocity)
                next_command += 1
                next_command_s = commands[next_command].time if next_command < len(commands) else math.inf
            if known:  # [[push]] known = true: the scenario tells the controller the push (an oracle)
                told = _known_force(known, reading.time_s, told, controller)
            fallen = _fallen(plant.trunk_pose(), ground_z, fall_height)
            t0 = clock()
            torque = controller.step(reading)
            elapsed_us = (clock() - t0) * 1e-3
            plant.apply_torques(torque)
            plant.step(substeps)
            rows.after_step(reading.time_s, torque, elapsed_us)
            if fallen:
                fell, fall_time = True, float(reading.time_s)
                break
            if controller.safe_reason is SafeReason.FALL:  # the controller saw the fall first
                fell, fall_time = True, controller.safe_since_s
                break
            if not sim.duration and controller.finished:
                break
            if watcher is not None and not watcher.after_cycle(reading.time_s):
                stopped = True
                break
            if progress and reading.time_s >= next_progress:
                progress(reading.time_s, duration, controller.steps_completed, scenario.gait.steps)
                next_progress += 0.5
    except KeyboardInterrupt:
        interrupted = True
    except Exception as exc:  # a crash is recorded, and the log of what ran is kept
        if caused_by_interrupt(exc):  # a Ctrl-C that a C extension's callback re-raised as another error
            interrupted = True
        else:
            error = f"{type(exc).__name__}: {exc}"
    finally:
        resume_collector(collector)
    with deferred_interrupts() as late:  # what ran is kept whole, whenever a Ctrl-C comes now
        rows.flush()  # the rows that ran, however the loop ended
        wall = time.perf_counter() - wall0
        if progress:
            progress(plant.time_s, duration, controller.steps_completed, scenario.gait.steps)
        result = RunResult(scenario=scenario, log=log.arrays(), fell=fell, fall_time=fall_time,
                           steps_completed=controller.steps_completed, sim_time=plant.time_s,
                           wall_time_s=wall, interrupted=interrupted, error=error,
                           sensor_faults=controller.sensor_faults, safe_mode_time=controller.safe_since_s,
                           safe_mode_reason=(controller.safe_reason.name.lower()
                                             if controller.safe_since_s is not None else None),
                           stopped_early=stopped)
    result.interrupted = result.interrupted or late.requested
    return result


def _known_force(pushes: tuple[Push, ...], time_s: float, told, controller) -> tuple:
    """Hand ``controller`` the sum of the known ``pushes`` acting over this cycle (from
    ``time_s``, the plant's rule: plant.push_force) when it differs from what it was ``told``;
    returns what it is told now."""
    force = tuple(float(f) for f in push_force(pushes, time_s + 1e-9))
    if force != told:
        controller.known_external_force(force)
    return force


def _fallen(base: list[float], ground_z: float = 0.0, height_m: float = FALL_TRUNK_HEIGHT_M) -> bool:
    """The trunk (position, quaternion wxyz) is below ``height_m`` (the robot's:
    robot_defaults.fall_trunk_height_m) above ``ground_z`` (the terrain's lowest point) or
    tilted more than FALL_TILT_DEG."""
    _, _, z, _, x, y, _ = base
    up_z = 1.0 - 2.0 * (x * x + y * y)  # z component of the trunk's z axis: cos(tilt)
    return z - ground_z < height_m or up_z < COS_FALL_TILT


def _metadata(scenario, controller) -> dict[str, np.ndarray]:
    plan = controller.sequencer.plan
    return {
        "footstep_plan": plan.positions.copy(), "footstep_side": plan.sides.copy(),
        "joint_names": np.array(controller.names.joints), "corner_names": np.array(controller.names.corner_sites),
        "scenario": np.array(scenario.name), "control_period": np.array(scenario.sim.control_period),
        "physics_dt": np.array(scenario.sim.physics_dt),
        "controller_blocks": np.array(BLOCKS), "terrain_type": np.array(scenario.terrain.type),
        **({} if scenario.gait.goal is None else {"gait_goal": np.array(scenario.gait.goal, dtype=float)}),
        **({} if not scenario.commands else {"command_schedule": np.array(
            [(c.time, *c.velocity) for c in scenario.commands], dtype=float)}),
    }
