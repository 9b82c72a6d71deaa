"""Closed loop: the controller on the MuJoCo plant, through ``simulate``.

Short runs only (5 s of standing takes about 1 s of wall time, a 4-step walk about 4 s).
Every run is first checked to have run to its end without a crash: ``simulate`` records an
exception in ``RunResult.error`` instead of raising, so "did not fall" alone proves nothing.
Tolerances are stated in each test.
"""

from __future__ import annotations

import dataclasses
import inspect
import subprocess
import sys
import typing
from pathlib import Path

import mujoco
import numpy as np

import compliant_walk.controller.controller as controller_module
from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.torques.joint_torques import eq6_into
from compliant_walk.plant.build import PlantOptions
from compliant_walk.plant.plant import MujocoPlant
from compliant_walk.robot import load_robot_model
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import RunResult, simulate
from compliant_walk.sim.standing_pose import standing_pose
from import_scan import imported_modules

CONTROLLER_DIR = Path(controller_module.__file__).resolve().parent
CONTROLLER_PACKAGE = "compliant_walk.controller"
FORBIDDEN_MODULES = ("compliant_walk.plant", "compliant_walk.sim")


def stand_scenario(duration_s: float, **controller_changes):
    base = load_scenario("stand")
    return dataclasses.replace(base, sim=dataclasses.replace(base.sim, duration=duration_s),
                               controller=base.controller.with_flat(**controller_changes))


def completed(result: RunResult, duration_s: float | None = None) -> RunResult:
    """The run must not have crashed or been cut short (unless by a fall)."""
    assert result.error is None, f"the run crashed: {result.error}"
    assert not result.interrupted
    if duration_s is not None and not result.fell:
        assert result.sim_time >= duration_s - 0.003, f"ran {result.sim_time} s of {duration_s} s"
    return result


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


# ------------------------------------------------------------------ the sign check of eq. (6)
def test_standing_holds_posture_with_eq6_only():
    """Eq. (6) alone (base-orientation PD off; no joint PD is used in double support; the only
    PD left is the hip-yaw hold on the mechanically locked joints) holds the pose for 5 s."""
    result = completed(simulate(stand_scenario(5.0, base_kp_nm_rad=0.0, base_kd_nms_rad=0.0)), 5.0)
    log = result.log
    assert not result.fell, f"fell at {result.fall_time} s"
    com = log["com_true_world"]
    drift = np.linalg.norm(com[:, :2] - com[0, :2], axis=1).max()
    assert drift < 0.01, f"true CoM drifted {drift * 1e3:.2f} mm horizontally (limit 10 mm)"
    height_change = np.abs(log["base_pos"][:, 2] - log["base_pos"][0, 2]).max()
    assert height_change < 0.01, f"trunk height changed {height_change * 1e3:.2f} mm (limit 10 mm)"
    joint_change = np.abs(log["q"] - log["q"][0]).max()
    assert joint_change < 0.05, f"a joint moved {joint_change:.4f} rad (limit 0.05 rad)"


def test_flipped_eq6_sign_collapses(monkeypatch):
    """The same stand with the sign of -J^T f flipped (damping kept) must fail within 2 s,
    so the sign check above can fail."""
    original = controller_module.cycle_torques
    calls = []

    def flipped(tau, torques, gains, kinematics, jacobians, forces, *rest):
        calls.append(1)
        original(tau, torques, gains, kinematics, jacobians, forces, *rest)
        layout, joint_vel = torques[0], kinematics[0].joint_vel
        joints, damping = layout.joints[:layout.n_joints], float(layout.damping)
        eq6 = np.zeros(12)
        eq6_into(eq6, jacobians[:8], forces, joints, layout.dof_adr, joint_vel, damping)
        minus_jt_f = eq6[joints] + damping * joint_vel[joints]  # eq. (6) without its damping: -J^T f
        tau[joints] -= 2.0 * minus_jt_f                         # now +J^T f - D qd

    flipped.unchecked = flipped  # the cycle calls kernels' unchecked entry points (controller/kernels/jit.py)
    monkeypatch.setattr(controller_module, "cycle_torques", flipped)
    result = completed(simulate(stand_scenario(2.0, base_kp_nm_rad=0.0, base_kd_nms_rad=0.0)), 2.0)
    assert calls, "the controller must compute its torques through cycle_torques"
    drop = result.log["base_pos"][0, 2] - result.log["base_pos"][:, 2].min()
    assert result.fell or drop > 0.05, f"flipped eq. (6) still stood: trunk dropped only {drop * 1e3:.1f} mm (need > 50 mm)"


