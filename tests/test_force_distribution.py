"""(1c) Contact force distribution, paper eqs. (3)-(5), through ``distribute_forces``.

Set-up: two flat 0.25 m x 0.15 m soles, their centres 0.30 m apart, the CoM 0.76 m above
the ground, corners in the controller's order (left foot, then right; each front-left,
front-right, back-right, back-left), positions measured from the CoM.

Tolerances (stated once, used below):
* total vertical force: exact equality in the QP, checked to 1e-6 N;
* total horizontal force (the closed form of eqs. (4), (5), exact given the vertical sum): 1e-9 N;
* realised CoP against the desired (or the closest feasible) CoP: 1 mm;
* bounds (vertical force bounds, friction): 1e-9 N of slack for the solver's round-off.
"""

from __future__ import annotations

import numpy as np
import pytest

from compliant_walk.controller.forces.force_distribution import DistributionWeights, distribute_forces

COM_HEIGHT_M = 0.76
HALF_LENGTH_M, HALF_WIDTH_M = 0.125, 0.075
FOOT_Y_M = 0.15
FLOOR_N = 10.0          # the controller's least force per supporting corner
UNBOUNDED_N = 1e7
FZ_TOL_N = 1e-6
FXY_TOL_N = 1e-9
COP_TOL_M = 1e-3
BOUND_TOL_N = 1e-9
PAPER = DistributionWeights(through_com=False, smoothing=0.0)  # (1c) as the paper writes it: f_P's total reproduced
MU = 0.6  # a friction coefficient to test against (the plant's sole friction is 1.0)


def two_feet_corners() -> np.ndarray:
    corners = []
    for y_centre in (FOOT_Y_M, -FOOT_Y_M):
        for dx, dy in ((1, 1), (1, -1), (-1, -1), (-1, 1)):
            corners.append((dx * HALF_LENGTH_M, y_centre + dy * HALF_WIDTH_M, -COM_HEIGHT_M))
    return np.array(corners)


CORNERS = two_feet_corners()
# the double-support polygon (x, y) is this rectangle, centred under the CoM
POLYGON_HALF = np.array([HALF_LENGTH_M, FOOT_Y_M + HALF_WIDTH_M])


def cop_point(xy) -> np.ndarray:
    return np.array([xy[0], xy[1], -COM_HEIGHT_M])


def realised_cop_xy(forces: np.ndarray) -> np.ndarray:
    """CoP of the vertical corner forces, from the CoM [m], computed here (not by the module)."""
    return (CORNERS[:, :2] * forces[:, 2:3]).sum(axis=0) / forces[:, 2].sum()


def bounds(lower_n: float = FLOOR_N, feet=(True, True)) -> tuple[np.ndarray, np.ndarray]:
    sup = np.repeat(np.array(feet), 4)
    return np.where(sup, lower_n, 0.0), np.where(sup, UNBOUNDED_N, 0.0)


def feasible_half_extent(fz_n: float, lower_n: float) -> np.ndarray:
    """With f_j >= l at all 8 corners the CoP can only reach the polygon shrunk toward its
    centre by 1 - 8 l / f_z (the floor's share of the load sits at the centre)."""
    return POLYGON_HALF * (1.0 - 8.0 * lower_n / fz_n)


