"""Our force-distribution solver against other QP solvers, on the problems of a real run.

The vertical problem of eq. (3) is recorded every control cycle of a walk. "ours" solves
every recorded problem in order the way the controller does (the closed form on last
cycle's active set when its KKT check passes, daqp otherwise: equality_qp.py); a subset is
then solved again one-shot by daqp, quadprog, proxsuite and OSQP where installed (the
optional ``bench`` extra). Reported per solver: median and max solve time [us] and the
largest corner-force difference [N] from the most exact solution (the one with the
smallest KKT residual on that problem). ``failures`` counts our solves that failed or hit
an iteration cap: it must be 0.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import daqp
import numpy as np

from compliant_walk.controller.forces import force_distribution as fd

DAQP_ITERATION_CAP = 1000


@dataclass(frozen=True)
class VerticalProblem:
    """min 1/2 f'Hf + c'f  s.t.  lower <= f <= upper, sum f = total  (8 corner forces [N])."""

    hessian: np.ndarray
    linear: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    total: float

    def kkt_residual(self, f: np.ndarray) -> float:
        """Largest violation of the constraints and of stationarity [N or N/m]: 0 at the optimum."""
        viol = max(float(np.max(self.lower - f, initial=0.0)), float(np.max(f - self.upper, initial=0.0)),
                   abs(float(f.sum() - self.total)))
        grad = self.hessian @ f + self.linear
        free = (f > self.lower + 1e-6) & (f < self.upper - 1e-6)
        # on the free set the gradient must be equal (one multiplier of the sum row)
        spread = float(np.ptp(grad[free])) if free.sum() > 1 else 0.0
        return max(viol, spread * 1e-3)


def recorder(problems: list[VerticalProblem]) -> Callable:
    """A drop-in for the controller's force distribution (``use_force_distribution``) that records each vertical QP (as the
    solver's buffers hold it after the call)."""
    def distribute(corners_from_com, f_p, cop_from_com, lower_z, upper_z, weights=fd.DEFAULT_WEIGHTS, solver=None):
        qp = solver if solver is not None else fd.VerticalSolver(workspace=False)
        solution = fd.distribute_forces(corners_from_com, f_p, cop_from_com, lower_z, upper_z, weights, qp)
        problems.append(VerticalProblem(qp.hessian.copy(), qp.linear.copy(), lower_z.copy(), upper_z.copy(),
                                        float(f_p[2])))
        return solution
    return distribute


def _controller_path(problems: list[VerticalProblem], picked: set[int]) -> tuple[list[float], dict[int, np.ndarray], int, int]:
    """The controller's way, over every recorded problem in order: the closed form from last
    cycle's active set (up to ACTIVE_SET_MOVES corners moved) when its KKT check passes, else
    daqp (then its active set is the next guess). Returns the times [us], the solutions of the
    ``picked`` problems, daqp's failures and how many problems the closed form solved."""
    qp = fd.VerticalSolver()  # the controller's solver: closed form, else daqp's kept workspace
    times, solutions, failures, closed = [], {}, 0, 0
    for k, p in enumerate(problems):
        t0 = time.perf_counter_ns()
        qp.hessian[:], qp.linear[:] = p.hessian, p.linear  # the controller's kernel fills these in place
        qp.bl[:8], qp.bu[:8], qp.bl[8], qp.bu[8] = p.lower, p.upper, p.total, p.total
        x, flag, iterations = qp.solve()
        closed += qp.closed_form
        failures += not (flag >= 1 and iterations < DAQP_ITERATION_CAP)
        times.append((time.perf_counter_ns() - t0) * 1e-3)
        if k in picked:
            solutions[k] = x
    return times, solutions, failures, closed


def _daqp(p: VerticalProblem) -> tuple[np.ndarray | None, bool]:
    x, _, flag, info = daqp.solve(p.hessian, p.linear, fd.SUM_ROW, np.append(p.upper, p.total),
                                  np.append(p.lower, p.total), fd.DAQP_SENSE, iter_limit=DAQP_ITERATION_CAP)
    return (np.asarray(x), flag >= 1 and info["iterations"] < DAQP_ITERATION_CAP)


