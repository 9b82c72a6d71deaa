"""The kernels of the force distribution (controller/forces/force_distribution.py), and the one call
that does a cycle's whole distribution when the closed form holds.

A :class:`~compliant_walk.controller.forces.force_distribution.VerticalSolver` keeps its problem's
arrays (Hessian, linear term, bounds, last cycle's forces, the solution, the bounds' sums and
the active set) in one record, :data:`VERTICAL_PROBLEM`, and the
:class:`~compliant_walk.controller.forces.force_distribution.DistributionWeights` theirs in
:data:`WEIGHTS`, so that :func:`distribute_in_closed_form` takes one argument for each: each
array argument of a compiled call costs about 0.1-0.15 us (docs/design.md, "Cost per cycle").
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.forces.equality_qp import ACTIVE_SET_MOVES, optimum_from_active_set
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import record_dtype

N_CORNERS = 8
_LENGTH_SCALE_M = 0.1  # moment rows are divided by this so all rows are in newtons
# the eq. (3) problem and what the solver keeps of it across cycles (kernels/records.py)
VERTICAL_PROBLEM = record_dtype(
    ("hessian", "f8", (N_CORNERS, N_CORNERS)),
    ("linear", "f8", N_CORNERS),
    ("bl", "f8", N_CORNERS + 1),       # lower bounds [N]: the corners', then the sum row's (an equality)
    ("bu", "f8", N_CORNERS + 1),       # upper bounds [N], alike
    ("previous", "f8", N_CORNERS),     # the last solution's vertical forces [N] (for the smoothing term)
    ("solution", "f8", N_CORNERS),     # the closed form's [N]
    ("bound_sums", "f8", 2),           # the sums of the corners' lower and upper bounds [N]
    ("active", "i8", N_CORNERS),       # the last solution's active set (equality_qp.py)
    ("has_previous", "i8"),            # 1 once a solution is in ``previous``
)
# the distribution's weights (DistributionWeights)
WEIGHTS = record_dtype(
    ("moment_weight", "f8"),
    ("regularisation", "f8"),
    ("smoothing", "f8"),               # the pull toward last cycle's forces (once there are any)
    ("through_com", "i8"),             # 1: the horizontal forces through the CoM (through_com_forces)
)
_RECORDS = {"problem": VERTICAL_PROBLEM, "weights": WEIGHTS}
# what distribute_in_closed_form did
SOLVED, NEEDS_QP, NO_FEASIBLE_TOTAL = 0, 1, 2


@kernel("UniTuple(f8, 2)(problem, weights, f8, f8[:, :], f8, f8[:], f8[:], f8[:])", writes=("problem",),
        records=_RECORDS)
def vertical_problem(problem, weights, smoothing, corners_from_com, fz_total, cop_from_com, lower, upper):
    """Fill the eq. (3) QP into ``problem`` (a kernel: its hessian, linear, bl and bu; ``weights``
    the moment weight and regularisation); returns the sums of the lower and upper bounds [N].

    The moment rows x_S, y_S are fitted by weighted least squares, lengths in units of
    ``_LENGTH_SCALE_M`` so the rows are of order 1, plus a small Tikhonov term and a
    smoothing term toward ``previous``, last cycle's forces (s = ``smoothing``, 0: none):
    H = 2 w X X' + 2 (reg + s + 1e-9) I, c = -2 w f_zP X p_xy / L - 2 s f_prev with X the
    (8, 2) rows divided by L. The three rows fix three of the eight forces' combinations;
    the Tikhonov term picks the rest (the smallest forces), and the smoothing term lets that
    choice move only gradually (docs/design.md, "Smoothing the corner forces").
    """
    p, w = problem[0], weights[0]
    hessian, linear, bl, bu, previous = p.hessian, p.linear, p.bl, p.bu, p.previous
    moment_weight, regularisation = w.moment_weight, w.regularisation
    scale = 1.0 / _LENGTH_SCALE_M
    tikhonov = 2.0 * (regularisation + 1e-9)
    px, py = cop_from_com[0] * scale, cop_from_com[1] * scale
    low = high = 0.0
    for j in range(N_CORNERS):
        xj, yj = corners_from_com[j, 0] * scale, corners_from_com[j, 1] * scale
        for k in range(N_CORNERS):
            hessian[j, k] = 2.0 * moment_weight * (xj * corners_from_com[k, 0] * scale + yj * corners_from_com[k, 1] * scale)
        hessian[j, j] += tikhonov + 2.0 * smoothing
        linear[j] = -2.0 * moment_weight * fz_total * (xj * px + yj * py) - 2.0 * smoothing * previous[j]
        bl[j], bu[j] = lower[j], upper[j]
        low += lower[j]
        high += upper[j]
    bl[N_CORNERS] = bu[N_CORNERS] = fz_total
    return low, high


@kernel("void(f8[:], f8[:, :], f8[:], f8[:, :])", writes=("f_p", "forces"))
def through_com_forces(fz, corners_from_com, f_p, forces):
    """Set the horizontal part of ``f_p`` to that of a force through the CoM at the CoP the
    vertical forces ``fz`` realise, f_hP = f_zP p_h / z_P with (p_h, z_P) the load-weighted
    corner position from the CoM, then fill ``forces`` as :func:`horizontal_forces` does
    (one kernel; ``f_p[2]`` must be the sum of ``fz``).

    Where the desired CoP is inside the support this is f_P itself (to the QP's
    regularisation, about 1e-4 of the CoP); where it lies outside, the vertical QP stops
    the CoP at the support's edge but eqs. (4), (5) would still apply the whole f_hP, and
    the ground force would then miss the CoM: its moment tips the robot (a forward push
    standing: 50 N m, the trunk pitched 30 deg and the robot fell over its toes). Through
    the CoM, the horizontal force is the largest the realised CoP can carry without
    turning the robot (docs/design.md, "Horizontal force through the CoM")."""
    px = py = pz = 0.0
    total = 0.0
    for j in range(N_CORNERS):
        px += fz[j] * corners_from_com[j, 0]
        py += fz[j] * corners_from_com[j, 1]
        pz += fz[j] * corners_from_com[j, 2]
        total += fz[j]
    if total > 1e-9 and pz < -1e-9 * total:  # else (no load, or the corners not below the CoM) f_hP is kept
        f_p[0] = f_p[2] * px / pz
        f_p[1] = f_p[2] * py / pz
    for j in range(N_CORNERS):
        forces[j, 0] = fz[j] * f_p[0] / f_p[2]
        forces[j, 1] = fz[j] * f_p[1] / f_p[2]
        forces[j, 2] = fz[j]


@kernel("void(f8[:], f8[:], f8[:, :])", writes=("forces",))
def horizontal_forces(fz, f_p, forces):
    """Eqs. (4), (5): f_xj = f_xP f_zj / f_zP, f_yj likewise (a kernel filling ``forces``).

    This meets all three rows of each exactly whenever the vertical solution meets eq. (3)
    and z_P is the load-weighted depth of the corners (then sum y_j f_xj = y_P f_xP and
    sum z_j f_xj = z_P f_xP), and it uses friction uniformly: every corner has
    |f_t| / f_z = |f_tP| / f_zP. No QP is needed for them.
    """
    for j in range(N_CORNERS):
        forces[j, 0] = fz[j] * f_p[0] / f_p[2]
        forces[j, 1] = fz[j] * f_p[1] / f_p[2]
        forces[j, 2] = fz[j]


@kernel("i8(problem, weights, f8[:, :], f8[:], f8[:], f8[:], f8[:], f8[:, :])",
        writes=("problem", "f_p", "forces"), records=_RECORDS)
def distribute_in_closed_form(problem, weights, corners_from_com, cop_from_com, lower, upper, f_p, forces):
    """A cycle's distribution in one call (a kernel): fill the eq. (3) problem into ``problem``
    (:func:`vertical_problem`; ``weights``: :data:`WEIGHTS`, the smoothing only once the problem
    has a previous solution), clip ``f_p[2]`` into the bounds' sums when it lies more than
    1e-9 N outside them (and fill the problem afresh), then solve it in closed form on the
    active set ``active`` (equality_qp.py). SOLVED: the solution and last cycle's forces in
    ``problem`` and ``forces`` are filled (:func:`through_com_forces` or
    :func:`horizontal_forces`, which may change ``f_p``). NEEDS_QP: the closed form
    declined; the problem is in ``problem`` for daqp. NO_FEASIBLE_TOTAL: ``f_p[2]`` is not
    finite or the bounds cross (their sums are in ``problem.bound_sums``). After SOLVED and
    NEEDS_QP ``has_previous`` is set (the caller stores daqp's solution in ``previous``)."""
    p = problem[0]
    hessian, linear, bl, bu, previous, x, active = p.hessian, p.linear, p.bl, p.bu, p.previous, p.solution, p.active
    smoothing = weights[0].smoothing if p.has_previous != 0 else 0.0
    fz_total = f_p[2]
    low, high = vertical_problem(problem, weights, smoothing, corners_from_com, fz_total, cop_from_com, lower, upper)
    p.bound_sums[0], p.bound_sums[1] = low, high
    if not (low - 1e-9 <= fz_total <= high + 1e-9):
        if not (np.isfinite(fz_total) and low <= high):
            return NO_FEASIBLE_TOTAL
        f_p[2] = fz_total = min(max(fz_total, low), high)
        vertical_problem(problem, weights, smoothing, corners_from_com, fz_total, cop_from_com, lower, upper)
    p.has_previous = 1
    if not optimum_from_active_set(hessian, linear, bl[:N_CORNERS], bu[:N_CORNERS], bl[N_CORNERS], active, x,
                                   ACTIVE_SET_MOVES):
        return NEEDS_QP
    for j in range(N_CORNERS):
        previous[j] = x[j]
    if weights[0].through_com != 0:
        through_com_forces(x, corners_from_com, f_p, forces)
    else:
        horizontal_forces(x, f_p, forces)
    return SOLVED
