"""The path of a torque command to the motors: noise and transport delay.

The first-order lag of a servo is MuJoCo's own (filter dynamics on each motor, set in
``build.add_torque_lag``), so what the motors deliver, ``actuator_force`` and the load-cell
sensors, is the torque after noise, delay and lag. Without noise and delay a command goes
straight into ``ctrl`` and the physics runs in one ``mj_step`` call per control cycle.
"""

from __future__ import annotations

from collections import deque

import mujoco
import numpy as np

from compliant_walk.plant.build import PlantOptions

TORQUE_NOISE_STREAM = 2  # the stream of the plant's seed that draws the torque noise


class CommandPath:
    """Commands in, ``ctrl`` written at the physics step each takes effect."""

    def __init__(self, options: PlantOptions, model: mujoco.MjModel, data: mujoco.MjData, motors):
        self.model, self.data, self.ctrl, self.motors = model, data, data.ctrl, motors
        self.noise = options.plant.torque_noise  # [N m]
        self.rng = np.random.default_rng((options.sim.seed, TORQUE_NOISE_STREAM))
        self.delay_steps = options.torque_delay_steps
        self.pending: deque[tuple[int, np.ndarray]] = deque()  # (physics step it takes effect, command)
        self.steps = 0  # physics steps taken since the last reset

    def reset(self) -> None:
        self.pending.clear()
        self.steps = 0

    def command(self, torque_nm: np.ndarray) -> None:
        """Take a command [N m] now; it acts ``delay_steps`` physics steps later, held until the next."""
        if self.noise > 0:
            torque_nm = torque_nm + self.rng.normal(0.0, self.noise, len(torque_nm))
        if self.delay_steps:
            self.pending.append((self.steps + self.delay_steps, np.array(torque_nm, dtype=float)))
        else:
            self.ctrl[self.motors] = torque_nm

    def advance(self, n_steps: int) -> None:
        """Run ``n_steps`` physics steps, switching ``ctrl`` where a delayed command takes
        effect (at most twice a control cycle: before zero or one switch, and after)."""
        now, end, pending = self.steps, self.steps + n_steps, self.pending
        while now < end:
            while pending and pending[0][0] <= now:
                self.ctrl[self.motors] = pending.popleft()[1]
            until = min(pending[0][0], end) if pending else end
            mujoco.mj_step(self.model, self.data, until - now)
            now = until
        self.steps = end
