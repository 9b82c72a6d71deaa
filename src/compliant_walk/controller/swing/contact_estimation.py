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

Under sensor noise the residual is noisy too (it contains K p, and p takes the gyro
through the trunk's inertia coupling, the encoders through M(q) and g(q)): measured on
`level`, a free-swing standard deviation of 17 N at 0.005 rad of encoder noise and 25 N
at 0.1 rad/s of gyro noise, against a 60 N threshold. The sole force is therefore passed
through a first-order low-pass (``filter_alpha``), and the swing leg compares it with its
own free-swing mean and spread (swing_leg.py).
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.interface.enums import Foot
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.linalg import solve3

LEG_JOINTS = 5        # the observed joints of a leg: hip roll, hip pitch, knee, ankle pitch, ankle roll
CORNERS_PER_FOOT = 4  # a foot's corners in the (8, ...) corner arrays: 4 foot .. 4 foot + 3
# rows of the observer's (3, 5) state
S_P0, S_INTEGRAL, S_RESIDUAL = 0, 1, 2  # momentum at the start, the integral, the residual r
N_STATE_ROWS = 3


class SwingContactObserver:
    """Momentum observer of the external torque on one leg [N m], and the sole force [N] that
    explains it; reset at each lift-off."""

    def __init__(self, gain_per_s: float, period_s: float, filter_alpha: float = 1.0):
        self.gain = gain_per_s
        self.period = period_s
        self.filter_alpha = filter_alpha  # per-cycle gain of the low-pass on the force (1: none)
        self.state = np.zeros((N_STATE_ROWS, LEG_JOINTS))  # rows S_*, one column per observed joint
        self.p0, self.integral, self.residual = (self.state[S_P0], self.state[S_INTEGRAL],
                                                 self.state[S_RESIDUAL])  # views of the rows
        self.force = np.zeros(3)  # the sole force estimate of the last update [N]
        self.started = False

    def reset(self) -> None:
        self.started = False
        self.residual[:] = 0.0

    def update(self, momentum: np.ndarray, tau_measured: np.ndarray, corner_minus_com_jac: np.ndarray,
               com_jac: np.ndarray, foot: Foot, dofs: np.ndarray, weight_n: float) -> np.ndarray:
        """One cycle for the leg of ``foot`` (its joints' columns ``dofs``), from what the
        caller hands over: the leg's generalised momentum M[dofs, :] qvel (computed by the
        estimator, which owns the posed model), its measured torques, the Jacobians of the
        estimate and the robot's weight m g [N]. Updates the external-torque residual and
        returns the ground force on the sole [N] that best explains it, low-passed (a view
        of :attr:`force`, refilled next cycle)."""
        if not self.started:  # once a swing: what the kernel reads by index (it checks no bounds)
            _check(momentum, tau_measured, corner_minus_com_jac, com_jac, foot, dofs)
        # the kernel's unchecked entry (kernels/jit.py): the arrays are the estimator's and the
        # reading's, and their shapes were checked above at the swing's first update
        observe_swing_contact.unchecked(momentum, tau_measured, corner_minus_com_jac, com_jac, int(foot), dofs, weight_n,
                                        self.gain, self.period, self.filter_alpha, not self.started, self.state,
                                        self.force)
        self.started = True
        return self.force


def _check(momentum, tau_measured, corner_minus_com_jac, com_jac, foot, dofs) -> None:
    nv = com_jac.shape[1]
    if (momentum.shape, tau_measured.shape, dofs.shape) != ((LEG_JOINTS,),) * 3 or dofs.dtype != np.int64:
        raise ValueError(f"momentum, torques and int64 dofs of the {LEG_JOINTS} leg joints expected, got "
                         f"{momentum.shape}, {tau_measured.shape}, {dofs.dtype} {dofs.shape}")
    if corner_minus_com_jac.shape != (2 * CORNERS_PER_FOOT, 3, nv) or com_jac.shape != (3, nv):
        raise ValueError(f"Jacobians of shape (8, 3, nv) and (3, nv) expected, got {corner_minus_com_jac.shape} "
                         f"and {com_jac.shape}")
    if foot not in (Foot.LEFT, Foot.RIGHT) or not (0 <= dofs.min() and dofs.max() < nv):
        raise ValueError(f"foot {foot!r} or dofs {dofs} out of range (nv = {nv})")


@kernel("void(f8[:], f8[:], f8[:, :, :], f8[:, :], i8, i8[:], f8, f8, f8, f8, b1, f8[:, :], f8[:])",
        writes=("state", "force"))
def observe_swing_contact(momentum, tau_measured, corner_minus_com_jac, com_jac, foot, dofs, weight, gain, period,
                          alpha, first, state, force):
    """The observer step and the sole force (a kernel; ``state`` (3, 5), rows ``S_*``, is kept
    across cycles, ``force`` its output).

    Units: momentum [kg m^2/s per rad], torques [N m], weight m g [N], gain [1/s], period [s],
    force [N]; ``foot`` 0 left, 1 right; ``dofs`` the leg's five columns of the Jacobians.

    g = m g J_C,leg^T e_z is the leg's gravity torque; the sole's Jacobian is the mean of its
    four corners' (their CoM-relative Jacobians plus the CoM's). F solves the normal
    equations J J^T F = J r of J^T F = r (5 equations, 3 unknowns); J J^T is well
    conditioned away from a straight knee. ``force`` holds last cycle's (low-passed)
    estimate on entry; ``alpha`` is the low-pass's gain per cycle (1: unfiltered).
    """
    n = dofs.shape[0]
    if first:
        for j in range(n):
            state[S_P0, j] = momentum[j]
            state[S_INTEGRAL, j] = 0.0
        for i in range(3):
            force[i] = 0.0
    for j in range(n):
        gravity = weight * com_jac[2, dofs[j]]
        state[S_INTEGRAL, j] += (tau_measured[j] - gravity + state[S_RESIDUAL, j]) * period
        state[S_RESIDUAL, j] = gain * (momentum[j] - state[S_P0, j] - state[S_INTEGRAL, j])
    sole_jac = np.zeros((3, n))
    for j in range(n):
        for i in range(3):
            acc = 0.0
            for k in range(CORNERS_PER_FOOT * foot, CORNERS_PER_FOOT * (foot + 1)):
                acc += corner_minus_com_jac[k, i, dofs[j]]
            sole_jac[i, j] = acc / CORNERS_PER_FOOT + com_jac[i, dofs[j]]
    normal = np.zeros((3, 3))
    rhs = np.zeros(3)
    for a in range(3):
        for j in range(n):
            rhs[a] += sole_jac[a, j] * state[S_RESIDUAL, j]
            for b in range(3):
                normal[a, b] += sole_jac[a, j] * sole_jac[b, j]
    raw = np.empty(3)
    solve3(normal, rhs, raw)
    for i in range(3):
        force[i] += alpha * (raw[i] - force[i])