# ------------------------------------------------------------------ walking
def test_four_level_steps_walk_forward_without_falling():
    steps, step_length = 4, 0.20
    result = completed(simulate(load_scenario("level").with_steps(steps)))
    log = result.log
    assert not result.fell, f"fell at {result.fall_time} s"
    assert result.steps_completed == steps
    forward = log["com_true_world"][-1, 0] - log["com_true_world"][0, 0]
    assert forward >= 0.8 * steps * step_length, f"true CoM went {forward:.3f} m forward (need >= 0.64 m)"
    com_error = np.linalg.norm((log["com_desired"] - log["com_estimated"])[:, :2], axis=1)
    assert rms(com_error) <= 0.02, f"horizontal CoM tracking error RMS {rms(com_error) * 1e3:.1f} mm (limit 20 mm)"


def test_smooth_allocation_keeps_every_torque_jump_under_5_percent_and_without_it_they_exceed_it():
    """Four level steps: with the contact ramps, PD fades, f_P low-pass and quintic transfer
    the largest one-cycle change of a desired torque is <= 5 % of the largest desired torque;
    with all of them off (the paper's allocation) it is more than 20 %."""
    from compliant_walk.scenarios.transforms import without_smooth_allocation

    scenario = load_scenario("level").with_steps(4)
    fractions = []
    for case in (scenario, without_smooth_allocation(scenario)):
        result = completed(simulate(case))
        tau = result.log["tau_desired"]
        fractions.append(float(np.abs(np.diff(tau, axis=0)).max() / np.abs(tau).max()))
    assert fractions[0] <= 0.05, f"smooth allocation: a torque jumped {fractions[0]:.1%} of the largest (limit 5 %)"
    assert fractions[1] > 0.20, f"without it the jump is only {fractions[1]:.1%} (expected > 20 %)"


def test_reanchoring_keeps_desired_com_continuous_in_world():
    result = completed(simulate(load_scenario("level").with_steps(2)))
    assert not result.fell
    log = result.log
    world = log["com_desired"] + log["support_origin_world"]
    assert np.all(np.isfinite(world))
    world_step = np.linalg.norm(np.diff(world, axis=0), axis=1)
    support_step = np.linalg.norm(np.diff(log["com_desired"], axis=0), axis=1)
    changes = np.flatnonzero(np.diff(log["support"]) != 0)  # row i -> i + 1 changes support
    assert len(changes) >= 4, "a 2-step walk changes support at least 4 times (DS-SS-DS-SS-DS)"
    # the S-frame reference jumps with its origin at every support change (> 5 cm) ...
    assert np.all(support_step[changes] > 0.05), f"S-frame jumps at the changes: {support_step[changes]} m (need > 0.05 m)"
    # ... while the world reference moves at most 3 mm per 2 ms cycle, there and everywhere
    # (the fastest CoM transfer moves it by about 0.3 mm per cycle)
    assert world_step[changes].max() < 0.003, f"world desired CoM jumps {world_step[changes]} m at the changes (< 3 mm)"
    assert world_step.max() < 0.003, f"world desired CoM jumps {world_step.max() * 1e3:.2f} mm in one cycle (< 3 mm)"


