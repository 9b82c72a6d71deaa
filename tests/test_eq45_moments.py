"""Eqs. (3)-(5), every row, on a tilted support whose corners do not lie in one plane.

The support: the left sole lies on a board tilted 5 deg (and raised 4 cm at its centre),
the right sole flat on the floor, their centres 0.30 m apart; the CoM stands 0.76 m above
the floor and a little off the middle. Positions are from the CoM [m], forces the ground's
on the robot [N], corners in the controller's order (left foot, then right).

The rows, with (x_j, y_j, z_j) the corners and P the CoP:
  eq. (3)  sum x_j f_zj = x_P f_zP,  sum y_j f_zj = y_P f_zP,  sum f_zj = f_zP
  eq. (4)  sum y_j f_xj = y_P f_xP,  sum z_j f_xj = z_P f_xP,  sum f_xj = f_xP
  eq. (5)  sum x_j f_yj = x_P f_yP,  sum z_j f_yj = z_P f_yP,  sum f_yj = f_yP

Tolerances:
* eq. (3)'s moment rows are fitted by least squares with a small Tikhonov term, so against
  the desired CoP they hold to 1 mm of CoP (a moment error <= 1e-3 m x the force);
* eqs. (4) and (5) are met by the closed form f_xj = f_xP f_zj / f_zP, exactly (1e-9 N and
  1e-9 N m) against the CoP the vertical forces realise and z_P their load-weighted depth,
  and so to the same 1 mm against the desired CoP.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from compliant_walk.controller.forces.force_distribution import DistributionWeights, distribute_forces

HALF_LENGTH_M, HALF_WIDTH_M = 0.125, 0.075
FOOT_Y_M = 0.15
COM_WORLD_M = np.array([0.02, 0.01, 0.76])
FLOOR_N = 10.0
UNBOUNDED_N = 1e7
EXACT = 1e-9          # N, N m: the closed form's rows
COP_TOL_M = 1e-3      # m: eq. (3)'s least-squares fit


def rotation(roll_rad: float, pitch_rad: float) -> np.ndarray:
    cr, sr, cp, sp = math.cos(roll_rad), math.sin(roll_rad), math.cos(pitch_rad), math.sin(pitch_rad)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    return ry @ rx


def sole_corners(centre: np.ndarray, rot: np.ndarray) -> np.ndarray:
    local = [(dx * HALF_LENGTH_M, dy * HALF_WIDTH_M, 0.0) for dx, dy in ((1, 1), (1, -1), (-1, -1), (-1, 1))]
    return np.array([centre + rot @ np.array(p) for p in local])


def tilted_support(roll_deg: float, pitch_deg: float) -> np.ndarray:
    """(8, 3) corners from the CoM: left sole on a board tilted by (roll, pitch), right on the floor."""
    left = sole_corners(np.array([0.0, FOOT_Y_M, 0.04]), rotation(math.radians(roll_deg), math.radians(pitch_deg)))
    right = sole_corners(np.array([0.0, -FOOT_Y_M, 0.0]), np.eye(3))
    return np.vstack([left, right]) - COM_WORLD_M


SUPPORTS = {
    "board-rolled-5deg": tilted_support(5.0, 0.0),       # III-C: the board's axis along the walk
    "board-pitched-5deg": tilted_support(0.0, -5.0),     # III-B: the axis across it
    "board-rolled-and-pitched": tilted_support(3.0, 4.0),
}
DEMANDS = [(30.0, -20.0, 610.0), (-60.0, 45.0, 700.0), (120.0, 80.0, 500.0)]
COPS_XY = [(0.0, 0.0), (0.05, 0.08), (-0.06, -0.12)]


def moment_rows(corners: np.ndarray, forces: np.ndarray) -> dict[str, float]:
    """The left-hand sides of the nine rows."""
    x, y, z = corners.T
    fx, fy, fz = forces.T
    return {"3x": x @ fz, "3y": y @ fz, "3sum": fz.sum(), "4y": y @ fx, "4z": z @ fx, "4sum": fx.sum(),
            "5x": x @ fy, "5z": z @ fy, "5sum": fy.sum()}


def right_sides(cop: np.ndarray, f_p: np.ndarray) -> dict[str, float]:
    xp, yp, zp = cop
    return {"3x": xp * f_p[2], "3y": yp * f_p[2], "3sum": f_p[2], "4y": yp * f_p[0], "4z": zp * f_p[0], "4sum": f_p[0],
            "5x": xp * f_p[1], "5z": zp * f_p[1], "5sum": f_p[1]}


def solve(corners: np.ndarray, f_p, cop_xy):
    f_p = np.asarray(f_p, dtype=float)
    depth = float(corners[:, 2].mean())  # the desired CoP's depth handed in (eq. (3) does not use it)
    lower, upper = np.full(8, FLOOR_N), np.full(8, UNBOUNDED_N)
    paper = DistributionWeights(through_com=False, smoothing=0.0)  # (1c) as written: the total reproduced
    return f_p, distribute_forces(corners, f_p, np.array([cop_xy[0], cop_xy[1], depth]), lower, upper, paper)


def test_the_test_support_is_tilted_and_not_coplanar():
    for name, corners in SUPPORTS.items():
        centred = corners - corners.mean(axis=0)
        smallest_singular = np.linalg.svd(centred, compute_uv=False)[-1]
        assert smallest_singular > 0.01, f"{name}: the 8 corners lie (nearly) in one plane"
        heights = corners[:4, 2]
        assert heights.max() - heights.min() > 0.01, f"{name}: the board foot's corners are at one height"


@pytest.mark.parametrize("support", list(SUPPORTS))
@pytest.mark.parametrize("f_p", DEMANDS)
@pytest.mark.parametrize("cop_xy", COPS_XY)
def test_every_row_of_eqs_3_to_5_holds_on_a_tilted_non_coplanar_support(support, f_p, cop_xy):
    """Against the desired CoP (x_P, y_P) and z_P the load-weighted corner depth: the sum rows
    exactly (1e-6 N vertical, 1e-9 N horizontal), the moment rows of all three axes to 1 mm
    of CoP times the axis' force."""
    corners = SUPPORTS[support]
    f_p, sol = solve(corners, f_p, cop_xy)
    fz = sol.forces[:, 2]
    z_p = float(corners[:, 2] @ fz / fz.sum())
    lhs, rhs = moment_rows(corners, sol.forces), right_sides(np.array([cop_xy[0], cop_xy[1], z_p]), f_p)
    assert abs(lhs["3sum"] - rhs["3sum"]) <= 1e-6, "eq. (3) sum row (1e-6 N)"
    for row in ("4sum", "5sum"):
        assert abs(lhs[row] - rhs[row]) <= EXACT, f"eq. ({row[0]}) sum row: {lhs[row] - rhs[row]:.3g} N (1e-9 N)"
    for row, axis in (("3x", 2), ("3y", 2), ("4y", 0), ("4z", 0), ("5x", 1), ("5z", 1)):
        limit = COP_TOL_M * abs(f_p[axis]) + EXACT
        assert abs(lhs[row] - rhs[row]) <= limit, (
            f"eq. ({row[0]}) {row[1]} row: {lhs[row]:.6f} vs {rhs[row]:.6f} N m (limit {limit:.3g} N m)")


