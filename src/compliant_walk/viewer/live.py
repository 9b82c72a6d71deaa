"""The closed loop in MuJoCo's passive viewer: paced to real time (times ``speed``), with the
window's mouse perturbation acting on the plant and the support marks drawn.

:class:`LiveViewer` is a ``LoopWatcher`` of :func:`compliant_walk.sim.closed_loop.simulate`:
the loop stays the one ``run`` uses, and the controller still gets only sensor readings.
The window shows a copy of the plant's state, refreshed ``REFRESH_HZ`` times a (wall)
second; at each refresh the viewer's perturbation (which the window's thread changes as
the mouse drags) is copied, and the plant applies it with ``mjv_applyPerturbForce`` before
every physics step (``MujocoPlant.disturbance``): the spring force MuJoCo's viewer uses,
from the dragged reference to the body's pose at that step.
"""

from __future__ import annotations

import os
import sys
import threading
import time
import warnings

import mujoco

from compliant_walk.viewer.marks import draw_marks, marks_of
from compliant_walk.viewer.steering import HELP as STEERING_HELP
from compliant_walk.viewer.steering import KeySteering

REFRESH_HZ = 60.0          # window refreshes per wall-clock second
MAX_LAG_S = 0.25           # behind the pace by more than this (a slow machine, a stalled window):
                           # the pacing restarts from now instead of racing to catch up
SLEEP_MIN_S = 0.001        # ahead of the pace by less than this: no sleep
CLOSE_WAIT_S = 10.0        # the longest close() waits for the window's thread to end
PERTURB_FIELDS = ("select", "flexselect", "skinselect", "active", "active2", "refpos", "refquat", "refselpos",
                  "localpos", "localmass", "scale")
HELP = ("double-click a body to select it; Ctrl + right-drag pushes it, Ctrl + left-drag twists it; "
        f"{STEERING_HELP}; close the window to write the outputs")


class ViewerUnavailable(RuntimeError):
    """No window can be opened here; the message says why."""


def display_problem() -> str | None:
    """Why no window can be opened here (no display, or GLFW cannot open it), or None.

    GLFW is tried here, in this thread, because the viewer's own start-up ends the process
    (exit status 1) when GLFW fails in its thread."""
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return "no display (neither DISPLAY nor WAYLAND_DISPLAY is set)"
    try:
        import glfw
    except Exception as err:  # mujoco installs glfw; a broken install is reported, not raised
        return f"GLFW cannot be loaded ({type(err).__name__}: {err})"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            ok = bool(glfw.init())
        except Exception as err:  # glfw raises instead of warning when told to
            ok, caught = False, [err]
    if not ok:
        why = (str(getattr(caught[0], "message", caught[0])) if caught else "glfw.init() failed")
        return f"GLFW cannot open the display: {why}"
    glfw.terminate()
    return None


def copy_perturb(src: mujoco.MjvPerturb, dst: mujoco.MjvPerturb) -> None:
    """Copy what ``mjv_applyPerturbForce`` reads from one perturbation to another."""
    for name in PERTURB_FIELDS:
        setattr(dst, name, getattr(src, name))