# ------------------------------------------------------------------ the sensor boundary
def copied_reading(reading: SensorReading) -> SensorReading:
    return SensorReading(time_s=float(reading.time_s), joint_pos_rad=np.array(reading.joint_pos_rad, copy=True),
                         joint_vel_rad_s=np.array(reading.joint_vel_rad_s, copy=True),
                         joint_torque_nm=np.array(reading.joint_torque_nm, copy=True),
                         imu_quat_wxyz=np.array(reading.imu_quat_wxyz, copy=True),
                         imu_gyro_rad_s=np.array(reading.imu_gyro_rad_s, copy=True))


def object_graph(root, max_depth: int = 6):
    """(path, object) for ``root`` and everything reachable through vars(), containers included."""
    seen: set[int] = set()
    stack = [("controller", root, 0)]
    while stack:
        path, obj, depth = stack.pop()
        if id(obj) in seen:
            continue
        seen.add(id(obj))
        yield path, obj
        if depth >= max_depth or isinstance(obj, (str, bytes, int, float, bool, np.ndarray, type)):
            continue
        if inspect.ismodule(obj) or inspect.isroutine(obj):
            continue
        if isinstance(obj, dict):
            children = [(f"{path}[{k!r}]", v) for k, v in obj.items()]
        elif isinstance(obj, (list, tuple, set, frozenset)):
            children = [(f"{path}[{i}]", v) for i, v in enumerate(obj)]
        elif hasattr(obj, "__dict__"):
            children = [(f"{path}.{k}", v) for k, v in vars(obj).items()]
        else:
            children = []
        stack.extend((p, v, depth + 1) for p, v in children)


