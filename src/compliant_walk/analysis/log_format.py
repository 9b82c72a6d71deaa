"""The run log: what a simulation records, one row per 2 ms control cycle.

A log is a mapping from names to numpy arrays (``log.npz`` on disk, a ``dict`` in memory).
N is the number of control cycles, K the number of planned footsteps. This docstring is the
contract between the simulator, which writes the log, and the analysis, which reads it.

Frames: W is the simulator's world frame. S is the controller's support frame
(gravity-aligned, axes parallel to W in the simulator, origin at the centre of the current
support polygon on the sole plane), re-anchored at every change of support, so quantities
in S jump at support switches. World position = value in S + ``support_origin_world``.

Required keys
    ``time`` (N,) s: time of the cycle.
    ``support`` (N,) int: 0 double support, 1 left foot only, 2 right foot only
        (``compliant_walk.controller.interface.enums.Support``).
    ``step_index`` (N,) int: number of completed steps so far.
    ``com_desired``, ``com_estimated`` (N, 3) m: desired and estimated CoM in S.
    ``support_origin_world`` (N, 3) m: world position of S's origin, from the true sole
        corners of the supporting feet.
    ``com_true_world`` (N, 3) m: true CoM in W.
    ``cop_desired`` (N, 3) m in S; ``cop_true_world`` (N, 3) m in W: the centre of the
        simulated corner forces at the true corner positions (NaN rows without contact).
    ``tau_desired``, ``tau_applied`` (N, 12) N m: joint torques, joint order of
        ``compliant_walk.robot.names.JOINTS`` (left leg then right leg: hip_yaw, hip_roll,
        hip_pitch, knee, ankle_pitch, ankle_roll).
    ``corner_force_desired``, ``corner_force_true`` (N, 8) N: force at each sole corner,
        order of ``names.CORNER_SITES`` (left foot front_left, front_right, back_right,
        back_left, then the right foot). Desired: the vertical force of eq. (3). Simulated:
        the normal contact force (a plant-only MuJoCo touch sensor around the corner),
        which is the vertical force on level ground and within 0.4 % of it on a 5 deg board.
    ``corner_pos_world`` (N, 8, 3) m: true corner positions in W.
    ``supporting_corners`` (N, 8) bool: corners the controller treats as supporting.
    ``q`` (N, 12) rad, ``qd`` (N, 12) rad/s: true joint angles and velocities.
    ``base_pos`` (N, 3) m and ``base_quat`` (N, 4) wxyz: trunk pose in W.
    ``controller_time_us`` (N,) us: wall time of each controller call.
    ``footstep_plan`` (K, 3) m: planned sole-centre footholds in the plan frame (= W at
        t = 0); ``footstep_side`` (K,) int: 0 left, 1 right
        (``enums.Foot``).
    ``joint_names`` (12,) str, ``corner_names`` (8,) str.
    ``scenario`` 0-d str; ``control_period`` 0-d float s; ``physics_dt`` 0-d float s.

Optional keys (every simulated run writes the first three)
    ``controller_mode`` (N,) int: 0 normal, 1 safe mode (``controller.safe_mode.ControllerMode``).
    ``sensor_fault`` (N,) bool: the cycle's sensor reading was bad and replaced by the last good one.
    ``com_odometry`` (N, 3) m: the controller's leg-odometry CoM in the start frame O (origin
        at the midpoint of the sole centres at t = 0, axes of W; controller/estimation/odometry.py).
    ``board_angle_deg`` (N,) deg: rocker-board tilt.
    ``board_axis_world`` (2, 3) m: two points on the rocking axis.
    ``board_corners_world`` (4, 3) m: board footprint at rest, in order around it.
    ``terrain_type`` 0-d str.
    ``gait_goal`` (3,) m, m, deg: the ``[gait] goal`` of a walk to a goal, in the start frame O.
    ``sole_rpy_deg`` (N, 2, 3) deg: true roll, pitch, yaw of the left and right sole (terrain runs).
    ``ground_estimate`` (N, 2, 4): the controller's ground under each foot from its own kinematics
        at the end of each double support: height [m], slope along x and y [deg], its time [s]
        (NaN: none yet; controller/swing/ground_estimate.py; terrain runs).
    ``terrain_profile`` (P, 3) m: x, the true ground height under the left and the right
        footholds' lines; ``terrain_heights`` (H, W) m on the grid ``terrain_heights_extent``
        (4,) x0, x1, y0, y1 m; ``terrain_zones`` (Z, 4): each patch's x0, x1 [m], friction,
        solref time constant [s] (NaN: the plant's). Terrain runs (plant/ground_shape.py).
    ``dcm_desired``, ``dcm_estimated`` (N, 3) m in S: the DCM reference and the measured DCM
        x + xd / omega (dynamic gait; z is the CoM's height).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from compliant_walk.controller.interface.enums import Support
from compliant_walk.errors import CompliantWalkError

Log = Mapping[str, Any]
"""A run log: names to numpy arrays (a dict, or the NpzFile of ``np.load``)."""

# the ``support`` codes, the controller's own (enums.Support)
SUPPORT_DOUBLE, SUPPORT_LEFT, SUPPORT_RIGHT = Support.DOUBLE, Support.LEFT, Support.RIGHT

# Shape of each key: "N" = number of cycles, "K" = number of footsteps, ints are fixed.
_REQUIRED_SHAPES: dict[str, tuple[int | str, ...]] = {
    "time": ("N",),
    "support": ("N",),
    "step_index": ("N",),
    "com_desired": ("N", 3),
    "com_estimated": ("N", 3),
    "support_origin_world": ("N", 3),
    "com_true_world": ("N", 3),
    "cop_desired": ("N", 3),
    "cop_true_world": ("N", 3),
    "tau_desired": ("N", 12),
    "tau_applied": ("N", 12),
    "corner_force_desired": ("N", 8),
    "corner_force_true": ("N", 8),
    "corner_pos_world": ("N", 8, 3),
    "supporting_corners": ("N", 8),
    "q": ("N", 12),
    "qd": ("N", 12),
    "base_pos": ("N", 3),
    "base_quat": ("N", 4),
    "controller_time_us": ("N",),
    "footstep_plan": ("K", 3),
    "footstep_side": ("K",),
    "joint_names": (12,),
    "corner_names": (8,),
    "scenario": (),
    "control_period": (),
    "physics_dt": (),
}

_OPTIONAL_SHAPES: dict[str, tuple[int | str, ...]] = {
    "controller_mode": ("N",),
    "sensor_fault": ("N",),
    "com_odometry": ("N", 3),
    "board_angle_deg": ("N",),
    "board_axis_world": (2, 3),
    "board_corners_world": (4, 3),
    "terrain_type": (),
    "gait_goal": (3,),
    "sole_rpy_deg": ("N", 2, 3),
    "ground_estimate": ("N", 2, 4),
    "terrain_profile": ("P", 3),
    "terrain_heights": ("H", "W"),
    "terrain_heights_extent": (4,),
    "terrain_zones": ("Z", 4),
    "dcm_desired": ("N", 3),
    "dcm_estimated": ("N", 3),
}

REQUIRED_KEYS: tuple[str, ...] = tuple(_REQUIRED_SHAPES)
"""Keys every log must hold."""

OPTIONAL_KEYS: tuple[str, ...] = tuple(_OPTIONAL_SHAPES)
"""Keys a simulated run adds (the controller mode, the fault flag) and a terrain run adds."""


class LogFormatError(CompliantWalkError, ValueError):
    """A log lacks a required key or holds an array of the wrong shape."""


def _shape_text(spec: tuple[int | str, ...]) -> str:
    return "(" + ", ".join(str(s) for s in spec) + ("," if len(spec) == 1 else "") + ")"


def check_log(log: Log) -> None:
    """Check a log against the format above.

    Args:
        log: the run log.

    Raises:
        LogFormatError (a ValueError): naming every missing key and every array whose
            shape does not match (N taken from ``time``, K from ``footstep_plan``).
    """
    missing = [k for k in REQUIRED_KEYS if k not in log]
    problems: list[str] = []
    if missing:
        problems.append("missing key(s): " + ", ".join(missing))
    sizes: dict[str, int] = {}
    for anchor, dim in (("time", "N"), ("footstep_plan", "K")):
        if anchor in log and np.ndim(log[anchor]) >= 1:
            sizes[dim] = int(np.shape(log[anchor])[0])
    specs = {**_REQUIRED_SHAPES, **{k: v for k, v in _OPTIONAL_SHAPES.items() if k in log}}
    for key, spec in specs.items():
        if key not in log:
            continue
        shape = tuple(np.shape(log[key]))
        ok = len(shape) == len(spec) and all(
            s == (sizes.get(d, s) if isinstance(d, str) else d) for s, d in zip(shape, spec, strict=False)
        )
        if not ok:
            problems.append(f"{key}: shape {shape}, expected {_shape_text(spec)} with {_sizes_text(sizes)}")
    if problems:
        raise LogFormatError("bad run log: " + "; ".join(problems))


def _sizes_text(sizes: Mapping[str, int]) -> str:
    return ", ".join(f"{k}={v}" for k, v in sizes.items()) or "no reference sizes"


def n_rows(log: Log | None) -> int:
    """Number of control cycles in a log (0 when it is None or has no ``time``)."""
    if log is None or "time" not in log:
        return 0
    return int(np.size(log["time"]))