@pytest.mark.parametrize("lower_n", [0.0, FLOOR_N])
@pytest.mark.parametrize("f_p", [(0.0, 0.0, 610.0), (20.0, -15.0, 610.0), (-60.0, 40.0, 800.0), (5.0, 5.0, 300.0)])
@pytest.mark.parametrize("cop_xy", [(0.0, 0.0), (0.05, -0.10), (-0.09, 0.16), "from_force"])
def test_cop_inside_reproduces_total_force_and_cop(f_p, cop_xy, lower_n):
    f_p = np.array(f_p)
    if cop_xy == "from_force":  # the CoP of a force through the CoM, as the controller computes it
        cop_xy = -COM_HEIGHT_M * f_p[:2] / f_p[2]
    assert np.all(np.abs(cop_xy) < feasible_half_extent(f_p[2], lower_n)), "case must be feasible"
    lower, upper = bounds(lower_n)
    sol = distribute_forces(CORNERS, f_p, cop_point(cop_xy), lower, upper, PAPER)
    total = sol.forces.sum(axis=0)
    assert abs(total[2] - f_p[2]) <= FZ_TOL_N, f"vertical total {total[2]} N != {f_p[2]} N (1e-6 N)"
    np.testing.assert_allclose(total[:2], f_p[:2], atol=FXY_TOL_N, err_msg="horizontal total (1e-9 N)")
    np.testing.assert_allclose(sol.total_error, total - f_p, atol=1e-9, err_msg="reported total error")
    np.testing.assert_allclose(realised_cop_xy(sol.forces), cop_xy, atol=COP_TOL_M, err_msg="realised CoP (1 mm)")
    np.testing.assert_allclose(sol.cop_from_com[:2], cop_xy, atol=COP_TOL_M, err_msg="reported CoP (1 mm)")


def random_case(rng: np.random.Generator):
    """A random f_P and CoP (half of them far outside the feet) and random corner bounds."""
    fz = rng.uniform(200.0, 1500.0)
    f_p = np.array([rng.uniform(-300.0, 300.0), rng.uniform(-300.0, 300.0), fz])
    cop_xy = rng.uniform(-1.0, 1.0, 2) if rng.random() < 0.5 else rng.uniform(-1.0, 1.0, 2) * POLYGON_HALF
    kind = rng.integers(3)
    if kind == 0:    # double support, both feet fully loaded
        lower, upper = bounds(rng.choice([0.0, FLOOR_N]))
    elif kind == 1:  # one foot ramping out (or in): finite upper bounds on it
        scale = rng.uniform(0.0, 1.0)
        foot = rng.integers(2)
        lower, upper = bounds(FLOOR_N)
        sl = slice(4 * foot, 4 * foot + 4)
        lower[sl] = FLOOR_N * scale
        upper[sl] = FLOOR_N * scale + scale * 600.0
    else:            # single support on a random foot
        feet = (True, False) if rng.integers(2) == 0 else (False, True)
        lower, upper = bounds(FLOOR_N, feet)
    return f_p, cop_xy, lower, upper


def test_vertical_forces_respect_their_bounds_for_random_demands_including_cops_far_outside():
    rng = np.random.default_rng(7)
    outside = 0
    for i in range(300):
        f_p, cop_xy, lower, upper = random_case(rng)
        outside += bool(np.any(np.abs(cop_xy) > POLYGON_HALF))
        sol = distribute_forces(CORNERS, f_p, cop_point(cop_xy), lower, upper, PAPER)
        fz = sol.forces[:, 2]
        assert np.all(fz - lower >= -BOUND_TOL_N), f"draw {i}: f_z below its lower bound: {fz - lower}"
        assert np.all(fz >= -BOUND_TOL_N), f"draw {i}: pulling corner force {fz.min()} N"
        assert np.all(fz - upper <= BOUND_TOL_N), f"draw {i}: f_z above its upper bound"
        assert abs(fz.sum() - f_p[2]) <= FZ_TOL_N, f"draw {i}: vertical total {fz.sum()} N != {f_p[2]} N"
    assert outside >= 100, "the draws must include many CoPs outside the support polygon"


def closest_point_in_rectangle(xy, half_extent) -> np.ndarray:
    return np.clip(xy, -half_extent, half_extent)