def _quadprog() -> Callable | None:
    try:
        import quadprog
    except ImportError:
        return None
    finite = 1e6  # quadprog has no infinite bounds: upper bounds above this are dropped

    def solve(p: VerticalProblem):
        eye = np.eye(8)
        fixed = p.upper - p.lower < 1e-9          # corners held at a value (0 N when not supporting)
        free = ~fixed
        capped = free & (p.upper < finite)
        c = np.vstack([np.ones(8), eye[fixed], eye[free], -eye[capped]]).T
        b = np.concatenate([[p.total], p.lower[fixed], p.lower[free], -p.upper[capped]])
        x = quadprog.solve_qp(p.hessian, -p.linear, c, b, meq=1 + int(fixed.sum()))[0]
        return x, True
    return solve


def _proxsuite() -> Callable | None:
    try:
        import proxsuite
    except ImportError:
        return None

    def solve(p: VerticalProblem):
        upper = np.minimum(p.upper, 1e20)
        res = proxsuite.proxqp.dense.solve(H=p.hessian, g=p.linear, A=np.ones((1, 8)), b=np.array([p.total]),
                                           C=np.eye(8), l=p.lower, u=upper, eps_abs=1e-9)
        solved = res.info.status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
        return np.asarray(res.x), solved
    return solve


def _osqp() -> Callable | None:
    try:
        import osqp
        from scipy import sparse
    except ImportError:
        return None

    def solve(p: VerticalProblem):
        a = sparse.csc_matrix(np.vstack([np.ones((1, 8)), np.eye(8)]))
        lo = np.concatenate([[p.total], p.lower])
        hi = np.concatenate([[p.total], np.minimum(p.upper, 1e20)])
        prob = osqp.OSQP()
        prob.setup(sparse.csc_matrix(np.triu(p.hessian)), p.linear, a, lo, hi, verbose=False,
                   eps_abs=1e-8, eps_rel=1e-8, max_iter=20000)
        res = prob.solve(raise_error=False)  # a failed solve is counted, not raised
        return np.asarray(res.x), res.info.status_val == 1
    return solve


def compare_solvers(problems: list[VerticalProblem], max_problems: int = 2000) -> dict:
    """Solve up to ``max_problems`` recorded problems (evenly spaced) with every solver."""
    if not problems:
        return {"problems": 0}
    indices = np.linspace(0, len(problems) - 1, min(max_problems, len(problems))).astype(int)
    picked = [problems[i] for i in indices]
    solvers: dict[str, Callable | None] = {"daqp": _daqp, "quadprog": _quadprog(), "proxsuite": _proxsuite(),
                                           "osqp": _osqp()}
    solutions: dict[str, list] = {}
    out: dict = {"problems": len(picked), "problems_recorded": len(problems)}
    times, ours, failures, closed = _controller_path(problems, set(indices.tolist()))
    solutions["ours"] = [ours[i] for i in indices]
    out["ours"] = {"available": True, "median_us": float(np.median(times)), "max_us": float(np.max(times)),
                   "failed": failures, "over": "every recorded problem, in order",
                   "closed_form_fraction": closed / len(problems)}
    for name, solve in solvers.items():
        if solve is None:
            out[name] = {"available": False, "why": f"{name} is not installed (pip install 'compliant-walk[bench]')"}
            continue
        times, xs, ok = [], [], 0
        for p in picked:
            t0 = time.perf_counter_ns()
            x, good = solve(p)
            times.append((time.perf_counter_ns() - t0) * 1e-3)
            xs.append(x)
            ok += bool(good)
        solutions[name] = xs
        out[name] = {"available": True, "median_us": float(np.median(times)), "max_us": float(np.max(times)),
                     "failed": len(picked) - ok}
    errors = {name: 0.0 for name in solutions}
    for k, p in enumerate(picked):
        best = min(solutions, key=lambda n: p.kkt_residual(solutions[n][k]))
        for name in solutions:
            errors[name] = max(errors[name], float(np.max(np.abs(solutions[name][k] - solutions[best][k]))))
    for name, err in errors.items():
        out[name]["max_force_error_n"] = err
    out["failures"] = out["daqp"]["failed"] + out["ours"]["failed"]
    return out