def test_controller_inputs_are_sensor_readings_only():
    # (a) the interface: one argument besides self, a SensorReading
    params = list(inspect.signature(CompliantWalkController.step).parameters.values())
    assert [p.name for p in params][0] == "self" and len(params) == 2, f"step takes {[p.name for p in params]}"
    hints = typing.get_type_hints(CompliantWalkController.step)
    assert hints[params[1].name] is SensorReading, f"step's argument is annotated {hints.get(params[1].name)}"

    # (b) in closed loop, handed plain copies of the readings, it keeps nothing of the plant
    plant = MujocoPlant(PlantOptions())
    joints, base, quat = standing_pose(plant.model, 0.30, 0.76)
    plant.reset(joints, base, quat)
    gait, config = GaitParams(steps=0), ControllerConfig()
    controller = CompliantWalkController(gait, config, model=load_robot_model())
    readings, torques = [], []
    for _ in range(200):
        reading = copied_reading(plant.read_sensors())
        torque = controller.step(reading)
        readings.append(reading)
        torques.append(np.array(torque, copy=True))
        plant.apply_torques(torque)
        plant.step(2)
    torques = np.array(torques)
    assert np.all(np.isfinite(torques)) and np.abs(torques).max() > 1.0, "the controller must have produced torques"
    plant_arrays = [getattr(plant.data, n) for n in ("qpos", "qvel", "qacc", "ctrl", "sensordata", "xpos", "xmat",
                                                      "site_xpos", "subtree_com", "cfrc_ext", "actuator_force")]
    for path, obj in object_graph(controller):
        assert obj is not plant.data, f"{path} is the plant's MjData"
        assert obj is not plant.model, f"{path} is the plant's MjModel"
        if isinstance(obj, np.ndarray):
            assert not any(np.shares_memory(obj, a) for a in plant_arrays), f"{path} is a view of the plant's MjData"
    assert isinstance(controller.model, mujoco.MjModel) and controller.model is not plant.model

    # ... and its torques are a function of the readings alone: a fresh controller with no
    # plant anywhere, replaying the same readings, gives the same torques (1e-9 N m)
    replay = CompliantWalkController(gait, config, model=load_robot_model())
    replayed = np.array([replay.step(r) for r in readings])
    np.testing.assert_allclose(replayed, torques, rtol=0, atol=1e-9, err_msg="replayed torques (1e-9 N m)")

    # (c) statically, no controller module imports the plant or the simulation loop
    modules = sorted(CONTROLLER_DIR.rglob("*.py"))
    assert len(modules) >= 10, f"found only {len(modules)} controller modules in {CONTROLLER_DIR}"
    for path in modules:
        for name in imported_modules(path):
            assert not name.startswith(FORBIDDEN_MODULES), f"{path.name} imports {name}"
    # ... nor does importing the controller load them (transitively), in a fresh interpreter
    code = ("import sys, compliant_walk.controller.controller; "
            f"print([m for m in sys.modules if m.startswith({FORBIDDEN_MODULES!r})])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120)
    assert out.stdout.strip() == "[]", f"importing the controller loads {out.stdout.strip()}"


def test_import_scan_finds_forbidden_imports_in_any_form(tmp_path):
    """The scanner of the test above flags each way of importing the plant (so it can fail)."""
    for source in ("import compliant_walk.plant.plant", "from compliant_walk.plant import plant",
                   "from compliant_walk import simulate", "from compliant_walk.sim import closed_loop",
                   "from ..plant.plant import MujocoPlant", "from ..sim import closed_loop",
                   "importlib.import_module('compliant_walk.plant')"):
        path = tmp_path / "probe.py"
        path.write_text(source + "\n")
        assert any(n.startswith(FORBIDDEN_MODULES) for n in imported_modules(path, CONTROLLER_PACKAGE)), source
    (tmp_path / "probe.py").write_text("from .types import SensorReading\nimport numpy as np\n")
    assert not any(n.startswith(FORBIDDEN_MODULES) for n in imported_modules(tmp_path / "probe.py", CONTROLLER_PACKAGE))


# ------------------------------------------------------------------ robustness
def test_sensor_noise_and_plant_mismatch_still_stand():
    """5 % more mass in the plant than in the controller's model, 1 mrad encoder noise and
    0.01 rad/s gyro noise: standing 3 s must not fall."""
    base = stand_scenario(3.0)
    plant = dataclasses.replace(base.plant, mass_scale=1.05, joint_noise=0.001, gyro_noise=0.01)
    result = completed(simulate(dataclasses.replace(base, plant=plant)), 3.0)
    assert not result.fell, f"fell at {result.fall_time} s"
    com = result.log["com_true_world"]
    drift = np.linalg.norm(com[:, :2] - com[0, :2], axis=1).max()
    assert drift < 0.05, f"true CoM wandered {drift * 1e3:.1f} mm in 3 s (limit 50 mm)"


def test_a_sideways_push_moves_the_standing_robot_and_it_recovers():
    """A [[push]] reaches the plant: 150 N sideways for 0.1 s on the trunk moves the true CoM
    (> 5 mm) and the standing robot recovers without falling (back within 1 cm in 3 s)."""
    from compliant_walk.scenarios import scenario_from_dict

    scenario = scenario_from_dict({"name": "push", "gait": {"steps": 0}, "sim": {"duration": 4.0},
                                   "push": [{"start": 1.0, "duration": 0.1, "force": [0.0, 150.0, 0.0]}]})
    result = simulate(scenario)
    assert result.error is None and not result.fell
    t, com_y = result.log["time"], result.log["com_true_world"][:, 1]
    before = com_y[t < 1.0]
    assert np.max(np.abs(com_y - before[-1])) > 0.005  # m: the push was felt
    assert abs(com_y[-1] - before[-1]) < 0.01          # m: and recovered from


def test_the_garbage_collector_is_off_inside_cycles_and_restored_after_a_run_even_a_failed_one():
    """No collection may land inside a controller cycle (one over numba's objects costs tens of
    milliseconds); the collector is back on, unfrozen, after the run, also when it crashed."""
    import gc

    seen = []

    def hook(controller):
        step = controller.step

        def checked(reading):
            seen.append(gc.isenabled())
            if len(seen) == 300:
                raise RuntimeError("a failure inside the loop")
            return step(reading)
        controller.step = checked

    assert gc.isenabled()
    result = simulate(stand_scenario(1.0), on_controller=hook)
    assert result.error == "RuntimeError: a failure inside the loop"
    assert len(seen) == 300 and not any(seen), "the collector was on during a cycle"
    assert gc.isenabled() and gc.get_freeze_count() == 0