@pytest.mark.parametrize("lower_n", [0.0, FLOOR_N])
@pytest.mark.parametrize("cop_xy", [(0.5, 0.0), (0.0, 1.0), (0.3, 0.4), (-1.0, -1.0), (-0.2, 0.1), (0.04, -0.3)])
def test_cop_outside_gives_closest_feasible_cop_without_inflating_the_vertical_force(cop_xy, lower_n):
    f_p = np.array([20.0, -15.0, 610.0])
    cop_xy = np.array(cop_xy)
    assert np.any(np.abs(cop_xy) > POLYGON_HALF), "case must be outside the support polygon"
    lower, upper = bounds(lower_n)
    sol = distribute_forces(CORNERS, f_p, cop_point(cop_xy), lower, upper, PAPER)
    # lower_n = 0: the closest point of the polygon itself, on its edge; with the floor, the
    # closest point of the polygon the floor leaves reachable (also an edge point of it)
    expected = closest_point_in_rectangle(cop_xy, feasible_half_extent(f_p[2], lower_n))
    np.testing.assert_allclose(realised_cop_xy(sol.forces), expected, atol=COP_TOL_M,
                               err_msg="realised CoP must be the closest feasible point (1 mm)")
    if lower_n == 0.0:
        edge_distance = np.min(POLYGON_HALF - np.abs(realised_cop_xy(sol.forces)))
        assert abs(edge_distance) <= COP_TOL_M, "realised CoP must lie on the polygon edge (1 mm)"
    total_fz = sol.forces[:, 2].sum()
    assert abs(total_fz - f_p[2]) <= FZ_TOL_N, f"vertical total inflated to {total_fz} N (f_zP {f_p[2]} N, 1e-6 N)"


@pytest.mark.parametrize("stance", [0, 1])
def test_single_support_puts_no_force_on_the_lifted_foot(stance):
    feet = (stance == 0, stance == 1)
    lower, upper = bounds(FLOOR_N, feet)
    stance_centre = np.array([0.0, FOOT_Y_M if stance == 0 else -FOOT_Y_M])
    f_p = np.array([15.0, -25.0, 610.0])
    cop_xy = stance_centre + [0.03, -0.02]
    sol = distribute_forces(CORNERS, f_p, cop_point(cop_xy), lower, upper, PAPER)
    lifted = slice(4, 8) if stance == 0 else slice(0, 4)
    np.testing.assert_allclose(sol.forces[lifted], 0.0, atol=BOUND_TOL_N,
                               err_msg="lifted foot must carry no force, vertical or horizontal (1e-9 N)")
    assert abs(sol.forces[:, 2].sum() - f_p[2]) <= FZ_TOL_N, "stance foot carries all of f_zP (1e-6 N)"
    np.testing.assert_allclose(sol.forces[:, :2].sum(axis=0), f_p[:2], atol=FXY_TOL_N, err_msg="horizontal (1e-9 N)")
    np.testing.assert_allclose(realised_cop_xy(sol.forces), cop_xy, atol=COP_TOL_M, err_msg="CoP in the stance foot (1 mm)")


@pytest.mark.parametrize(
    "f_p",
    [
        # (level walking asks for |f_t| / f_z below 0.07; pushes and rough ground ask for more)
        pytest.param((30.0, -20.0, 610.0), id="gentle-demand"),                  # 0.5 m/s^2 on 62 kg
        pytest.param((60.0, -50.0, 610.0), id="moderate-demand-cop-near-edge"),  # 1.2 m/s^2, CoP 3 cm inside the heel edge
        pytest.param((-250.0, 0.0, 610.0), id="one-axis-near-capacity"),         # |f_t| 250 N < mu f_z 366 N
        pytest.param((200.0, 200.0, 600.0), id="diagonal-inside-capacity"),      # |f_t| 283 N < mu f_z 360 N
    ],
)
def test_horizontal_corner_forces_stay_inside_the_friction_cone(f_p):
    """A demand inside the friction cone (|f_tP| <= mu f_zP) is distributed so that every
    corner is inside it too, even where the CoP pushes most corners to their floor. (A demand
    outside the cone cannot be: a sum of forces inside a cone is inside it.)"""
    f_p = np.array(f_p)
    assert np.hypot(*f_p[:2]) <= MU * f_p[2], "case must lie inside the cone"
    lower, upper = bounds(FLOOR_N)
    cop_xy = -COM_HEIGHT_M * f_p[:2] / f_p[2]
    cop_xy = closest_point_in_rectangle(cop_xy, feasible_half_extent(f_p[2], FLOOR_N))
    sol = distribute_forces(CORNERS, f_p, cop_point(cop_xy), lower, upper, PAPER)
    tangential = np.hypot(sol.forces[:, 0], sol.forces[:, 1])
    limit = MU * sol.forces[:, 2]
    assert np.all(tangential <= limit + BOUND_TOL_N), (
        f"|f_t| <= mu f_z (mu = {MU}, 1e-9 N slack) violated: |f_t| = {np.round(tangential, 3)}, "
        f"mu f_z = {np.round(limit, 3)}")


