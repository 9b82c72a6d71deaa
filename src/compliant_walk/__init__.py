"""compliant-walk: the passivity-based compliant walking controller of the TaeMu hydraulic
biped, on a MuJoCo plant.

    from compliant_walk import load_scenario, simulate, write_run

    result = simulate(load_scenario("level"))      # or a path to your own .toml
    print(result.fell, result.steps_completed)
    write_run(result, Path("runs/level"))          # summary.json, log.npz, figures/

The controller alone, for your own robot loop (sensor reading in, joint torques out)::

    from compliant_walk import CompliantWalkController, GaitParams, SensorReading
    controller = CompliantWalkController(GaitParams(steps=4))
    torques = controller.step(SensorReading(...))   # every 2 ms

In a MuJoCo loop of your own: ``read_sensors(model, data, data.time)`` and
``standing_pose(model, data)`` (README, "Your own loop"; ``examples/own_loop.py``).
"""

from __future__ import annotations

import importlib  # nothing heavier here: a Ctrl-C at start-up should find compliant-walk's own code soon

__version__ = "0.1.0"

# Public names and the modules they live in. They are imported on first use, so that
# importing the controller alone (say, on a robot) never loads the simulator side.
_EXPORTS = {
    "ControllerConfig": "compliant_walk.controller.params.config",
    "GaitParams": "compliant_walk.controller.params.config",
    "default_config": "compliant_walk.controller.params.config",
    "CompliantWalkController": "compliant_walk.controller.controller",
    "ControllerMode": "compliant_walk.controller.safety.safe_mode",
    "SafeReason": "compliant_walk.controller.safety.safe_mode",
    "SafetyLimits": "compliant_walk.controller.safety.sensor_check",
    "SensorReading": "compliant_walk.controller.interface.types",
    "CompliantWalkError": "compliant_walk.errors",
    "ConfigError": "compliant_walk.errors",
    "ModelError": "compliant_walk.errors",
    "SolverError": "compliant_walk.errors",
    "write_run": "compliant_walk.outputs.run_files",
    "load_scenario": "compliant_walk.scenarios",
    "shipped_scenarios": "compliant_walk.scenarios",
    "RunResult": "compliant_walk.sim.closed_loop",
    "simulate": "compliant_walk.sim.closed_loop",
    "read_sensors": "compliant_walk.sim.own_loop",
    "standing_pose": "compliant_walk.sim.own_loop",
    "pause_collector": "compliant_walk.sim.collector",
    "resume_collector": "compliant_walk.sim.collector",
    "collect_between_cycles": "compliant_walk.sim.collector",
    "robot_xml_path": "compliant_walk.robot",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> object:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'compliant_walk' has no attribute {name!r}. Available: {', '.join(__all__)}")
