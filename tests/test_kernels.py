"""The compiled kernels (controller/jit.py) compute what their plain Python computes.

Every kernel is ordinary Python that numba compiles; with ``NUMBA_DISABLE_JIT=1`` the same
code runs uncompiled. A one-step level walk is recorded here (compiled), then its sensor
readings are replayed through a fresh controller in a subprocess with the compiler off:
the torques must agree to 1e-9 N m on every cycle (both are float64; only the order of
floating-point operations may differ, and numba keeps it).
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys

import numpy as np

from compliant_walk.closed_loop import simulate
from compliant_walk.scenarios import load_scenario

TORQUE_TOL_NM = 1e-9

REPLAY = """
import pickle, sys
import numpy as np
from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.estimation import fill_state
assert not hasattr(fill_state, "signatures"), "the kernels must run uncompiled here"
with open(sys.argv[1], "rb") as f:
    gait, config, period, readings = pickle.load(f)
controller = CompliantWalkController(gait, config, control_period_s=period)
np.save(sys.argv[2], np.array([controller.step(r) for r in readings]))
"""


def test_controller_torques_are_the_same_with_the_compiler_off(tmp_path):
    scenario = load_scenario("level").with_steps(1)
    readings, torques = [], []

    def record(controller):
        step = controller.step

        def recorded(reading):
            readings.append(reading)
            torques.append(step(reading).copy())
            return torques[-1]
        controller.step = recorded

    result = simulate(scenario, on_controller=record)
    assert result.error is None and not result.fell and result.steps_completed == 1
    swing_cycles = int(np.sum(result.log["support"] != 0))
    assert swing_cycles > 100, f"the recording must cover a swing (it has {swing_cycles} single-support cycles)"
    recording = tmp_path / "readings.pkl"
    with open(recording, "wb") as f:
        pickle.dump((scenario.gait, scenario.controller, scenario.sim.control_period, readings), f)
    out = tmp_path / "torques.npy"
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    done = subprocess.run([sys.executable, "-c", REPLAY, str(recording), str(out)], env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    uncompiled = np.load(out)
    assert uncompiled.shape == (len(readings), 12)
    difference = np.abs(uncompiled - np.array(torques)).max()
    assert difference <= TORQUE_TOL_NM, f"compiled and plain-Python torques differ by {difference:.3g} N m (limit 1e-9)"