def test_no_corner_uses_more_friction_than_the_demand_for_random_draws():
    """For random demands, CoPs and bounds: every loaded corner's |f_t| / f_z is at most the
    demand's |f_tP| / f_zP (1e-9 slack), so any friction cone holding the demand holds every
    corner; corners without vertical load carry no horizontal force (1e-9 N)."""
    rng = np.random.default_rng(11)
    for i in range(300):
        f_p, cop_xy, lower, upper = random_case(rng)
        sol = distribute_forces(CORNERS, f_p, cop_point(cop_xy), lower, upper, PAPER)
        fz = sol.forces[:, 2]
        tangential = np.hypot(sol.forces[:, 0], sol.forces[:, 1])
        demand = np.hypot(*f_p[:2]) / f_p[2]
        assert np.all(tangential <= demand * np.maximum(fz, 0.0) + BOUND_TOL_N), (
            f"draw {i}: corner friction use {np.round(tangential / np.maximum(fz, 1e-12), 3)} exceeds the demand's {demand:.3f}")


def test_closed_form_on_a_guessed_active_set_is_daqps_optimum_or_declines():
    """The controller solves eq. (3) in closed form on last cycle's active set when its KKT
    check passes (equality_qp.py). On 3000 random problems (CoPs inside and far outside,
    single and double support, ramped upper bounds) with the right guess, a random guess or
    none, every accepted solution equals daqp's to 1e-6 N, and the right guess is accepted."""
    import daqp

    from compliant_walk.controller.forces.equality_qp import active_set_of, optimum_from_active_set
    from compliant_walk.controller.forces.force_distribution import DAQP_SENSE, SUM_ROW, vertical_qp

    rng = np.random.default_rng(7)
    accepted = right_guesses = right_accepted = 0
    for _ in range(3000):
        cop = cop_point(rng.uniform(-0.3, 0.3, 2))
        total = rng.uniform(200.0, 900.0)
        lower, upper = bounds(FLOOR_N, feet=[(True, True), (True, False), (False, True)][rng.integers(3)])
        if rng.random() < 0.3:  # a landing foot's ramped upper bound
            upper[4:] = np.minimum(upper[4:], rng.uniform(20.0, 150.0))
        if not lower.sum() <= total <= upper.sum():
            continue
        hessian, linear = vertical_qp(CORNERS, total, cop)
        best, _, flag, _ = daqp.solve(hessian, linear, SUM_ROW, np.append(upper, total), np.append(lower, total),
                                      DAQP_SENSE)
        assert flag >= 1
        guess = np.zeros(8, dtype=np.int64)
        kind = rng.integers(3)
        if kind == 0:
            active_set_of(best, lower, upper, guess)
        elif kind == 1:
            guess = rng.integers(-1, 2, 8).astype(np.int64)
        x = np.empty(8)
        if optimum_from_active_set(hessian, linear, lower, upper, total, guess, x, 0):  # no moves: the guess alone
            accepted += 1
            np.testing.assert_allclose(x, best, rtol=0, atol=1e-6, err_msg="accepted closed form differs from daqp")
        if kind == 0:
            right_guesses += 1
            right_accepted += bool(optimum_from_active_set(hessian, linear, lower, upper, total, guess, np.empty(8), 0))
    assert accepted > 500
    assert right_accepted >= 0.99 * right_guesses, f"the right active set was declined {right_guesses - right_accepted} times"


