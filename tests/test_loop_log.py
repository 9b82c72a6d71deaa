"""The closed loop's log writer, ``compliant_walk.sim.loop_log``.

What it derives a block of rows at a time (the true CoP, the support origin, the controller's
values in its support frame) must be, bit for bit, what the controller's ``Diagnostics`` and
``MujocoPlant.truth`` give row by row; and a run cut short keeps exactly the rows that ran.
Short runs (3000 cycles are about 0.6 s of wall time).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.swing.ground_estimate import GroundEstimate
from compliant_walk.plant.plant import MujocoPlant
from compliant_walk.robot import load_robot_model
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import plant_options, simulate
from compliant_walk.sim.loop_log import BLOCK_ROWS, LoopLog, _ground_rows
from compliant_walk.sim.run_log import ROW_FIELDS, RunLog
from compliant_walk.sim.standing_pose import standing_pose

TIMING = ("controller_time_us", "controller_block_us", "physics_step_us")


def test_rows_equal_the_row_by_row_values_bit_for_bit():
    scenario, cycles = load_scenario("level"), 6 * BLOCK_ROWS + 123  # into single support, across blocks
    plant = MujocoPlant(plant_options(scenario))
    plant.reset(*standing_pose(plant.model, scenario.gait.step_width_m, scenario.controller.com_plan.height_m))
    controller = CompliantWalkController(scenario.gait, scenario.controller, model=load_robot_model())
    log = RunLog(cycles)
    rows = LoopLog(log, plant, controller, substeps=2)
    expected: dict[str, list] = {}
    for _ in range(cycles):
        reading = plant.read_sensors()
        truth = plant.truth()
        assert np.array_equal(truth.corner_pos, plant.data.site_xpos[plant.corner_sites]), "corner sensors = site_xpos"
        torque = controller.step(reading)
        plant.apply_torques(torque)
        plant.step(2)
        rows.after_step(reading.time_s, torque, 0.0)
        diag, sup = controller.diag, controller.diag.supporting_corners
        row = {"time": reading.time_s, "support": diag.support, "step_index": diag.step,
               "com_desired": diag.com_desired, "com_estimated": diag.com_estimated, "cop_desired": diag.cop_desired,
               "com_true_world": truth.com, "cop_true_world": truth.cop, "corner_force_true": truth.corner_force_n,
               "corner_pos_world": truth.corner_pos, "base_pos": truth.base_pos, "base_quat": truth.base_quat,
               "support_origin_world": (sup @ truth.corner_pos) / float(sup @ np.ones(8)), "supporting_corners": sup,
               "corner_force_desired": diag.corner_force_desired, "tau_desired": torque,
               "tau_applied": plant.applied_torques(), "q": plant.data.qpos[plant.joint_qpos],
               "qd": plant.data.qvel[plant.joint_dofs], "controller_mode": controller.mode,
               "sensor_fault": controller.reading_fault, "com_odometry": controller.odometry.com}
        for key, value in row.items():
            expected.setdefault(key, []).append(np.array(value, copy=True))
    rows.flush()
    out = log.arrays()
    assert len(set(out["support"].tolist())) > 1, "the run should reach single support"
    assert set(expected) | set(TIMING) == set(out) - set(log.meta)
    for key, values in expected.items():
        want = np.array(values).astype(out[key].dtype)
        assert out[key].shape == want.shape and out[key].tobytes() == want.tobytes(), key


@pytest.mark.parametrize("stop", [KeyboardInterrupt, RuntimeError])
@pytest.mark.parametrize("at", [BLOCK_ROWS, BLOCK_ROWS + 7])
def test_a_run_cut_short_keeps_the_rows_that_ran(stop, at):
    base = load_scenario("stand")
    scenario = dataclasses.replace(base, sim=dataclasses.replace(base.sim, duration=2 * (BLOCK_ROWS + 50) * 0.002))

    def cut(controller):
        step, calls = controller.step, []

        def counted(reading):
            if len(calls) == at:
                raise stop("cut")
            calls.append(1)
            return step(reading)
        controller.step = counted

    full, short = simulate(scenario), simulate(scenario, on_controller=cut)
    assert short.interrupted == (stop is KeyboardInterrupt) and (short.error is None) == (stop is KeyboardInterrupt)
    assert full.error is None and len(full.log["time"]) > at
    for key in ROW_FIELDS:
        assert len(short.log[key]) == at, key
        if key not in TIMING:
            assert short.log[key].tobytes() == full.log[key][:at].tobytes(), key


def test_the_ground_estimate_made_a_block_at_a_time_equals_one_update_per_row_bit_for_bit():
    rng = np.random.default_rng(3)
    k = 700  # double supports, single supports of either foot, a direct switch, across two blocks
    support = np.repeat([0, 1, 1, 0, 2, 1, 0, 2, 0], [40, 120, 5, 90, 110, 60, 100, 95, 80])[:k].astype(np.float64)
    times = np.arange(k) * 0.002
    corners = rng.normal(0.0, 0.02, (k, 8, 3)) + np.array([0.1, 0.0, 0.0])
    corners[:, :, 2] = np.repeat(np.cumsum(rng.normal(0.0, 1e-5, k))[:, None], 8, axis=1)  # settles: taken
    force = rng.uniform(0.0, 200.0, (k, 8))
    one = GroundEstimate()
    rows = zip(times, support, corners, force, strict=True)
    expected = np.array([one.update(float(t), int(s), c, f).copy() for t, s, c, f in rows])
    block = GroundEstimate()
    got = np.concatenate([_ground_rows(block, times[a:b], support[a:b], corners[a:b], force[a:b])
                          for a, b in ((0, 333), (333, k))])
    assert np.isfinite(expected[:, :, 3]).any()  # some estimates were made
    assert np.array_equal(got, expected, equal_nan=True)  # exact, NaN where none yet
