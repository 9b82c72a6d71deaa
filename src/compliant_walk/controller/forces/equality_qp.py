"""The eq. (3) QP solved in closed form on a guessed active set, checked by its KKT conditions.

    min 1/2 f'Hf + c'f   s.t.  sum f = f_zP,  lower <= f <= upper

The problem changes little from one cycle to the next, and so does the set of corners held
at a bound. Given that guess (last cycle's active set), the corners in it, and those with
``lower == upper`` (a foot that does not support: 0 N), are fixed at their bound; for the
others the KKT system H_ff f_f + c_f + H_fx f_x + lambda 1 = 0, 1'f_f = f_zP - 1'f_x is
solved by one Cholesky factorisation of H_ff. If the free corners lie within their bounds
and every fixed corner's multiplier has the right sign (mu = (Hf + c)_j + lambda >= 0 at a
lower bound, <= 0 at an upper one), the KKT conditions of the whole problem hold: this is
its optimum, the point daqp would return. Otherwise the check names the corner most wrongly
placed, which is moved into or out of the guess, and the closed form is tried again, up to
ACTIVE_SET_MOVES times (:func:`optimum_from_active_set`); what is still declined the caller
hands to daqp, whose active set is the next guess. On a walk about 99 % of cycles pass the
first check, and the moves solve the rest (on `level`, `rocker-across`, `talos-level`,
`g1-level` and `dynamic` daqp is never called).
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.linalg import cholesky_solve

FIXED_TOL_N = 1e-9      # a corner with upper - lower below this is held at its bound [N]
ACTIVE_TOL_N = 1e-6     # a solution this close to a bound is taken as on it [N]
MULTIPLIER_TOL = 1e-9   # accepted wrong-sign multiplier (round-off) [N]
ACTIVE_SET_MOVES = 16   # corners the controller's solve may move into or out of last cycle's active set


ACCEPTED, DECLINED = -1, -2  # kkt_on_active_set's verdicts besides a corner to move


@kernel("i8(f8[:, :], f8[:], f8[:], f8[:], i8[:], f8[:], f8)")
def corner_to_free(hessian, linear, lower, upper, active, x, remaining):
    """With every corner at a bound (``x``) and the sum short by ``remaining`` [N]: the corner to
    free, one at its lower bound with the smallest gradient (Hx + c)_j when the sum must rise, at
    its upper bound with the largest when it must fall; DECLINED when there is none."""
    n = x.shape[0]
    best, best_g = DECLINED, 0.0
    for j in range(n):
        if upper[j] - lower[j] < FIXED_TOL_N or active[j] == 0 or (active[j] < 0) != (remaining >= 0.0):
            continue
        g = linear[j]
        for k in range(n):
            g += hessian[j, k] * x[k]
        if not g == g:
            return DECLINED
        g = g if remaining >= 0.0 else -g  # the cost of moving the sum the way it must go
        if best == DECLINED or g < best_g:
            best, best_g = j, g
    return best


@kernel("i8(f8[:, :], f8[:], f8[:], f8[:], f8, i8[:], f8[:])", writes=("x",))
def kkt_on_active_set(hessian, linear, lower, upper, total, active, x):
    """Fill ``x`` with the optimum when the corners with ``active`` -1 (+1) sit at their lower
    (upper) bound and the others are free. Returns ACCEPTED if the KKT conditions hold;
    otherwise the corner whose place in the active set is most wrong: the free corner
    farthest outside its bounds (``x`` then holds its unclipped value), or, when every free
    corner is inside, the fixed corner whose multiplier has the wrong sign by most; with no
    corner free, the one to free (:func:`corner_to_free`); DECLINED when there is none or
    H_ff is not positive definite (or nan)."""
    n = x.shape[0]
    free = np.empty(n, dtype=np.int64)
    m = 0
    remaining = total
    for j in range(n):
        if upper[j] - lower[j] < FIXED_TOL_N or active[j] < 0:
            x[j] = lower[j]
        elif active[j] > 0:
            x[j] = upper[j]
        else:
            free[m] = j
            m += 1
            continue
        remaining -= x[j]
    if m == 0:  # every corner fixed: free the one that meets the sum at least cost (none: leave it to daqp)
        return corner_to_free(hessian, linear, lower, upper, active, x, remaining)
    # right-hand side -(c_f + H_fx f_x), and the Cholesky factor of H_ff (lower triangle)
    chol = np.zeros((m, m))
    rhs = np.empty(m)
    for a in range(m):
        ja = free[a]
        acc = -linear[ja]
        for j in range(n):
            if upper[j] - lower[j] < FIXED_TOL_N or active[j] != 0:
                acc -= hessian[ja, j] * x[j]
        rhs[a] = acc
        for b in range(a + 1):
            s = hessian[ja, free[b]]
            for k in range(b):
                s -= chol[a, k] * chol[b, k]
            if a == b:
                if not s > 0.0:
                    return DECLINED  # not positive definite (or nan): leave it to daqp
                chol[a, a] = np.sqrt(s)
            else:
                chol[a, b] = s / chol[b, b]
    y = cholesky_solve(chol, rhs)          # H_ff^-1 (-(c_f + H_fx f_x))
    z = cholesky_solve(chol, np.ones(m))   # H_ff^-1 1
    lam = (y.sum() - remaining) / z.sum()
    worst, worst_by = ACCEPTED, 0.0
    for a in range(m):
        j = free[a]
        x[j] = y[a] - lam * z[a]
        if not lower[j] <= x[j] <= upper[j]:
            by = max(lower[j] - x[j], x[j] - upper[j])
            if not by > 0.0:
                return DECLINED              # nan (in x or a bound)
            if by > worst_by:
                worst, worst_by = j, by      # primal infeasible
    if worst != ACCEPTED:
        return worst
    for j in range(n):
        if active[j] == 0 or upper[j] - lower[j] < FIXED_TOL_N:
            continue
        mu = lam
        for k in range(n):
            mu += hessian[j, k] * x[k]
        mu += linear[j]
        by = mu * active[j]
        if not by <= MULTIPLIER_TOL:   # wrong sign (or nan): the corner wants to leave its bound
            if not by == by:
                return DECLINED
            if by > worst_by:
                worst, worst_by = j, by
    return worst


@kernel("b1(f8[:, :], f8[:], f8[:], f8[:], f8, i8[:], f8[:], i8)", writes=("active", "x"))
def optimum_from_active_set(hessian, linear, lower, upper, total, active, x, moves):
    """The optimum into ``x`` from the guess ``active``, moving at most ``moves`` corners
    into or out of it one at a time (a primal-dual active-set step: the corner
    :func:`kkt_on_active_set` names is fixed at the bound it crossed, or freed); True once
    the KKT conditions hold. On False ``active`` holds the last guess tried (daqp takes over)."""
    for tried in range(moves + 1):
        j = kkt_on_active_set(hessian, linear, lower, upper, total, active, x)
        if j == ACCEPTED:
            return True
        if j == DECLINED or tried == moves:
            return False
        if active[j] != 0:
            active[j] = 0
        else:
            active[j] = -1 if x[j] < lower[j] else 1
    return False


@kernel("void(f8[:], f8[:], f8[:], i8[:])", writes=("active",))
def active_set_of(x, lower, upper, active):
    """The active set of a solution: -1 at the lower bound, +1 at the upper, 0 free."""
    for j in range(x.shape[0]):
        if x[j] <= lower[j] + ACTIVE_TOL_N:
            active[j] = -1
        elif x[j] >= upper[j] - ACTIVE_TOL_N:
            active[j] = 1
        else:
            active[j] = 0