def test_active_set_moves_reach_daqps_optimum_from_a_wrong_guess():
    """When last cycle's active set no longer holds, the controller moves corners into or
    out of it one at a time (equality_qp.optimum_from_active_set) before it hands the problem
    to daqp. On 2000 random problems from a neighbouring problem's active set (the CoP moved
    by up to 5 cm, the total by up to 20 %) every accepted solution equals daqp's to 1e-6 N, at
    least 99 % are accepted within ACTIVE_SET_MOVES moves (the plain guess is accepted far less
    often), and a guess it gives up on is still a valid active set (entries -1, 0, +1)."""
    import daqp

    from compliant_walk.controller.forces.equality_qp import (
        ACTIVE_SET_MOVES,
        active_set_of,
        optimum_from_active_set,
    )
    from compliant_walk.controller.forces.force_distribution import DAQP_SENSE, SUM_ROW, vertical_qp

    def optimum(cop, total, lower, upper):
        hessian, linear = vertical_qp(CORNERS, total, cop)
        best, _, flag, _ = daqp.solve(hessian, linear, SUM_ROW, np.append(upper, total), np.append(lower, total),
                                      DAQP_SENSE)
        assert flag >= 1
        return hessian, linear, best

    rng = np.random.default_rng(11)
    tried = moved = plain = 0
    while tried < 2000:
        xy, total = rng.uniform(-0.3, 0.3, 2), rng.uniform(200.0, 900.0)
        lower, upper = bounds(FLOOR_N, feet=[(True, True), (True, False), (False, True)][rng.integers(3)])
        if rng.random() < 0.3:  # a landing foot's ramped upper bound
            upper[4:] = np.minimum(upper[4:], rng.uniform(20.0, 150.0))
        xy_next, total_next = xy + rng.uniform(-0.05, 0.05, 2), total * rng.uniform(0.8, 1.2)
        if not (lower.sum() <= total <= upper.sum() and lower.sum() <= total_next <= upper.sum()):
            continue
        tried += 1
        _, _, before = optimum(cop_point(xy), total, lower, upper)
        hessian, linear, best = optimum(cop_point(xy_next), total_next, lower, upper)
        guess = np.zeros(8, dtype=np.int64)
        active_set_of(before, lower, upper, guess)
        plain += bool(optimum_from_active_set(hessian, linear, lower, upper, total_next, guess, np.empty(8), 0))
        x, start = np.empty(8), guess.copy()
        if optimum_from_active_set(hessian, linear, lower, upper, total_next, guess, x, ACTIVE_SET_MOVES):
            moved += 1
            np.testing.assert_allclose(x, best, rtol=0, atol=1e-6, err_msg="accepted solution differs from daqp")
        assert np.count_nonzero(guess != start) <= ACTIVE_SET_MOVES
    assert moved >= 0.99 * tried, f"{tried - moved} of {tried} declined after {ACTIVE_SET_MOVES} moves"
    assert plain < 0.8 * tried, f"the plain guess was accepted {plain} of {tried} times: nothing to test"


