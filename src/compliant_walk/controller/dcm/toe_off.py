"""The DCM plan's side of toe-off: how far a single support's VRP rolls from heel to toe.

With ``controller.dcm.heel_to_toe`` = f, each single support's VRP moves from f times the
sole's half length behind the stance sole centre to as far ahead of it (dcm_plan.py,
``rolling_waypoints``): late in a step the plan puts the CoP toward the toe line, where a
stance foot whose ankle nears its dorsiflexion limit realises it (the contact side of toe-off:
controller/forces/toe_off.py). The length comes from the robot's sole corners.
"""

from __future__ import annotations

import mujoco
import numpy as np


def sole_half_length_m(model: mujoco.MjModel, corner_ids: list[int]) -> float:
    """Half the sole's length [m]: half the spread along the foot's x of the first foot's four
    corner sites (``corner_ids``, names.CORNER_SITES' order, ids in ``model``)."""
    x = np.array([model.site_pos[k, 0] for k in corner_ids[:4]])
    return 0.5 * float(x.max() - x.min())


def roll_m(heel_to_toe: float, half_length_m: float) -> float:
    """The VRP's roll each side of the sole centre [m]: ``heel_to_toe`` (0-1) of the half length."""
    if not 0.0 <= heel_to_toe <= 1.0 or half_length_m < 0.0:
        raise ValueError(f"heel_to_toe must be in [0, 1] and the half length >= 0, got {heel_to_toe!r}, "
                         f"{half_length_m!r}")
    return heel_to_toe * half_length_m
