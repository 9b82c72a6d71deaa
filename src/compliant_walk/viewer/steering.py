"""Steering the dynamic gait from the viewer's arrow keys (``compliant-walk view``).

MuJoCo's passive viewer hands every key it does not use itself to ``key_callback`` (GLFW key
codes, in the window's thread); its own arrow-key bindings (step the simulation forward or
back) act only in the managed viewer, paused, so in the passive one the arrows are free.
Up and Down change the forward speed by ``SPEED_STEP_M_S``, Left and Right the yaw rate by
``YAW_STEP_DEG_S`` (Left turns left), each clamped to the gait's limits. The window's thread
only records the new command; the loop's thread gives it to the controller after its next
cycle (:meth:`KeySteering.take`), so the controller is never called from two threads.
"""

from __future__ import annotations

import threading

# GLFW key codes (glfw.KEY_RIGHT ... glfw.KEY_UP)
KEY_RIGHT, KEY_LEFT, KEY_DOWN, KEY_UP = 262, 263, 264, 265
SPEED_STEP_M_S = 0.1   # forward speed per press of Up or Down [m/s]
YAW_STEP_DEG_S = 5.0   # yaw rate per press of Left or Right [deg/s]
HELP = "arrow keys steer the dynamic gait (Up/Down: speed, Left/Right: turn)"


class KeySteering:
    """The command the arrow keys set, within ``limits`` (a velocity_planner.CommandLimits)."""

    def __init__(self, limits):
        self.limits = limits
        self.command = (0.0, 0.0, 0.0)  # vx [m/s], vy [m/s], yaw rate [deg/s]
        self._pending: tuple[float, float, float] | None = None
        self._lock = threading.Lock()

    def on_key(self, keycode: int) -> bool:
        """The viewer's ``key_callback``: an arrow key changes the command; True if it did."""
        vx, vy, rate = self.command
        if keycode == KEY_UP:
            vx += SPEED_STEP_M_S
        elif keycode == KEY_DOWN:
            vx -= SPEED_STEP_M_S
        elif keycode == KEY_LEFT:
            rate += YAW_STEP_DEG_S
        elif keycode == KEY_RIGHT:
            rate -= YAW_STEP_DEG_S
        else:
            return False
        ranges = self.limits.ranges()
        vx = min(max(round(vx, 9), ranges["vx_m_s"][0]), ranges["vx_m_s"][1])
        rate = min(max(round(rate, 9), ranges["yaw_rate_deg_s"][0]), ranges["yaw_rate_deg_s"][1])
        with self._lock:
            self.command = self._pending = (vx, vy, rate)
        return True

    def take(self) -> tuple[float, float, float] | None:
        """The command set since the last call, or None (called from the loop's thread)."""
        with self._lock:
            pending, self._pending = self._pending, None
        return pending
