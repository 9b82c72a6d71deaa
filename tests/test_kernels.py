"""The compiled kernels (controller/kernels/jit.py) compute what their plain Python computes.

Every kernel is ordinary Python that numba compiles; with ``NUMBA_DISABLE_JIT=1`` the same
code runs uncompiled. A one-step level walk is recorded here (compiled), then its sensor
readings are replayed through a fresh controller in a subprocess with the compiler off and
no warm-up: the torques must agree to 1e-9 N m on every cycle (both are float64; only the
order of floating-point operations may differ, and numba keeps it), so neither compiling
nor warming up (which ran in this process) changes what the controller computes.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys

import numpy as np

from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

TORQUE_TOL_NM = 1e-9

REPLAY = """
import pickle, sys
import numpy as np
from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.estimation.estimation import fill_state
assert not hasattr(fill_state, "signatures"), "the kernels must run uncompiled here"
with open(sys.argv[1], "rb") as f:
    gait, config, period, readings = pickle.load(f)
controller = CompliantWalkController(gait, config, control_period_s=period, warm_up=False)
np.save(sys.argv[2], np.array([controller.step(r) for r in readings]))
"""


def test_controller_torques_are_the_same_with_the_compiler_off(tmp_path):
    scenario = load_scenario("level").with_steps(1)
    readings, torques = [], []

    def record(controller):
        def recorded(reading, tau):
            readings.append(reading)
            torques.append(tau.copy())
        controller.add_observer(recorded)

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


def test_warming_the_kernels_up_leaves_the_controller_unchanged(monkeypatch):
    """The warm-up runs a throwaway twin; the controller itself gives the same torques (to
    0 N m: the same code on the same inputs) as one built without warming up."""
    import dataclasses

    from compliant_walk.controller import warm_up
    from compliant_walk.controller.controller import CompliantWalkController

    scenario = load_scenario("level").with_steps(1)
    monkeypatch.setattr(warm_up, "_done", False)
    calls = []
    original = warm_up.warm_up
    monkeypatch.setattr("compliant_walk.controller.controller.warm_up_kernels",
                        lambda c: (calls.append(1), original(c)))
    warmed = CompliantWalkController(scenario.gait, scenario.controller, warm_up=True)
    cold = CompliantWalkController(scenario.gait, scenario.controller, warm_up=False)
    assert calls == [1] and warm_up._done
    reading = warm_up.standing_reading(warmed.model)
    for k in range(200):
        r = dataclasses.replace(reading, time_s=0.002 * k)
        np.testing.assert_array_equal(warmed.step(r), cold.step(r))


def test_checked_once_checks_each_new_buffer_once_and_keeps_none_that_fail():
    """kernels/jit.CheckedOnce, what the cycle uses before an unchecked kernel: the same array
    is checked once; another array is checked when first seen; one whose check raises is not
    taken as checked; the oldest of more than ``slots`` arrays is checked again."""
    import pytest

    from compliant_walk.controller.kernels.jit import CheckedOnce

    calls = []

    def check(a):
        calls.append(a)
        if a.dtype != np.float64:
            raise ValueError("float64 expected")

    checked = CheckedOnce(check, slots=2)
    a, b, c, bad = np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3, dtype=np.int64)
    for _ in range(3):
        checked(a)
    assert len(calls) == 1, "the same array: checked once"
    checked(b)
    checked(a)
    assert len(calls) == 2, "a second array: checked when first seen, the first still taken as checked"
    for _ in range(2):
        with pytest.raises(ValueError):
            checked(bad)
    assert len(calls) == 4, "an array that fails is checked (and refused) every time"
    checked(c)  # a third: the oldest (a) leaves the two slots
    checked(a)
    assert len(calls) == 6
    with pytest.raises(ValueError):
        CheckedOnce(check, slots=0)
