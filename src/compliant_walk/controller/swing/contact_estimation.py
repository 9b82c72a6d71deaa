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
from compliant_walk.controller.kernels.records import new_record, record_dtype
from compliant_walk.controller.params.contact_params import TouchdownMode, TouchdownParams

LEG_JOINTS = 5        # the observed joints of a leg: hip roll, hip pitch, knee, ankle pitch, ankle roll
CORNERS_PER_FOOT = 4  # a foot's corners in the (8, ...) corner arrays: 4 foot .. 4 foot + 3
N_CORNERS = 2 * CORNERS_PER_FOOT  # KinematicState.jacobians: the corners' CoM-relative Jacobians, then the CoM's
# the observer's record (kernels/records.py), one column per observed joint
OBSERVER = record_dtype(
    ("gain", "f8"),                    # the observer's bandwidth K [1/s]
    ("period", "f8"),                  # the control period [s]
    ("alpha", "f8"),                   # the force low-pass's gain per cycle (1: none)
    ("started", "i8"),                 # 0 until the swing's first update
    ("p0", "f8", LEG_JOINTS),          # the momentum at the start [kg m^2/s]
    ("integral", "f8", LEG_JOINTS),    # the integral of tau - g + r [kg m^2/s]
    ("residual", "f8", LEG_JOINTS),    # the residual r, the external torque's estimate [N m]
    ("force", "f8", 3),                # the sole force, low-passed [N]
)


def contact_ends_swing(params: TouchdownParams) -> bool:
    """Whether a touchdown the observer feels ends the swing (``touchdown = "contact"`` with
    ``early_touchdown``); with ``touchdown = "time"`` the swing ends when its time is up."""
    return params.early and params.mode is TouchdownMode.CONTACT


def waits_for_contact(params: TouchdownParams) -> bool:
    """Whether a swing whose time is up may wait for the ground (the dynamic gait's late
    touchdown); never with ``touchdown = "time"``."""
    return params.mode is TouchdownMode.CONTACT


class SwingContactObserver:
    """Momentum observer of the external torque on one leg [N m], and the sole force [N] that
    explains it; reset at each lift-off."""

    def __init__(self, gain_per_s: float, period_s: float, filter_alpha: float = 1.0):
        self.gain = gain_per_s
        self.period = period_s
        self.filter_alpha = filter_alpha  # per-cycle gain of the low-pass on the force (1: none)
        self.record = new_record(OBSERVER)  # the kernel's state, :data:`OBSERVER`
        r = self.record[0]
        r.gain, r.period, r.alpha = gain_per_s, period_s, filter_alpha
        self.p0, self.integral, self.residual = r.p0, r.integral, r.residual  # views
        self.force = r.force  # the sole force estimate of the last update [N]
        self._checked = False  # whether this swing's arrays were checked (an attribute: a record's field costs ~1 us)
        self._seen: set[tuple] = set()  # the legs' arguments (foot, dofs, shapes) already checked in full

    @property
    def started(self) -> bool:
        """Whether this swing has had its first update."""
        return bool(self.record[0].started)

    def reset(self) -> None:
        self.record[0].started = 0
        self._checked = False
        self.residual[:] = 0.0

    def update(self, momentum: np.ndarray, tau_measured: np.ndarray, jacobians: np.ndarray, foot: Foot,
               dofs: np.ndarray, weight_n: float) -> np.ndarray:
        """One cycle for the leg of ``foot`` (its joints' columns ``dofs``), from what the
        caller hands over: the leg's generalised momentum M[dofs, :] qvel (computed by the
        estimator, which owns the posed model), its measured torques, the Jacobians of the
        estimate (KinematicState.jacobians (9, 3, nv): the corners' CoM-relative ones, then the
        CoM's) and the robot's weight m g [N]. Updates the external-torque residual and
        returns the ground force on the sole [N] that best explains it, low-passed (a view
        of :attr:`force`, refilled next cycle)."""
        if not self._checked:  # once a swing: what the kernel reads by index (it checks no bounds) ...
            key = (foot, dofs.dtype.str, dofs.tobytes(), momentum.shape, tau_measured.shape, jacobians.shape)
            if key not in self._seen:  # ... checked in full once per leg and shapes (about 9 us)
                _check(momentum, tau_measured, jacobians, foot, dofs)
                self._seen.add(key)
            self._checked = True
        # the kernel's unchecked entry (kernels/jit.py): the arrays are the estimator's and the
        # reading's, and their shapes were checked above at the swing's first update
        observe_swing_contact.unchecked(self.record, momentum, tau_measured, jacobians, int(foot), dofs, weight_n)
        return self.force


def _check(momentum, tau_measured, jacobians, foot, dofs) -> None:
    nv = jacobians.shape[-1]
    if (momentum.shape, tau_measured.shape, dofs.shape) != ((LEG_JOINTS,),) * 3 or dofs.dtype != np.int64:
        raise ValueError(f"momentum, torques and int64 dofs of the {LEG_JOINTS} leg joints expected, got "
                         f"{momentum.shape}, {tau_measured.shape}, {dofs.dtype} {dofs.shape}")
    if jacobians.shape != (N_CORNERS + 1, 3, nv):
        raise ValueError(f"Jacobians of shape (9, 3, nv) expected, got {jacobians.shape}")
    if foot not in (Foot.LEFT, Foot.RIGHT) or not (0 <= dofs.min() and dofs.max() < nv):
        raise ValueError(f"foot {foot!r} or dofs {dofs} out of range (nv = {nv})")


@kernel("void(observer, f8[:], f8[:], f8[:, :, :], i8, i8[:], f8)", writes=("observer",),
        records={"observer": OBSERVER})
def observe_swing_contact(observer, momentum, tau_measured, jacobians, foot, dofs, weight):
    """The observer step and the sole force (a kernel; ``observer``, :data:`OBSERVER`, is kept
    across cycles, its ``force`` the output).

    Units: momentum [kg m^2/s per rad], torques [N m], weight m g [N], force [N]; ``foot`` 0
    left, 1 right; ``dofs`` the leg's five columns of the Jacobians.

    g = m g J_C,leg^T e_z is the leg's gravity torque; the sole's Jacobian is the mean of its
    four corners' (their CoM-relative Jacobians plus the CoM's). F solves the normal
    equations J J^T F = J r of J^T F = r (5 equations, 3 unknowns); J J^T is well
    conditioned away from a straight knee. ``force`` holds last cycle's (low-passed)
    estimate on entry; ``alpha`` is the low-pass's gain per cycle (1: unfiltered).
    """
    o = observer[0]
    p0, integral, residual, force = o.p0, o.integral, o.residual, o.force
    gain, period, alpha = o.gain, o.period, o.alpha
    corner_minus_com_jac, com_jac = jacobians[:N_CORNERS], jacobians[N_CORNERS]
    n = dofs.shape[0]
    if o.started == 0:
        for j in range(n):
            p0[j] = momentum[j]
            integral[j] = 0.0
        for i in range(3):
            force[i] = 0.0
    o.started = 1
    for j in range(n):
        gravity = weight * com_jac[2, dofs[j]]
        integral[j] += (tau_measured[j] - gravity + residual[j]) * period
        residual[j] = gain * (momentum[j] - p0[j] - integral[j])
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
            rhs[a] += sole_jac[a, j] * residual[j]
            for b in range(3):
                normal[a, b] += sole_jac[a, j] * sole_jac[b, j]
    raw = np.empty(3)
    solve3(normal, rhs, raw)
    for i in range(3):
        force[i] += alpha * (raw[i] - force[i])
