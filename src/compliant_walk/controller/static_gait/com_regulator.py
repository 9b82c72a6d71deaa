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

from compliant_walk.controller.estimation.estimation import KINEMATIC_STATE, KinematicState
from compliant_walk.controller.estimation.model_error import MODEL_ERROR, ModelErrorEstimate, correct_f_p
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import new_record, record_dtype
from compliant_walk.controller.static_gait.com_trajectory import COM_REFERENCE, check_com_reference

N_CORNERS = 8
# the regulator's record (kernels/records.py): its gains, then its state across cycles
COM_REGULATOR = record_dtype(
    ("kp", "f8", 3),            # Kp x, y, z [1/s^2]
    ("kd", "f8", 3),            # Kd x, y, z [1/s]
    ("mass", "f8"),             # total mass [kg]
    ("gravity", "f8"),          # gravity's magnitude [m/s^2]
    ("error_limit", "f8"),      # bound on the horizontal CoM error [m]
    ("feedforward", "i8"),      # 1: the desired acceleration and velocity are fed forward; 0: not
    ("min_fraction", "f8"),     # f_zP kept in [min_fraction, max_fraction] m g
    ("max_fraction", "f8"),
    ("alpha", "f8"),            # the low-pass's gain per cycle, dt / (filter_s + dt) (1: no filter)
    ("support_alpha", "f8"),    # the support velocity's low-pass gain per cycle, dt / (support_filter_s + dt)
    ("error_xy", "f8", 2),      # last cycle's horizontal CoM error, desired - estimated [m]
    ("support_vel", "f8", 3),   # the low-passed support velocity [m/s] (nan: none yet)
)
_RECORDS = {"regulator": COM_REGULATOR, "kinematics": KINEMATIC_STATE, "estimate": MODEL_ERROR,
            "reference": COM_REFERENCE}


