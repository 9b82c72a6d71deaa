"""Touchdown found without sole sensors: the swing foot's contact force estimated from
the measured joint torques (load cells), joint velocities and the controller's own model.

A generalised-momentum observer on the swing leg's five joints (De Luca's residual):

    p = M_leg,: qvel            (leg rows of the controller model's mass matrix)
    r_k = K (p_k - p_0 - sum_i (tau_i - g_i + r_i) dt)

converges to the external joint torque tau_ext = J_sole^T F with time constant 1/K, where
g is the leg's gravity torque (m g J_C,leg^T e_z) and F the ground's force on the sole.
Coriolis terms are neglected (slow swing). F is then the least-squares solution of
J_sole^T F = r over the leg's five joints. Unlike a static estimate, the observer sees an
impact at once, through the momentum the ground takes out of the leg.
"""

from __future__ import annotations

import numpy as np

GRAVITY_M_S2 = 9.81


class SwingContactObserver:
    """Momentum observer of the external torque on one leg [N m]; reset at each lift-off."""

    def __init__(self, gain_per_s: float, period_s: float):
        self.gain = gain_per_s
        self.period = period_s
        self.p0 = np.zeros(5)
        self.integral = np.zeros(5)
        self.residual = np.zeros(5)
        self.started = False

    def reset(self) -> None:
        self.started = False
        self.residual = np.zeros(5)

    def update(self, momentum: np.ndarray, tau_measured: np.ndarray, gravity_torque: np.ndarray) -> np.ndarray:
        """One cycle; returns the external torque estimate on the leg's joints [N m]."""
        if not self.started:
            self.p0 = momentum.copy()
            self.integral = np.zeros(5)
            self.started = True
        self.integral += (tau_measured - gravity_torque + self.residual) * self.period
        self.residual = self.gain * (momentum - self.p0 - self.integral)
        return self.residual


def leg_gravity_torque(com_jac_leg: np.ndarray, mass_kg: float) -> np.ndarray:
    """Gravity torque of the leg's joints from the whole-body CoM Jacobian (3, 5) [N m]."""
    return mass_kg * GRAVITY_M_S2 * com_jac_leg[2]


def sole_force_from_torque(sole_jac_leg: np.ndarray, external_torque: np.ndarray) -> np.ndarray:
    """Ground force on the sole [N] that best explains the leg's external torque."""
    # normal equations of J^T F = r (5 equations, 3 unknowns); J J^T is well conditioned
    # away from a straight knee
    return np.linalg.solve(sole_jac_leg @ sole_jac_leg.T, sole_jac_leg @ external_torque)
