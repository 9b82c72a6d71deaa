"""Run ``stand`` in the live viewer and drag the trunk sideways from T_ON to T_OFF, as a
double-click on it and a Ctrl + right-drag would: the perturbation is set in the viewer's own
``perturb`` (under its lock), the way the window's thread sets it. Prints one JSON line:
physics steps the disturbance ran on, how many of them carried a force on the trunk,
control cycles, the trunk's largest sideways shift [m], fell, window refreshes.

Usage: python view_drag.py PULL_M  (0: no drag). Needs a display (run by tests/test_view.py).
"""

from __future__ import annotations

import json
import sys

import mujoco
import numpy as np

from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate
from compliant_walk.viewer.live import LiveViewer

T_ON_S, T_OFF_S, DURATION_S = 0.4, 0.8, 1.2


class Dragging(LiveViewer):
    steps = 0
    forced = 0

    def _disturb(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        super()._disturb(model, data)
        self.steps += 1
        self.forced += bool(np.any(data.xfrc_applied[self.plant.trunk_id] != 0.0))

    def _grab(self, p: mujoco.MjvPerturb) -> None:
        """What the window does on a double-click on the trunk and a Ctrl + right press."""
        m, d, trunk = self.plant.model, self.plant.data, self.plant.trunk_id
        scn, cam = mujoco.MjvScene(m, 100), mujoco.MjvCamera()
        cam.lookat[:], cam.distance = d.xpos[trunk], 3.0
        mujoco.mjv_updateScene(m, d, mujoco.MjvOption(), mujoco.MjvPerturb(), cam, mujoco.mjtCatBit.mjCAT_ALL, scn)
        p.select, p.localpos[:] = trunk, 0.0
        mujoco.mjv_initPerturb(m, d, scn, p)
        p.active = int(mujoco.mjtPertBit.mjPERT_TRANSLATE)

    def after_cycle(self, time_s: float) -> bool:
        t, pull = self.plant.time_s, float(sys.argv[1])
        with self.handle.lock():
            p = self.handle.perturb
            if pull and T_ON_S <= t < T_OFF_S:
                if not p.active:
                    self._grab(p)
                p.refselpos[:] = self.plant.data.xpos[self.plant.trunk_id] + [0.0, pull, 0.0]
            else:
                p.active = 0
        return super().after_cycle(time_s)


viewer = Dragging(speed=1.0, duration_s=DURATION_S)
try:
    result = simulate(load_scenario("stand"), watcher=viewer)
finally:
    viewer.close()
y = result.log["base_pos"][:, 1]
print(json.dumps({"steps": viewer.steps, "forced": viewer.forced, "cycles": int(len(y)),
                  "y_shift_m": float(np.abs(y - y[0]).max()), "fell": bool(result.fell),
                  "refreshes": viewer.refreshes}))
