"""(1c) Contact force distribution over the sole corners: paper eqs. (3), (4), (5).

For each axis the paper writes A f = b f_P with a 3 x alpha matrix A whose rows are two
coordinate rows (moments about the CoM) and a sum row. Here, per axis:

* z (eq. 3): the sum row is kept exact (an equality), the x and y rows are fitted by
  weighted least squares, and every corner force is bounded, ``lower <= f_z <= upper``
  (unilateral; ``upper = 0`` removes a corner that is not supporting, a finite upper
  bound ramps a lifting or landing foot). The solution is unique (a small Tikhonov
  term), so with the desired CoP outside the support polygon it is the force at the
  closest feasible CoP, never an inflated total (docs/design.md, "(1c) Force distribution").
* x (eq. 4) and y (eq. 5): in proportion to the vertical forces, which solves both exactly
  when the vertical solution meets eq. (3) (see the derivation in the code); a corner
  without vertical load carries no horizontal force either.

Positions are measured from the CoM [m]; forces are the ground's force on the robot [N].
The z problem is one small QP: solved in closed form when last cycle's active set still
meets its KKT conditions (equality_qp.py), otherwise by daqp. A total outside what the
bounds allow is clipped to the nearest one they do, and a failed daqp solve falls back
to a feasible split (:func:`feasible_split`); only a non-finite total raises
:class:`SolverError`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import daqp
import numpy as np

from compliant_walk.controller.forces import force_kernels as fk
from compliant_walk.controller.forces.equality_qp import ACTIVE_SET_MOVES, active_set_of, optimum_from_active_set
from compliant_walk.controller.kernels.records import new_record
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.params.contact_params import ForceParams
from compliant_walk.errors import SolverError

N_CORNERS = fk.N_CORNERS
DAQP_SENSE = np.array([0] * N_CORNERS + [5], dtype=np.int32)  # daqp row kinds: the corner bounds (0), the sum row an equality (5)
SUM_ROW = np.ones((1, N_CORNERS))  # the vertical QP's equality row: the corner forces sum to f_zP
_ONES = np.ones(N_CORNERS)


class ForceSolution(NamedTuple):
    """Corner forces and how well they meet eqs. (3)-(5).

    Attributes:
        forces: (8, 3) ground-on-robot force at each corner [N].
        corners_from_com: (8, 3) the corner positions used, from the CoM [m] (a copy).
        desired_total: (3,) the f_P asked for; ``total_error`` is the sum of the corner
            forces minus it [N].
        iterations: active-set iterations of daqp (0 when last cycle's active set still
            held: then it was solved in closed form, see equality_qp.py).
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


_FORCES = ForceParams()  # the defaults below are the config's (declared once, there)


@dataclass(frozen=True)
class DistributionWeights:
    """Weights of the distribution QPs; the defaults are ControllerConfig's (``cfg.forces``:
    ``moment_weight``, ``regularisation`` [1/m^2], ``through_com`` and ``smoothing`` [1/m^2])."""

    moment_weight: float = _FORCES.moment_weight
    regularisation: float = _FORCES.regularisation
    through_com: bool = _FORCES.through_com  # horizontal forces from the realised CoP: the total through the CoM
    smoothing: float = _FORCES.smoothing  # pull of the vertical forces toward last cycle's, regularisation's units
    record: np.recarray = field(init=False, repr=False, compare=False)  # the above, for the kernels (fk.WEIGHTS)

    def __post_init__(self) -> None:
        record = new_record(fk.WEIGHTS)
        r = record[0]
        r.moment_weight, r.regularisation, r.smoothing = self.moment_weight, self.regularisation, self.smoothing
        r.through_com = 1 if self.through_com else 0
        record.flags.writeable = False
        object.__setattr__(self, "record", record)

    @classmethod
    def from_config(cls, config: ControllerConfig) -> DistributionWeights:
        """The weights ``config`` sets (its ``forces``)."""
        return cls(moment_weight=config.forces.moment_weight, regularisation=config.forces.regularisation,
                   through_com=config.forces.through_com, smoothing=config.forces.smoothing)


DEFAULT_WEIGHTS = DistributionWeights()  # distribute_forces' when none are given
_SHAPES = ((N_CORNERS, 3), (3,), (3,), (N_CORNERS,), (N_CORNERS,))


