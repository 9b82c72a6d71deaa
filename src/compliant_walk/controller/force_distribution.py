"""(1c) Contact force distribution over the sole corners: paper eqs. (3), (4), (5).

For each axis the paper writes A f = b f_P with a 3 x alpha matrix A whose rows are two
coordinate rows (moments about the CoM) and a sum row. Here, per axis:

* z (eq. 3): the sum row is kept exact (an equality), the x and y rows are fitted by
  weighted least squares, and every corner force is bounded, ``lower <= f_z <= upper``
  (unilateral; ``upper = 0`` removes a corner that is not supporting, a finite upper
  bound ramps a lifting or landing foot). The solution is unique (a small Tikhonov
  term), so with the desired CoP outside the support polygon it is the force at the
  closest feasible CoP, never an inflated total (DESIGN.md section 4).
* x (eq. 4) and y (eq. 5): in proportion to the vertical forces, which solves both exactly
  when the vertical solution meets eq. (3) (see the derivation in the code); a corner
  without vertical load carries no horizontal force either.

Positions are measured from the CoM [m]; forces are the ground's force on the robot [N].
The z problem is one small QP solved by daqp; a failed solve raises :class:`SolverError`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import daqp
import numpy as np

from compliant_walk.errors import SolverError

N_CORNERS = 8
_LENGTH_SCALE_M = 0.1  # moment rows are divided by this so all rows are in newtons
_SENSE_WITH_EQ = np.array([0] * N_CORNERS + [5], dtype=np.int32)
_SUM_ROW = np.ones((1, N_CORNERS))
_ONES = np.ones(N_CORNERS)


@dataclass(frozen=True)
class ForceSolution:
    """Corner forces and how well they meet eqs. (3)-(5).

    Attributes:
        forces: (8, 3) ground-on-robot force at each corner [N].
        corners_from_com: (8, 3) the corner positions used, from the CoM [m].
        desired_total: (3,) the f_P asked for; ``total_error`` is the sum of the corner
            forces minus it [N].
        iterations: active-set iterations of the vertical QP.
    """

    forces: np.ndarray
    corners_from_com: np.ndarray
    iterations: int
    desired_total: np.ndarray  # f_P [N]

    @property
    def cop_from_com(self) -> np.ndarray:
        """(3,) the CoP the vertical forces realise, from the CoM [m] (z: the corners' mean depth)."""
        fz = self.forces[:, 2]
        cop = (fz @ self.corners_from_com) / float(fz @ _ONES)
        return cop

    @property
    def total_error(self) -> np.ndarray:
        """(3,) sum of the corner forces minus f_P [N] (the exactness of the sum rows)."""
        return _ONES @ self.forces - self.desired_total


@dataclass(frozen=True)
class DistributionWeights:
    """Weights of the distribution QPs."""

    moment_weight: float = 1.0
    regularisation: float = 1e-4


_DEFAULT_WEIGHTS = DistributionWeights()


class VerticalSolver:
    """A daqp workspace kept across cycles: set up once, then only updated, and the last
    active set is where the next solve starts (the problems change little per cycle)."""

    def __init__(self) -> None:
        self.model = daqp.Model()
        self.ready = False

    def solve(self, hessian: np.ndarray, linear: np.ndarray, bu: np.ndarray, bl: np.ndarray):
        if not self.ready:
            self.model.setup(hessian, linear, _SUM_ROW, bu, bl, _SENSE_WITH_EQ)
            self.ready = True
        else:
            self.model.update(H=hessian, f=linear, bupper=bu, blower=bl)
        return self.model.solve()


def distribute_forces(corners_from_com: np.ndarray, f_p: np.ndarray, cop_from_com: np.ndarray,
                      lower_z: np.ndarray, upper_z: np.ndarray,
                      weights: DistributionWeights = _DEFAULT_WEIGHTS, solver: VerticalSolver | None = None) -> ForceSolution:
    """Distribute the desired ground applied force ``f_p`` at ``cop_from_com`` over 8 corners.

    Args:
        corners_from_com: (8, 3) corner positions minus the CoM [m].
        f_p: (3,) desired ground applied force [N]; f_p[2] must lie within the bounds' sums.
        cop_from_com: (3,) desired CoP from the CoM [m] (z is the ground depth z_P).
        lower_z, upper_z: (8,) bounds on each corner's vertical force [N].
        solver: a :class:`VerticalSolver` reused across calls (faster), or None for a one-shot solve.
    """
    fz_total = float(f_p[2])
    low, high = float(lower_z @ _ONES), float(upper_z @ _ONES)
    if not (low - 1e-9 <= fz_total <= high + 1e-9):
        raise SolverError(f"vertical force {fz_total:.1f} N is outside the corner bounds [{low:.1f}, {high:.1f}] N")
    hessian, linear = vertical_qp(corners_from_com, fz_total, cop_from_com, weights)
    fz, it_z = _daqp(hessian, linear, lower_z, upper_z, fz_total, solver)
    forces = np.empty((N_CORNERS, 3))
    forces[:, 2] = fz
    # eqs. (4), (5): f_xj = f_xP f_zj / f_zP. This meets all three rows of each exactly
    # whenever the vertical solution meets eq. (3) and z_P is the load-weighted depth of the
    # corners (then sum y_j f_xj = y_P f_xP and sum z_j f_xj = z_P f_xP), and it uses friction
    # uniformly: every corner has |f_t| / f_z = |f_tP| / f_zP. No QP is needed for them.
    forces[:, :2] = fz[:, None] * (f_p[:2] / fz_total)
    return ForceSolution(forces=forces, corners_from_com=corners_from_com, iterations=it_z, desired_total=f_p)




def vertical_qp(corners_from_com: np.ndarray, fz_total: float, cop_from_com: np.ndarray,
                weights: DistributionWeights = _DEFAULT_WEIGHTS) -> tuple[np.ndarray, np.ndarray]:
    """Hessian and linear term of the eq. (3) QP: min 1/2 f'Hf + c'f over the 8 vertical
    forces (with sum f = f_zP and the corner bounds as constraints).

    The moment rows x_S, y_S are fitted by weighted least squares, lengths in units of
    ``_LENGTH_SCALE_M`` so the rows are of order 1, plus a small Tikhonov term.
    """
    w = weights
    xy = corners_from_com[:, :2] * (1.0 / _LENGTH_SCALE_M)  # (8, 2): the x_S, y_S rows, transposed
    hessian = (2.0 * w.moment_weight) * (xy @ xy.T) + _regularisation(w.regularisation)
    linear = (-2.0 * w.moment_weight * fz_total / _LENGTH_SCALE_M) * (xy @ cop_from_com[:2])
    return hessian, linear


@functools.lru_cache(maxsize=8)
def _regularisation(reg: float) -> np.ndarray:
    """2 (reg + 1e-9) I, built once per weight (read-only)."""
    matrix = 2.0 * (reg + 1e-9) * np.eye(N_CORNERS)
    matrix.flags.writeable = False
    return matrix


def _daqp(hessian: np.ndarray, linear: np.ndarray, lower: np.ndarray, upper: np.ndarray,
          total: float, solver: VerticalSolver | None = None) -> tuple[np.ndarray, int]:
    """min 1/2 x'Hx + f'x, lower <= x <= upper, sum x = total, with daqp."""
    bu = np.empty(N_CORNERS + 1)   # (np.append is slower)
    bl = np.empty(N_CORNERS + 1)
    bu[:N_CORNERS] = upper
    bl[:N_CORNERS] = lower
    bu[N_CORNERS] = bl[N_CORNERS] = total
    if solver is None:
        x, _, flag, info = daqp.solve(hessian, linear, _SUM_ROW, bu, bl, _SENSE_WITH_EQ)
    else:
        x, _, flag, info = solver.solve(hessian, linear, bu, bl)
    if flag < 1:
        raise SolverError(f"daqp failed with exit flag {flag} after {info.get('iterations')} iterations")
    return x, int(info["iterations"])