class LiveViewer:
    """Shows the loop in a passive viewer window; see the module docstring.

    Args:
        speed: simulated seconds per wall-clock second (1: real time; the loop cannot run
            faster than the machine allows).
        duration_s: end the run, and close the window, at this simulated time [s]; None:
            at the scenario's end, and the window stays open until it is closed.
    """

    def __init__(self, speed: float = 1.0, duration_s: float | None = None):
        self.speed, self.duration_s = speed, duration_s
        self.handle = None
        self.plant = self.controller = None
        self.perturb = mujoco.MjvPerturb()  # the loop's copy of the window's perturbation
        self.wall0, self.sim0, self.next_refresh = 0.0, None, 0.0
        self.refreshes = 0
        self.window_threads: list[threading.Thread] = []  # the window's own thread, started by launch_passive
        self.steering: KeySteering | None = None  # the arrow keys' command (the dynamic gait only)

    def attach(self, plant, controller) -> None:
        """Open the window on the plant's model and data (ViewerUnavailable if it cannot)."""
        import mujoco.viewer

        problem = display_problem()
        if problem:
            raise ViewerUnavailable(problem)
        before = set(threading.enumerate())
        if str(controller.gait.mode) == "dynamic":
            self.steering = KeySteering(controller.command_limits)
        keys = None if self.steering is None else self.steering.on_key
        try:
            self.handle = mujoco.viewer.launch_passive(plant.model, plant.data, show_left_ui=False, key_callback=keys)
            self.window_threads = [t for t in threading.enumerate() if t not in before]
        except Exception as err:  # GLFW cannot open a window, no mjpython on macOS, ...
            raise ViewerUnavailable(f"{type(err).__name__}: {(str(err).splitlines() or [''])[0]}") from err
        self.plant, self.controller = plant, controller
        with self.handle.lock():
            cam = self.handle.cam
            cam.type, cam.trackbodyid = mujoco.mjtCamera.mjCAMERA_TRACKING, plant.trunk_id
            cam.distance, cam.azimuth, cam.elevation = 3.0, 140.0, -14.0
            self.handle.opt.flags[mujoco.mjtVisFlag.mjVIS_TRANSPARENT] = 1  # the CoM mark inside the trunk shows
        plant.disturbance = self._disturb
        self.sim0 = None  # the pace starts at the first cycle (the loop's own start-up is not paced)

    def _disturb(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        mujoco.mjv_applyPerturbForce(model, data, self.perturb)

    def running(self) -> bool:
        return self.handle is not None and self.handle.is_running()

    def refresh(self, marks: bool = True) -> None:
        """Take the window's perturbation, redraw the marks, show the plant's current state."""
        with self.handle.lock():
            copy_perturb(self.handle.perturb, self.perturb)
            if marks:
                truth = self.plant.truth()
                draw_marks(self.handle.user_scn, marks_of(self.controller.diag, truth.corner_pos, truth.cop))
        self.handle.sync()
        self.refreshes += 1

    def after_cycle(self, time_s: float) -> bool:
        """Refresh the window when due and keep the pace; False (end the run) once the
        window is closed or ``duration_s`` is reached."""
        t = self.plant.time_s
        if self.duration_s is not None and t >= self.duration_s - 1e-9:
            return False
        steer = None if self.steering is None else self.steering.take()
        if steer is not None:
            self.controller.command(*steer)
        now = time.perf_counter()
        if self.sim0 is None:
            self.wall0, self.sim0 = now, t
        if now >= self.next_refresh:
            if not self.handle.is_running():
                return False
            self.refresh()
            self.next_refresh = now + 1.0 / REFRESH_HZ
        ahead = self.wall0 + (t - self.sim0) / self.speed - now
        if ahead > SLEEP_MIN_S:
            time.sleep(ahead)
        elif ahead < -MAX_LAG_S:
            self.wall0, self.sim0 = now, t
        return True

    def hold(self) -> bool:
        """After the run: show its last state until the window is closed (at once with a
        ``duration_s``). A Ctrl-C stops waiting: True if one did."""
        if self.plant is not None:
            self.plant.disturbance = None
        if self.duration_s is not None or not self.running():
            return False
        try:
            while self.handle.is_running():
                self.refresh(marks=False)
                time.sleep(1.0 / 30.0)
        except KeyboardInterrupt:
            return True
        return False

    def close(self) -> None:
        """Close the window and wait for its thread to end (a process that exits while the
        window's thread still tears down can crash on the way out: seen as SIGSEGV)."""
        if self.handle is not None:
            self.handle.close()
            self.handle = None
        for thread in self.window_threads:
            thread.join(timeout=CLOSE_WAIT_S)
        self.window_threads = []