def test_active_set_moves_stop_at_their_count_and_decline_nan():
    """From an empty guess (every corner free) with the CoP far over one foot, the optimum needs
    several corners at their floor: one move is not enough, and it leaves exactly one entry of
    the guess changed (the last guess tried); enough moves reach daqp's optimum, also from every
    corner on its floor (no corner free: the cheapest is freed). A nan bound or total is
    declined, never accepted."""
    import daqp

    from compliant_walk.controller.forces.equality_qp import optimum_from_active_set
    from compliant_walk.controller.forces.force_distribution import DAQP_SENSE, SUM_ROW, vertical_qp

    lower, upper = bounds(FLOOR_N)
    total = 600.0
    hessian, linear = vertical_qp(CORNERS, total, cop_point((0.0, 0.2)))
    best, _, flag, _ = daqp.solve(hessian, linear, SUM_ROW, np.append(upper, total), np.append(lower, total), DAQP_SENSE)
    assert flag >= 1 and np.count_nonzero(best <= lower + 1e-6) >= 2
    guess, x = np.zeros(8, dtype=np.int64), np.empty(8)
    assert not optimum_from_active_set(hessian, linear, lower, upper, total, guess, x, 1)
    assert np.count_nonzero(guess) == 1
    guess[:] = 0
    assert optimum_from_active_set(hessian, linear, lower, upper, total, guess, x, 16)
    np.testing.assert_allclose(x, best, rtol=0, atol=1e-6)
    guess[:] = -1  # every corner on its floor (80 N of the 600): one must be freed before any closed form
    assert optimum_from_active_set(hessian, linear, lower, upper, total, guess, x, 16)
    np.testing.assert_allclose(x, best, rtol=0, atol=1e-6)
    for bad_upper, bad_total in ((np.where(np.arange(8) == 0, np.nan, upper), total), (upper, np.nan)):
        assert not optimum_from_active_set(hessian, linear, lower, bad_upper, bad_total, np.zeros(8, dtype=np.int64),
                                           x, 8)


def test_smoothing_spreads_a_switch_of_the_allocation_over_cycles_and_settles_on_the_unsmoothed_optimum():
    """The sum and moment rows fix three combinations of the eight vertical forces; the rest
    (the null space of those rows) is the QP's choice, and it switches when a corner leaves
    its bound. A kept solver with ``smoothing`` pulls the forces toward last cycle's, so that
    choice moves gradually: the desired CoP moves from over the right foot (the left corners
    on their 10 N floor) toward the middle, and the first cycle moves the null-space part less
    than a quarter as far as the unsmoothed optimum does, while the CoP lands within 1 mm and
    the sum within 1e-6 N. Repeating the demand settles on the unsmoothed optimum (1e-3 N in
    200 cycles). A one-shot solve (no solver kept) knows no last cycle: the unsmoothed optimum."""
    from compliant_walk.controller.forces.force_distribution import VerticalSolver
    lower, upper = bounds()
    f_p = np.array([0.0, 0.0, 610.0])
    smooth, plain = DistributionWeights(through_com=False, smoothing=1e-3), PAPER
    before, after = cop_point((0.0, -0.16)), cop_point((0.0, -0.12))
    rows = np.vstack([np.ones(8), CORNERS[:, 0], CORNERS[:, 1]])
    null = np.eye(8) - np.linalg.pinv(rows) @ rows
    solver = VerticalSolver()
    start = distribute_forces(CORNERS, f_p, before, lower, upper, smooth, solver).forces[:, 2]
    np.testing.assert_allclose(start, distribute_forces(CORNERS, f_p, before, lower, upper, plain).forces[:, 2], atol=1e-6)
    target = distribute_forces(CORNERS, f_p, after, lower, upper, plain).forces
    first = distribute_forces(CORNERS, f_p, after, lower, upper, smooth, solver).forces
    assert np.linalg.norm(null @ (first[:, 2] - start)) < 0.25 * np.linalg.norm(null @ (target[:, 2] - start))
    assert np.linalg.norm(realised_cop_xy(first) - after[:2]) < COP_TOL_M
    assert abs(first[:, 2].sum() - f_p[2]) < FZ_TOL_N
    for _ in range(200):
        last = distribute_forces(CORNERS, f_p, after, lower, upper, smooth, solver).forces
    np.testing.assert_allclose(last, target, atol=1e-3)
    one_shot = distribute_forces(CORNERS, f_p, after, lower, upper, smooth).forces
    np.testing.assert_allclose(one_shot, target, atol=1e-9)


def test_the_default_weights_are_the_controller_configs():
    """One default: DistributionWeights() is what the default ControllerConfig sets (through the CoM, smoothed)."""
    from compliant_walk.controller.params.config import ControllerConfig
    assert DistributionWeights() == DistributionWeights.from_config(ControllerConfig())
    assert DistributionWeights().through_com and DistributionWeights().smoothing == 1e-3
