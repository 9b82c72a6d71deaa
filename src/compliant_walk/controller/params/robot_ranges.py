"""Whether a robot's joint ranges let it take the dynamic gait's steps: the range each leg
joint uses in the touchdown pose, from the model alone.

The pose: the trunk level, both soles flat ``step_length_m`` apart in x (the left behind) and
``step_width_m`` apart in y, the CoM at the walking height above their midpoint; solved
without the joints' range limits (robot_torques.py's damped least squares), so that a joint
asked past its range says by how much. A joint's use is its angle over the end of its range
it turns toward (1: at the limit). The rear ankle's dorsiflexion is the one that grows as the
CoM goes down with a long step: TaeMu's dynamic gait (0.4 m steps, CoM 0.64 m) asks it for
1.08 of its range (a foot that lifts its heel a little before lift-off); a lower CoM asks for
more.
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.params.robot_torques import _pose
from compliant_walk.robot.robot_names import RobotNames

HEIGHT_TOL_M = 1e-3  # the CoM height found to within this [m]


def joint_use(model, robot: RobotNames, step_length_m: float, step_width_m: float, com_height_m: float) -> dict[str, float]:
    """Each leg joint's use of its range in the touchdown pose (module docstring), by joint name;
    an unlimited joint uses 0."""
    data, _ = _pose(model, robot, step_width_m, com_height_m, None, 0.0,
                    feet_x=(-0.5 * step_length_m, 0.5 * step_length_m), clip=False)
    out = {}
    for name in robot.joints:
        jid = model.joint(name).id
        q, (lo, hi) = float(data.qpos[model.jnt_qposadr[jid]]), model.jnt_range[jid]
        end = hi if q > 0.0 else lo  # the end of the range it turns toward
        out[name] = float(q / end) if model.jnt_limited[jid] and q * end > 0.0 else 0.0
    return out


def most_used(model, robot: RobotNames, step_length_m: float, step_width_m: float, com_height_m: float) -> tuple[str, float]:
    """(joint, use) of the leg joint that uses the most of its range in the touchdown pose."""
    use = joint_use(model, robot, step_length_m, step_width_m, com_height_m)
    name = max(use, key=use.get)
    return name, use[name]


def lowest_com_height_m(model, robot: RobotNames, step_length_m: float, step_width_m: float, lo_m: float, hi_m: float,
                        most_use: float) -> float:
    """The lowest CoM height in [``lo_m``, ``hi_m``] at which no leg joint uses more than
    ``most_use`` of its range in the touchdown pose (to HEIGHT_TOL_M, rounded up); ``hi_m``
    where none does."""
    def fits(h: float) -> bool:
        return most_used(model, robot, step_length_m, step_width_m, h)[1] <= most_use
    if fits(lo_m):
        return lo_m
    if not fits(hi_m):
        return hi_m
    while hi_m - lo_m > HEIGHT_TOL_M:  # the use falls as the CoM rises
        mid = 0.5 * (lo_m + hi_m)
        lo_m, hi_m = (lo_m, mid) if fits(mid) else (mid, hi_m)
    return float(np.ceil(hi_m / HEIGHT_TOL_M) * HEIGHT_TOL_M)