class VerticalSolver:
    """A daqp workspace kept across cycles: set up once, then only updated, and the last
    active set is where the next solve starts (the problems change little per cycle).
    It owns the problem's buffers, refilled in place each cycle."""

    def __init__(self, workspace: bool = True) -> None:
        """``workspace=False``: no kept workspace, every :meth:`solve` is a one-shot call."""
        self.model = daqp.Model() if workspace else None
        self.ready = False
        # the problem's arrays: views of its record (force_kernels.VERTICAL_PROBLEM)
        self.record = new_record(fk.VERTICAL_PROBLEM)
        r = self.record[0]
        self.hessian, self.linear, self.previous, self.bound_sums = r.hessian, r.linear, r.previous, r.bound_sums
        self.bl, self.bu = r.bl, r.bu  # corner bounds, then the sum row (an equality)
        self.active = r.active  # the last solution's active set (equality_qp.py)
        self._lower, self._upper = self.bl[:N_CORNERS], self.bu[:N_CORNERS]  # views: the corner bounds
        self.closed_form = False  # whether the last solve was the closed form

    @property
    def has_previous(self) -> bool:
        """Whether a solution is in :attr:`previous` (the smoothing term pulls toward it)."""
        return bool(self.record[0].has_previous)

    def solve(self) -> tuple[np.ndarray, int, int]:
        """Solve the problem in the buffers: (x, exit flag, iterations). First in closed form
        from the last solution's active set, moving up to ACTIVE_SET_MOVES corners into or out
        of it, accepted when the KKT conditions hold (equality_qp.py; then the flag is 1 and no
        daqp iterations ran); else by daqp, whose active set is the next guess."""
        x = np.empty(N_CORNERS)
        self.closed_form = optimum_from_active_set.unchecked(self.hessian, self.linear, self._lower, self._upper,
                                                             self.bl[N_CORNERS], self.active, x,
                                                             ACTIVE_SET_MOVES)  # own buffers
        if self.closed_form:
            return x, 1, 0
        return self.solve_by_daqp()

    def solve_by_daqp(self) -> tuple[np.ndarray, int, int]:
        """daqp on the problem in the buffers: (x, exit flag, iterations); a solution's
        active set is the next closed form's guess."""
        x, flag, iterations = self._daqp()
        if flag >= 1:
            active_set_of(x, self._lower, self._upper, self.active)
        return x, flag, iterations

    def _daqp(self) -> tuple[np.ndarray, int, int]:
        if self.model is None:  # one-shot
            x, _, flag, info = daqp.solve(self.hessian, self.linear, SUM_ROW, self.bu, self.bl, DAQP_SENSE)
            return x, flag, info["iterations"]
        if self.ready:
            self.model.update(H=self.hessian, f=self.linear, bupper=self.bu, blower=self.bl)
        else:
            self.model.setup(self.hessian, self.linear, SUM_ROW, self.bu, self.bl, DAQP_SENSE)
            self.ready = True
        x, _, flag, info = self.model.solve()
        return x, flag, info["iterations"]


def distribute_forces(corners_from_com: np.ndarray, f_p: np.ndarray, cop_from_com: np.ndarray,
                      lower_z: np.ndarray, upper_z: np.ndarray,
                      weights: DistributionWeights = DEFAULT_WEIGHTS, solver: VerticalSolver | None = None) -> ForceSolution:
    """Distribute the desired ground applied force ``f_p`` at ``cop_from_com`` over 8 corners.

    Args:
        corners_from_com: (8, 3) corner positions minus the CoM [m].
        f_p: (3,) desired ground applied force [N]; an f_p[2] outside the bounds' sums is
            clipped into them (the solution's ``desired_total`` is then the clipped f_P).
        cop_from_com: (3,) desired CoP from the CoM [m] (z is the ground depth z_P).
        lower_z, upper_z: (8,) bounds on each corner's vertical force [N].
        solver: a :class:`VerticalSolver` reused across calls (faster), or None for a one-shot solve.
    """
    qp = VerticalSolver(workspace=False) if solver is None else solver
    desired = f_p.copy()  # f_P as solved for: clipped, or through the CoM (the caller's is not changed)
    forces = np.empty((N_CORNERS, 3))
    shapes = (corners_from_com.shape, f_p.shape, cop_from_com.shape, lower_z.shape, upper_z.shape)
    if shapes != _SHAPES:  # what the kernel reads by index (it checks no bounds); numba's call checks the dtypes
        raise ValueError(f"distribute_forces: shapes {shapes}, expected {_SHAPES}")
    # one call on a cycle where last cycle's active set still holds (most cycles; docs/design.md, "Cost per cycle");
    # its unchecked entry (kernels/jit.py): a checked call would type the two records in Python, about 6 us each
    status = fk.distribute_in_closed_form.unchecked(qp.record, weights.record, corners_from_com, cop_from_com, lower_z,
                                                    upper_z, desired, forces)
    qp.closed_form = status == fk.SOLVED
    if status == fk.NO_FEASIBLE_TOTAL:
        low, high = qp.bound_sums
        raise SolverError(f"vertical force {float(f_p[2]):.1f} N, corner bounds [{low:.1f}, {high:.1f}] N")
    if status == fk.SOLVED:  # else (the kernel set has_previous) daqp's solution goes to qp.previous below
        return ForceSolution(forces, corners_from_com.copy(), 0, desired)
    fz, flag, iterations = qp.solve_by_daqp()  # the closed form declined
    if flag < 1:  # a feasible point: the lower bounds plus the rest in proportion to each corner's room
        fz = feasible_split(float(desired[2]), qp.bl[:N_CORNERS], qp.bu[:N_CORNERS])
        qp.ready = False  # set the workspace up afresh next cycle
    qp.previous[:] = fz
    if weights.through_com:
        fk.through_com_forces(fz, corners_from_com, desired, forces)
    else:
        fk.horizontal_forces(fz, desired, forces)
    return ForceSolution(forces, corners_from_com.copy(), int(iterations), desired)


def vertical_qp(corners_from_com: np.ndarray, fz_total: float, cop_from_com: np.ndarray,
                weights: DistributionWeights = DEFAULT_WEIGHTS) -> tuple[np.ndarray, np.ndarray]:
    """Hessian and linear term of the eq. (3) QP: min 1/2 f'Hf + c'f over the 8 vertical
    forces (with sum f = f_zP and the corner bounds as constraints)."""
    qp = VerticalSolver(workspace=False)
    fk.vertical_problem(qp.record, weights.record, 0.0, corners_from_com, fz_total, cop_from_com, np.zeros(N_CORNERS),
                        np.zeros(N_CORNERS))
    return qp.hessian, qp.linear


def feasible_split(total: float, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Vertical corner forces that meet the bounds and sum to ``total`` [N] (which must lie
    within the bounds' sums): each corner's lower bound, plus the rest shared in proportion
    to its room ``upper - lower``. The fallback when the QP fails."""
    room = upper - lower
    spare = total - float(lower.sum())
    return lower + room * (spare / max(float(room.sum()), 1e-12))


