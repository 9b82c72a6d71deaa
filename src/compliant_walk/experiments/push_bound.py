"""The capture-point bound of a push: the largest impulse a robot that does not step can take.

A push of impulse J [N s] on a robot of mass m adds J / m to its CoM velocity. With the
linear inverted pendulum at CoM height z, omega = sqrt(g / z), the capture point
xi = x + v / omega must stay inside the support polygon; the push moves it by
J / (m omega), so the impulse is bounded by ``m * omega * d``, d the distance from the
capture point before the push to the polygon's edge in the push direction. For a robot at
rest xi is the CoM's ground projection; in a walk the CoM moves (0.2 m/s sideways in the
middle of a transfer), and its capture point is that far (5.6 cm) closer to one edge and
farther from the other. m is the controller's model mass; x, v and z come from the log of
an unpushed run at the push time (true CoM and its velocity, true corners of the loaded
feet). ``distance_from_com_m`` keeps the CoM's own distance, for comparison, and
``standing_distance_m`` the distance from the middle of the support (the mean of the hull's
vertices): the bound of standing still there, which a push a stepping robot survives may exceed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from compliant_walk.analysis.cop_margin import loaded_corners
from compliant_walk.analysis.geometry import convex_hull_2d
from compliant_walk.controller.blocks import gravity_m_s2
from compliant_walk.robot import load_robot_model, names


@dataclass(frozen=True)
class PushBound:
    """The bound m * omega * d [N s] and its parts."""

    mass_kg: float
    com_height_m: float
    omega_1_s: float
    distance_m: float          # from the capture point before the push to the edge [m]
    bound_ns: float
    com_speed_m_s: float = 0.0          # the true CoM's horizontal velocity along the push [m/s]
    distance_from_com_m: float = 0.0    # from the CoM's projection to the edge [m]
    standing_distance_m: float = 0.0    # from the support polygon's centroid to the edge [m]

    @property
    def com_bound_ns(self) -> float:
        """m omega d with d from the CoM instead of the capture point [N s] (the bound of a robot at rest there)."""
        return self.mass_kg * self.omega_1_s * self.distance_from_com_m

    @property
    def standing_bound_ns(self) -> float:
        """m omega d with d from the centroid of the support at the push [N s]: the bound of
        standing still on that support (in single support, on the stance foot alone) and not stepping."""
        return self.mass_kg * self.omega_1_s * self.standing_distance_m


def model_mass_kg(robot=None) -> float:
    """Total mass of the controller's model of ``robot`` (a RobotDescription; None: TaeMu)
    [kg]: the subtree of its trunk."""
    import mujoco

    from compliant_walk.robot.adapter import robot_names

    model = load_robot_model(robot)
    trunk_body = names.TRUNK_BODY if robot is None else robot_names(robot).trunk_body
    trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, trunk_body)
    return float(model.body_subtreemass[trunk])


def model_gravity_m_s2() -> float:
    """The magnitude of the robot model's gravity [m/s^2] (as the controller takes it)."""
    return gravity_m_s2(load_robot_model())


def ray_to_polygon_edge(point: np.ndarray, direction: np.ndarray, hull: np.ndarray) -> float:
    """Distance [m] from ``point`` along the unit ``direction`` to the edge of the convex
    polygon ``hull`` (counter-clockwise vertices); 0 when the point is outside it."""
    best = math.inf
    n = len(hull)
    for i in range(n):
        a, b = hull[i], hull[(i + 1) % n]
        edge = b - a
        if (edge[0] * (point[1] - a[1]) - edge[1] * (point[0] - a[0])) < 0:
            return 0.0  # right of a counter-clockwise edge: outside
        denom = direction[0] * edge[1] - direction[1] * edge[0]
        if abs(denom) < 1e-12:
            continue
        diff = a - point
        t = (diff[0] * edge[1] - diff[1] * edge[0]) / denom
        s = (diff[0] * direction[1] - diff[1] * direction[0]) / denom
        if t >= 0.0 and -1e-9 <= s <= 1.0 + 1e-9:
            best = min(best, t)
    return 0.0 if not math.isfinite(best) else float(best)


def push_bound(log: dict, time_s: float, direction: np.ndarray, mass_kg: float,
               gravity_m_s2: float | None = None) -> PushBound:
    """The bound for a push starting at ``time_s`` in the unit world ``direction`` (x, y);
    ``gravity_m_s2`` [m/s^2] defaults to the robot model's."""
    i = int(np.searchsorted(np.asarray(log["time"]), time_s))
    i = min(i, len(log["time"]) - 1)
    corners = np.asarray(log["corner_pos_world"])[i]
    loaded = loaded_corners(log)[i]
    com = np.asarray(log["com_true_world"])[i]
    velocity = com_velocity(log, i)
    hull = convex_hull_2d(corners[loaded][:, :2])
    height = float(com[2] - corners[loaded][:, 2].mean()) if loaded.any() else float(com[2])
    g = model_gravity_m_s2() if gravity_m_s2 is None else gravity_m_s2
    omega = math.sqrt(g / height)
    unit = np.asarray(direction, dtype=float)[:2]
    capture = com[:2] + velocity / omega
    if len(hull) >= 3:
        from_com, distance = ray_to_polygon_edge(com[:2], unit, hull), ray_to_polygon_edge(capture, unit, hull)
    else:
        from_com = distance = 0.0
    standing = ray_to_polygon_edge(hull.mean(axis=0), unit, hull) if len(hull) >= 3 else 0.0
    return PushBound(mass_kg=mass_kg, com_height_m=height, omega_1_s=omega, distance_m=distance,
                     bound_ns=mass_kg * omega * distance, com_speed_m_s=float(velocity @ unit),
                     distance_from_com_m=from_com, standing_distance_m=standing)


VELOCITY_WINDOW_S = 0.01  # the CoM velocity is a central difference over +-this [s]


def com_velocity(log: dict, i: int) -> np.ndarray:
    """(2,) the true CoM's horizontal velocity [m/s] at row ``i``: a central difference over
    +-VELOCITY_WINDOW_S (one-sided at the log's ends; zero for a one-row log)."""
    time, com = np.asarray(log["time"]), np.asarray(log["com_true_world"])
    a = int(np.searchsorted(time, time[i] - VELOCITY_WINDOW_S))
    b = min(int(np.searchsorted(time, time[i] + VELOCITY_WINDOW_S)), len(time) - 1)
    if b <= a:
        return np.zeros(2)
    return (com[b, :2] - com[a, :2]) / float(time[b] - time[a])