@pytest.mark.parametrize("support", list(SUPPORTS))
@pytest.mark.parametrize("f_p", DEMANDS)
@pytest.mark.parametrize("cop_xy", COPS_XY)
def test_the_closed_form_horizontal_forces_meet_eqs_4_and_5_exactly(support, f_p, cop_xy):
    """Against the CoP the vertical forces realise (eq. (3) then holds exactly by definition),
    all six rows of eqs. (4), (5) hold to 1e-9 N m / 1e-9 N: no least-squares slack."""
    corners = SUPPORTS[support]
    f_p, sol = solve(corners, f_p, cop_xy)
    fz = sol.forces[:, 2]
    realised = corners.T @ fz / f_p[2]        # (x_P, y_P, z_P) of the vertical forces
    lhs, rhs = moment_rows(corners, sol.forces), right_sides(realised, f_p)
    for row in ("4y", "4z", "4sum", "5x", "5z", "5sum"):
        assert abs(lhs[row] - rhs[row]) <= EXACT, f"eq. ({row[0]}) row {row}: off by {lhs[row] - rhs[row]:.3g} (1e-9)"


def test_a_tilted_support_loads_the_corners_unevenly_so_the_rows_are_not_trivial():
    """Guard for the two tests above: on the tilted support with a CoP off centre the corner
    loads differ by more than 50 N, and the z rows' depths by more than 1 cm, so a split of
    f_P into eight equal shares would break a moment row by more than 50 times its tolerance."""
    corners = SUPPORTS["board-rolled-5deg"]
    f_p, sol = solve(corners, DEMANDS[1], COPS_XY[1])
    fz = sol.forces[:, 2]
    assert fz.max() - fz.min() > 50.0
    equal = np.tile(f_p / 8.0, (8, 1))
    lhs, rhs = moment_rows(corners, equal), right_sides(np.array([*COPS_XY[1], corners[:, 2] @ fz / fz.sum()]), f_p)
    assert abs(lhs["4y"] - rhs["4y"]) > 50 * COP_TOL_M * abs(f_p[0])
