"""(1c) Contact force distribution over the sole corners: paper eqs. (3), (4), (5).

For each axis the paper writes A f = b f_P with a 3 x alpha matrix A whose rows are two
coordinate rows (moments about the CoM) and a sum row. Here, per axis:

* z (eq. 3): the sum row is kept exact (an equality), the x and y rows are fitted by
  weighted least squares, and every corner force is bounded, ``lower <= f_z <= upper``
  (unilateral; ``upper = 0`` removes a corner that is not supporting, a finite upper
  bound ramps a lifting or landing foot). The solution is unique (a small Tikhonov
  term), so with the desired CoP outside the support polygon it is the force at the
  closest feasible CoP, never an inflated total (DESIGN.md section 4).
* x (eq. 4) and y (eq. 5): all three rows by weighted least squares, with each corner's
  tangential force bounded by ``mu f_z`` of the z solution, so a corner without vertical
  load carries no horizontal force either. Always feasible (zero is).

Positions are measured from the CoM [m]; forces are the ground's force on the robot [N].
Each axis is one small QP solved by daqp; a failed solve raises :class:`SolverError`.
"""

from __future__ import annotations

from dataclasses import dataclass

import daqp
import numpy as np

from compliant_walk.errors import SolverError

N_CORNERS = 8
_BIG_N = 1e7
_LENGTH_SCALE_M = 0.1  # moment rows are divided by this so all rows are in newtons
_SENSE_BOUNDS = np.zeros(N_CORNERS, dtype=np.int32)
_SENSE_WITH_EQ = np.concatenate([_SENSE_BOUNDS, np.array([5], dtype=np.int32)])
_SUM_ROW = np.ones((1, N_CORNERS))


@dataclass(frozen=True)
class ForceSolution:
    """Corner forces and how well they meet eqs. (3)-(5).

    Attributes:
        forces: (8, 3) ground-on-robot force at each corner [N].
        cop_from_com: (3,) CoP the vertical forces realise, from the CoM [m].
        total_error: (3,) sum of corner forces minus f_P [N].
        iterations: active-set iterations over the three solves.
    """

    forces: np.ndarray
    cop_from_com: np.ndarray
    total_error: np.ndarray
    iterations: int


@dataclass(frozen=True)
class DistributionWeights:
    """Weights of the distribution QPs."""

    moment_weight: float = 1.0
    sum_weight_xy: float = 100.0
    regularisation: float = 1e-4
    friction_coefficient: float = 0.6


def distribute_forces(corners_from_com: np.ndarray, f_p: np.ndarray, cop_from_com: np.ndarray,
                      lower_z: np.ndarray, upper_z: np.ndarray,
                      weights: DistributionWeights = DistributionWeights()) -> ForceSolution:
    """Distribute the desired ground applied force ``f_p`` at ``cop_from_com`` over 8 corners.

    Args:
        corners_from_com: (8, 3) corner positions minus the CoM [m].
        f_p: (3,) desired ground applied force [N]; f_p[2] must exceed sum(lower_z).
        cop_from_com: (3,) desired CoP from the CoM [m] (z is the ground depth z_P).
        lower_z, upper_z: (8,) bounds on each corner's vertical force [N].
    """
    r = np.asarray(corners_from_com, dtype=float)
    fz_total = float(f_p[2])
    if not (lower_z.sum() <= fz_total <= upper_z.sum()):
        raise SolverError(f"vertical force {fz_total:.1f} N is outside the corner bounds "
                          f"[{lower_z.sum():.1f}, {upper_z.sum():.1f}] N")
    w = weights
    # eq. (3): rows x_S, y_S (moments), 1 (sum, exact)
    moment_rows = r[:, :2].T / _LENGTH_SCALE_M
    moment_target = cop_from_com[:2] * fz_total / _LENGTH_SCALE_M
    fz, it_z = _solve(moment_rows, moment_target, w.moment_weight, w.regularisation,
                      lower_z, upper_z, equality_total=fz_total)
    tangential = w.friction_coefficient * fz
    # eq. (4): rows y_S, z_S, 1 for f_x;  eq. (5): rows x_S, z_S, 1 for f_y
    forces = np.empty((N_CORNERS, 3))
    forces[:, 2] = fz
    iterations = it_z
    for axis, (a, b) in ((0, (1, 2)), (1, (0, 2))):
        rows = np.vstack([r[:, a] / _LENGTH_SCALE_M * np.sqrt(w.moment_weight),
                          r[:, b] / _LENGTH_SCALE_M * np.sqrt(w.moment_weight),
                          np.full(N_CORNERS, np.sqrt(w.sum_weight_xy))])
        target = np.array([cop_from_com[a] / _LENGTH_SCALE_M * np.sqrt(w.moment_weight),
                           cop_from_com[b] / _LENGTH_SCALE_M * np.sqrt(w.moment_weight),
                           np.sqrt(w.sum_weight_xy)]) * f_p[axis]
        forces[:, axis], it = _solve(rows, target, 1.0, w.regularisation, -tangential, tangential)
        iterations += it
    total = forces.sum(axis=0)
    cop = np.zeros(3)
    cop[:2] = (r[:, :2] * fz[:, None]).sum(axis=0) / max(fz.sum(), 1e-9)
    cop[2] = cop_from_com[2]
    return ForceSolution(forces=forces, cop_from_com=cop, total_error=total - f_p, iterations=iterations)


def _solve(rows: np.ndarray, target: np.ndarray, weight: float, reg: float,
           lower: np.ndarray, upper: np.ndarray, equality_total: float | None = None) -> tuple[np.ndarray, int]:
    """min weight |rows f - target|^2 + reg' |f|^2, lower <= f <= upper [, sum f = total]."""
    scale = weight * float(np.einsum("ij,ij->", rows, rows)) / N_CORNERS + 1e-12
    hessian = 2.0 * (weight * rows.T @ rows + reg * scale * np.eye(N_CORNERS) + 1e-9 * np.eye(N_CORNERS))
    linear = -2.0 * weight * rows.T @ target
    lo = np.minimum(lower, upper)
    if equality_total is None:
        x, _, flag, info = daqp.solve(hessian, linear, _SUM_ROW[:0], upper, lo, _SENSE_BOUNDS)
    else:
        bu = np.append(upper, equality_total)
        bl = np.append(lo, equality_total)
        x, _, flag, info = daqp.solve(hessian, linear, _SUM_ROW, bu, bl, _SENSE_WITH_EQ)
    if flag < 1:
        raise SolverError(f"daqp failed with exit flag {flag} after {info.get('iterations')} iterations")
    return np.asarray(x), int(info.get("iterations", 0))


UNBOUNDED_N = _BIG_N