class ComRegulator:
    """(1b) with its state: gains fixed at construction, and last cycle's f_P (the low-pass's
    state), corner loads (which weight the support's velocity and depth) and CoM error.

    The horizontal error is clipped to ``error_limit_m`` (docs/design.md, "Why the CoM error is saturated").
    """

    def __init__(self, *, mass_kg: float, gravity_m_s2: float, kp: tuple[float, float, float],
                 kd: tuple[float, float, float], error_limit_m: float = 0.05, feedforward: bool = True,
                 vertical_fraction: tuple[float, float] = (0.3, 2.5), filter_s: float = 0.0,
                 period_s: float = 0.002, support_filter_s: float = 0.0):
        """Gains: ``kp``, ``kd`` for x, y, z [1/s^2, 1/s]; ``feedforward``: whether the desired
        CoM acceleration and velocity enter f_P; f_zP is kept in ``vertical_fraction`` (min, max) of m g;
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
        self.min_vertical_fraction, self.max_vertical_fraction = (float(f) for f in vertical_fraction)
        self.filter_s, self.period_s = float(filter_s), float(period_s)
        self.support_filter_s = float(support_filter_s)
        self.record = new_record(COM_REGULATOR)  # the kernels' gains and state, :data:`COM_REGULATOR`
        r = self.record[0]
        r.kp, r.kd, r.mass, r.gravity, r.error_limit = self.kp, self.kd, self.mass_kg, self.gravity_m_s2, self.error_limit_m
        r.feedforward = 1 if self.feedforward else 0
        r.min_fraction, r.max_fraction = self.min_vertical_fraction, self.max_vertical_fraction
        r.alpha = self.period_s / (self.filter_s + self.period_s)
        r.support_alpha = self.period_s / (self.support_filter_s + self.period_s)
        r.support_vel = np.nan
        self.error_xy, self.support_vel = r.error_xy, r.support_vel  # views: last cycle's
        self.f_p = np.zeros(3)                  # last cycle's f_P [N] (f_zP = 0: none yet, no filtering)
        self.corner_loads = np.ones(N_CORNERS)  # last cycle's vertical corner forces [N] (none yet: alike)
        self._checked = False

    @property
    def weight_n(self) -> float:
        """m g [N]."""
        return self.mass_kg * self.gravity_m_s2

    def update(self, reference: np.ndarray, state: KinematicState, supporting: np.ndarray,
               estimate: ModelErrorEstimate | None = None) -> tuple[np.ndarray, np.ndarray]:
        """This cycle's f_P (3,) [N] and CoP (3,) [m, from the CoM], fresh arrays, from the
        regulator's state and the estimator's ``state`` (see :meth:`ground_force` for the
        arguments); with ``estimate``, f_P corrected by it. Call :meth:`loads_applied` once the
        corner forces are known."""
        cop = np.empty(3)
        if not self._checked:  # the controller passes the same buffers every cycle: their shapes once
            _check(reference, state.com, state.com_vel, state.corners, state.corner_vel, self.corner_loads, supporting,
                   self.f_p, cop)
            self._checked = True
        if estimate is None:  # f_P itself is returned: a fresh array, the next cycle's low-pass state
            self.f_p = f_p = self.f_p.copy()
            regulate.unchecked(self.record, reference, state.record, self.corner_loads, supporting, f_p, cop)
            return f_p, cop
        corrected = np.empty(3)  # one call for both blocks (numba's dispatch costs about 1 us per call here)
        regulate_corrected.unchecked(self.record, estimate.record, reference, state.record, self.corner_loads,
                                     supporting, self.f_p, cop, corrected)  # the low-pass's state, in place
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
            reference: from (1a), a ``com_trajectory.COM_REFERENCE`` record: desired CoM from the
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
        kinematics = new_record(KINEMATIC_STATE)
        k = kinematics[0]
        k.com, k.com_vel, k.corners, k.corner_vel = com, com_vel, corners, corner_vel
        regulator = self.record.copy()  # its state is this call's alone
        regulator[0].support_vel = np.nan
        regulate(regulator, reference, kinematics, last_fz, supporting, f_p, cop)
        if error_xy is not None:
            error_xy[:] = regulator[0].error_xy


_SHAPES = ((3,), (3,), (N_CORNERS, 3), (N_CORNERS, 3), (N_CORNERS,), (N_CORNERS,), (3,), (3,))


def _check(reference: np.ndarray, *arrays: np.ndarray) -> None:
    """The reference's record and the shapes the kernel reads by index (it checks no bounds; numba's
    dispatch checks the dtypes)."""
    check_com_reference(reference)
    shapes = tuple(a.shape for a in arrays)
    if shapes != _SHAPES:
        raise ValueError(f"ComRegulator.ground_force: shapes {shapes}, expected {_SHAPES}")


@kernel("f8(f8[:], b1[:], f8[:])", writes=("loads",))
def supporting_loads(last_fz, supporting, loads):
    """Into ``loads`` (8,): last cycle's vertical load [N] of each supporting corner (0 for the others;
    the supporting corners alike, 1 each, while no load is known yet); returns their sum."""
    total = 0.0
    for k in range(N_CORNERS):
        loads[k] = max(last_fz[k], 0.0) if supporting[k] else 0.0
        total += loads[k]
    if total <= 1e-9:  # no load known yet: the supporting corners alike
        total = 0.0
        for k in range(N_CORNERS):
            loads[k] = 1.0 if supporting[k] else 0.0
            total += loads[k]
    return total


@kernel("f8(f8[:, :], f8[:, :], f8[:], f8, f8[:])", writes=("support_vel",))
def weighted_motion(corners, corner_vel, weights, total, support_vel):
    """The corners' velocities and heights weighted by ``weights`` (8,) over their sum ``total``: the
    velocity into ``support_vel`` (3,) [m/s], the height [m] returned."""
    for i in range(3):
        support_vel[i] = 0.0
    height = 0.0
    for k in range(N_CORNERS):
        w = weights[k] / total
        for i in range(3):
            support_vel[i] += w * corner_vel[k, i]
        height += w * corners[k, 2]
    return height


@kernel("f8(f8[:, :], f8[:, :], f8[:], b1[:], f8[:])", writes=("support_vel",))
def support_motion(corners, corner_vel, last_fz, supporting, support_vel):
    """The support's velocity (into ``support_vel`` (3,), [m/s]) and height [m] in G: the
    supporting corners' velocities and heights weighted by last cycle's vertical loads (by
    the corners alike while no load is known yet). Shared with the DCM law (dcm/support_velocity.py)."""
    weights = np.zeros(N_CORNERS)
    total = supporting_loads(last_fz, supporting, weights)
    return weighted_motion(corners, corner_vel, weights, total, support_vel)


@kernel("void(regulator, reference, kinematics, f8[:], b1[:], f8[:], f8[:])", writes=("regulator", "f_p", "cop"),
        records=_RECORDS)
def regulate(regulator, reference, kinematics, last_fz, supporting, f_p, cop):
    """(1b) as a kernel; see :meth:`ComRegulator.ground_force` (``regulator``: :attr:`ComRegulator.record`,
    ``kinematics``: the estimator's record, whence the CoM, the corners and their velocities). Its
    ``support_vel`` (3,) holds last cycle's low-passed support velocity [m/s] (nan: none yet, then
    this cycle's is taken as it is), this cycle's on return; ``error_xy`` receives the error."""
    r, k, ref = regulator[0], kinematics[0], reference[0]
    com, com_vel, corners, corner_vel = k.com, k.com_vel, k.corners, k.corner_vel
    error_xy, support_vel, kp, kd = r.error_xy, r.support_vel, r.kp, r.kd
    mass, error_limit = r.mass, r.error_limit
    feedforward, alpha = r.feedforward != 0, r.alpha
    min_fraction, max_fraction = r.min_fraction, r.max_fraction
    last_f_p = f_p.copy()
    measured = np.zeros(3)
    depth = support_motion(corners, corner_vel, last_fz, supporting, measured) - com[2]
    beta = r.support_alpha if np.isfinite(support_vel[0]) else 1.0
    for i in range(3):
        support_vel[i] = measured[i] if beta >= 1.0 else support_vel[i] + beta * (measured[i] - support_vel[i])
    error = np.empty(3)
    for i in range(3):
        error[i] = ref.pos[i] - com[i]
    error_xy[0], error_xy[1] = error[0], error[1]
    horizontal = math.hypot(error[0], error[1])
    if horizontal > error_limit:
        error[0] *= error_limit / horizontal
        error[1] *= error_limit / horizontal
    for i in range(3):
        acc = ref.acc[i] if feedforward else 0.0
        vel = ref.vel[i] if feedforward else 0.0
        f_p[i] = mass * (kp[i] * error[i] + kd[i] * (vel - (com_vel[i] - support_vel[i])) + acc)
    weight = mass * r.gravity
    f_p[2] = min(max(f_p[2] + weight, min_fraction * weight), max_fraction * weight)
    if last_f_p[2] > 0.0:  # the low-pass (alpha = 1: none)
        for i in range(3):
            f_p[i] = last_f_p[i] + alpha * (f_p[i] - last_f_p[i])
    # the force passes through the CoM: its CoP at depth z_P (from the CoM)
    cop[0], cop[1], cop[2] = depth * f_p[0] / f_p[2], depth * f_p[1] / f_p[2], depth


@kernel("void(regulator, estimate, reference, kinematics, f8[:], b1[:], f8[:], f8[:], f8[:])",
        writes=("regulator", "estimate", "f_p", "cop", "corrected"), records=_RECORDS)
def regulate_corrected(regulator, estimate, reference, kinematics, last_fz, supporting, f_p, cop, corrected):
    """:func:`regulate`, then the model-error estimate's own kernel, :func:`correct_f_p`, on its f_P:
    ``f_p`` is the regulator's (low-passed) f_P, ``corrected`` f_P + m a [N]; ``cop`` is
    that of ``corrected``. ``estimate``: :attr:`ModelErrorEstimate.record`."""
    regulate(regulator, reference, kinematics, last_fz, supporting, f_p, cop)
    correct_f_p(estimate, reference[0].pos, kinematics[0].com, f_p, corrected, cop)
