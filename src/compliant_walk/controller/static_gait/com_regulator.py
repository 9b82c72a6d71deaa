"""(1b) CoM regulator on the CoM-ZMP (point-mass) model.

    f_P = m (rdd_d + Kp (r_d - r_C) + Kd (rd_d - rd_C)) + m g e_z

feed-forward + PD + gravity compensation; with ``feedforward`` off the desired
acceleration rdd_d and velocity rd_d are both dropped (a PD on position toward a still
target, plus gravity). The desired ground applied force passes through
the CoM, which fixes the CoP on the ground at depth z_P below the CoM:

    x_P = z_P f_xP / f_zP,   y_P = z_P f_yP / f_zP   (measured from the CoM).

Beyond the paper: f_P passes through a first-order low-pass of time constant
``filter_s`` (0 turns it off, as in the paper). The D term sees the velocity of the CoM
relative to the loaded corners, which changes within a few milliseconds when a rocker board
hits its stop or a landing foot settles; unfiltered, that steps f_P and every joint torque
with it (``compliant-walk bench`` reports the largest torque jump with smooth allocation,
this filter included, and without).
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.estimation.model_error import ModelErrorEstimate, correct_f_p
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.static_gait.com_trajectory import REF_ACC, REF_POS, REF_VEL

# the kernel's parameter vector: where each parameter sits in it
P_KP, P_KD = 0, 3            # Kp x, y, z [1/s^2] at 0..2; Kd x, y, z [1/s] at 3..5
P_MASS = 6                   # total mass [kg]
P_GRAVITY = 7                # gravity's magnitude [m/s^2]
P_ERROR_LIMIT = 8            # bound on the horizontal CoM error [m]
P_FEEDFORWARD = 9            # 1: the desired acceleration and velocity are fed forward; 0: not
P_MIN_FRACTION, P_MAX_FRACTION = 10, 11  # f_zP kept in [min, max] m g
P_ALPHA = 12                 # the low-pass's gain per cycle, dt / (filter_s + dt) (1: no filter)
P_SUPPORT_ALPHA = 13         # the support velocity's low-pass gain per cycle, dt / (support_filter_s + dt)
N_PARAMS = 14
N_CORNERS = 8


class ComRegulator:
    """(1b) with its state: gains fixed at construction, and last cycle's f_P (the low-pass's
    state), corner loads (which weight the support's velocity and depth) and CoM error.

    The horizontal error is clipped to ``error_limit_m`` (docs/design.md, "Why the CoM error is saturated").
    """

    def __init__(self, *, mass_kg: float, gravity_m_s2: float, kp: tuple[float, float, float],
                 kd: tuple[float, float, float], error_limit_m: float = 0.05, feedforward: bool = True,
                 min_vertical_fraction: float = 0.3, max_vertical_fraction: float = 2.5, filter_s: float = 0.0,
                 period_s: float = 0.002, support_filter_s: float = 0.0):
        """Gains: ``kp``, ``kd`` for x, y, z [1/s^2, 1/s]; ``feedforward``: whether the desired
        CoM acceleration and velocity enter f_P; f_zP is kept in [min, max] fraction of m g;
        ``filter_s``: time constant of the low-pass on f_P [s] (0: none); ``support_filter_s``:
        that of the low-pass on the support's velocity, which the D term subtracts (0: none);
        ``period_s``: the control period [s]."""
        if filter_s < 0.0 or support_filter_s < 0.0 or period_s <= 0.0:
            raise ValueError(f"filter_s and support_filter_s must be >= 0 and period_s > 0, got {filter_s}, "
                             f"{support_filter_s} and {period_s}")
        if mass_kg <= 0.0 or gravity_m_s2 <= 0.0:
            raise ValueError(f"mass_kg and gravity_m_s2 must be > 0, got {mass_kg} and {gravity_m_s2}")
        self.mass_kg, self.gravity_m_s2 = float(mass_kg), float(gravity_m_s2)
        self.kp, self.kd = tuple(float(k) for k in kp), tuple(float(k) for k in kd)
        self.error_limit_m, self.feedforward = float(error_limit_m), bool(feedforward)
        self.min_vertical_fraction, self.max_vertical_fraction = float(min_vertical_fraction), float(max_vertical_fraction)
        self.filter_s, self.period_s = float(filter_s), float(period_s)
        self.support_filter_s = float(support_filter_s)
        params = np.empty(N_PARAMS)
        params[P_KP:P_KP + 3], params[P_KD:P_KD + 3] = self.kp, self.kd
        params[P_MASS], params[P_GRAVITY], params[P_ERROR_LIMIT] = self.mass_kg, self.gravity_m_s2, self.error_limit_m
        params[P_FEEDFORWARD] = 1.0 if self.feedforward else 0.0
        params[P_MIN_FRACTION], params[P_MAX_FRACTION] = self.min_vertical_fraction, self.max_vertical_fraction
        params[P_ALPHA] = self.period_s / (self.filter_s + self.period_s)
        params[P_SUPPORT_ALPHA] = self.period_s / (self.support_filter_s + self.period_s)
        params.flags.writeable = False
        self.params = params
        self.f_p = np.zeros(3)                  # last cycle's f_P [N] (f_zP = 0: none yet, no filtering)
        self.corner_loads = np.ones(N_CORNERS)  # last cycle's vertical corner forces [N] (none yet: alike)
        self.error_xy = np.zeros(2)             # last cycle's horizontal CoM error, desired - estimated [m]
        self.support_vel = np.full(3, np.nan)   # the low-passed support velocity [m/s] (nan: none yet)
        self._checked = False

    @property
    def weight_n(self) -> float:
        """m g [N]."""
        return self.mass_kg * self.gravity_m_s2

    def update(self, reference: np.ndarray, com: np.ndarray, com_vel: np.ndarray, corners: np.ndarray,
               corner_vel: np.ndarray, supporting: np.ndarray,
               estimate: ModelErrorEstimate | None = None) -> tuple[np.ndarray, np.ndarray]:
        """This cycle's f_P (3,) [N] and CoP (3,) [m, from the CoM], fresh arrays, from the
        regulator's state (see :meth:`ground_force` for the arguments); call
        :meth:`loads_applied` once the corner forces are known."""
        f_p, cop = self.f_p.copy(), np.empty(3)
        if not self._checked:  # the controller passes the same buffers every cycle: their shapes once
            _check(reference, com, com_vel, corners, corner_vel, self.corner_loads, supporting, f_p, cop)
            self._checked = True
        self.f_p = f_p
        if estimate is None:
            regulate(reference, com, com_vel, corners, corner_vel, self.corner_loads, supporting, self.params, f_p, cop,
                     self.error_xy, self.support_vel)
            return f_p, cop
        corrected = np.empty(3)  # one call for both blocks (numba's dispatch costs about 1 us per call here)
        regulate_corrected.unchecked(reference, com, com_vel, corners, corner_vel, self.corner_loads, supporting, self.params,
                           f_p, cop, self.error_xy, self.support_vel, estimate.params, estimate.accel, corrected)
        return corrected, cop

    def loads_applied(self, corner_fz: np.ndarray) -> None:
        """This cycle's (8,) vertical corner forces [N]: the next :meth:`update` weights the
        support by them (kept, not copied: pass an array no one refills)."""
        if corner_fz.shape != (N_CORNERS,):
            raise ValueError(f"corner loads must have shape ({N_CORNERS},), got {corner_fz.shape}")
        self.corner_loads = corner_fz

    def converged(self, tolerance_m: float) -> bool:
        """Was last cycle's horizontal CoM error below ``tolerance_m`` [m]? (True before the first.)"""
        return math.hypot(self.error_xy[0], self.error_xy[1]) < tolerance_m

    def ground_force(self, reference: np.ndarray, com: np.ndarray, com_vel: np.ndarray, corners: np.ndarray,
                     corner_vel: np.ndarray, last_fz: np.ndarray, supporting: np.ndarray,
                     f_p: np.ndarray, cop: np.ndarray, error_xy: np.ndarray | None = None) -> None:
        """Fill ``f_p`` (3,) [N] and ``cop`` (3,) from the CoM [m] for one cycle, given the state
        explicitly (the regulator's own is neither read nor changed).

        Args:
            reference: (4, 3) from (1a), rows ``com_trajectory.REF_*``: desired CoM from the
                anchor (unused), desired velocity [m/s], acceleration [m/s^2], desired CoM in G [m].
            com, com_vel: (3,) estimated CoM [m] and its velocity [m/s] in G (trunk at rest).
            corners, corner_vel: (8, 3) sole corners in G [m] and their velocities [m/s].
            last_fz: (8,) last cycle's vertical corner forces [N]; supporting: (8,) bool mask.
            f_p: holds last cycle's f_P on entry (the low-pass's state; f_zP = 0 the
                first time: no filtering then), this cycle's on return.
            error_xy: (2,) if given, receives the horizontal CoM error before clipping [m].

        The support moves with its loaded corners, so the CoM velocity is taken relative to
        the corners weighted by last cycle's vertical forces (a lifting or landing foot near
        0 N does not jolt it); the ground depth z_P is the same weighted corner height.
        """
        _check(reference, com, com_vel, corners, corner_vel, last_fz, supporting, f_p, cop)
        regulate(reference, com, com_vel, corners, corner_vel, last_fz, supporting, self.params, f_p, cop,
                 _SCRATCH_ERROR if error_xy is None else error_xy, np.full(3, np.nan))


_SCRATCH_ERROR = np.zeros(2)
_SHAPES = ((4, 3), (3,), (3,), (N_CORNERS, 3), (N_CORNERS, 3), (N_CORNERS,), (N_CORNERS,), (3,), (3,))


def _check(*arrays: np.ndarray) -> None:
    """The shapes the kernel reads by index (it checks no bounds; numba's dispatch checks the dtypes)."""
    shapes = tuple(a.shape for a in arrays)
    if shapes != _SHAPES:
        raise ValueError(f"ComRegulator.ground_force: shapes {shapes}, expected {_SHAPES}")


@kernel("f8(f8[:, :], f8[:, :], f8[:], b1[:], f8[:])", writes=("support_vel",))
def support_motion(corners, corner_vel, last_fz, supporting, support_vel):
    """The support's velocity (into ``support_vel`` (3,), [m/s]) and height [m] in G: the
    supporting corners' velocities and heights weighted by last cycle's vertical loads (by
    the corners alike while no load is known yet). Shared with the DCM law."""
    weights = np.zeros(N_CORNERS)
    total = 0.0
    for k in range(N_CORNERS):
        if supporting[k]:
            weights[k] = max(last_fz[k], 0.0)
            total += weights[k]
    if total <= 1e-9:  # no load known yet: the supporting corners alike
        total = 0.0
        for k in range(N_CORNERS):
            weights[k] = 1.0 if supporting[k] else 0.0
            total += weights[k]
    for i in range(3):
        support_vel[i] = 0.0
    height = 0.0
    for k in range(N_CORNERS):
        w = weights[k] / total
        for i in range(3):
            support_vel[i] += w * corner_vel[k, i]
        height += w * corners[k, 2]
    return height


@kernel("void(f8[:, :], f8[:], f8[:], f8[:, :], f8[:, :], f8[:], b1[:], f8[:], f8[:], f8[:], f8[:], f8[:])",
        writes=("f_p", "cop", "error_xy", "support_vel"))
def regulate(reference, com, com_vel, corners, corner_vel, last_fz, supporting, params, f_p, cop, error_xy,
             support_vel):
    """(1b) as a kernel; see :meth:`ComRegulator.ground_force` (``params``: :attr:`ComRegulator.params`,
    indexed by the ``P_*`` constants). ``support_vel`` (3,) holds last cycle's low-passed
    support velocity [m/s] (nan: none yet, then this cycle's is taken as it is), this cycle's on return."""
    mass, error_limit = params[P_MASS], params[P_ERROR_LIMIT]
    feedforward, alpha = params[P_FEEDFORWARD] != 0.0, params[P_ALPHA]
    min_fraction, max_fraction = params[P_MIN_FRACTION], params[P_MAX_FRACTION]
    last_f_p = f_p.copy()
    measured = np.zeros(3)
    depth = support_motion(corners, corner_vel, last_fz, supporting, measured) - com[2]
    beta = params[P_SUPPORT_ALPHA] if np.isfinite(support_vel[0]) else 1.0
    for i in range(3):
        support_vel[i] = measured[i] if beta >= 1.0 else support_vel[i] + beta * (measured[i] - support_vel[i])
    error = np.empty(3)
    for i in range(3):
        error[i] = reference[REF_POS, i] - com[i]
    error_xy[0], error_xy[1] = error[0], error[1]
    horizontal = math.hypot(error[0], error[1])
    if horizontal > error_limit:
        error[0] *= error_limit / horizontal
        error[1] *= error_limit / horizontal
    for i in range(3):
        acc = reference[REF_ACC, i] if feedforward else 0.0
        vel = reference[REF_VEL, i] if feedforward else 0.0
        f_p[i] = mass * (params[P_KP + i] * error[i] + params[P_KD + i] * (vel - (com_vel[i] - support_vel[i])) + acc)
    weight = mass * params[P_GRAVITY]
    f_p[2] = min(max(f_p[2] + weight, min_fraction * weight), max_fraction * weight)
    if last_f_p[2] > 0.0:  # the low-pass (alpha = 1: none)
        for i in range(3):
            f_p[i] = last_f_p[i] + alpha * (f_p[i] - last_f_p[i])
    # the force passes through the CoM: its CoP at depth z_P (from the CoM)
    cop[0], cop[1], cop[2] = depth * f_p[0] / f_p[2], depth * f_p[1] / f_p[2], depth


@kernel("void(f8[:, :], f8[:], f8[:], f8[:, :], f8[:, :], f8[:], b1[:], f8[:], f8[:], f8[:], f8[:], f8[:], f8[:], f8[:], "
        "f8[:])", writes=("f_p", "cop", "error_xy", "support_vel", "accel", "corrected"))
def regulate_corrected(reference, com, com_vel, corners, corner_vel, last_fz, supporting, params, f_p, cop, error_xy,
                       support_vel, estimate_params, accel, corrected):
    """:func:`regulate`, then the model-error estimate's :func:`correct_f_p` on its f_P:
    ``f_p`` is the regulator's (low-passed) f_P, ``corrected`` f_P + m a [N]; ``cop`` is
    that of ``corrected``. ``estimate_params`` and ``accel``: :class:`ModelErrorEstimate`'s."""
    regulate(reference, com, com_vel, corners, corner_vel, last_fz, supporting, params, f_p, cop, error_xy, support_vel)
    correct_f_p(reference[REF_POS], com, estimate_params, accel, f_p, corrected, cop)
