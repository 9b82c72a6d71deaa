"""The corner floor gives way while the desired CoP lies outside the support, and the CoM
goals move by the CoM offset the horizontal integral measures (controller/static_gait/floor_relief.py,
controller/estimation/model_error.py; docs/design.md, "Push limits" and "Weight and CoP-offset estimate").

Checked: the floor factor stays 1 while the desired CoP is where the corner forces put it,
drops to its least value when the CoP asked for is 3 cm or more away, and moves by at most
its rate per cycle; the goal shift is z a_h / g, clipped; in closed loop a standing forward
push of 0.75 of its capture-point bound and a double-support forward push of 0.74 are
survived with the floor (and the trunk's PD with it) giving way, and fall without.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.controller.estimation.model_error import offset_shift
from compliant_walk.controller.static_gait.floor_relief import floor_scale, trunk_gains
from compliant_walk.controller.torques.joint_torques import torque_gains
from compliant_walk.experiments.push_limit import PushDirection, PushPhase, base_scenario, push_time_s, survives
from compliant_walk.sim.closed_loop import simulate

LEAST, START_M, SPAN_M = 0.2, 0.01, 0.02


def corners() -> np.ndarray:
    out = []
    for y_centre in (0.15, -0.15):
        for dx, dy in ((1, 1), (1, -1), (-1, -1), (-1, 1)):
            out.append((0.125 * dx, y_centre + 0.075 * dy, -0.76))
    return np.array(out)


def test_the_floor_holds_while_the_cop_is_where_the_forces_put_it():
    fz = np.full(8, 75.0)  # realised CoP under the CoM
    assert floor_scale(fz, corners(), np.array([0.005, 0.0, -0.76]), 1.0, START_M, SPAN_M, LEAST, 0.1) == 1.0
    # from a lowered factor it comes back by the rate per cycle only
    assert floor_scale(fz, corners(), np.zeros(3), 0.5, START_M, SPAN_M, LEAST, 0.1) == pytest.approx(0.6)


def test_the_floor_gives_way_as_the_desired_cop_leaves_the_support():
    fz = np.array([150.0, 150.0, 10, 10, 150, 150, 10, 10])  # loads at the toes
    realised_x = float(fz @ corners()[:, 0] / fz.sum())  # 0.109 m ahead of the CoM
    cop = np.array([realised_x + START_M + 0.5 * SPAN_M, 0.0, -0.76])
    assert floor_scale(fz, corners(), cop, 1.0, START_M, SPAN_M, LEAST, 1.0) == pytest.approx(1 - 0.5 * (1 - LEAST))
    far = np.array([0.3, 0.0, -0.76])
    assert floor_scale(fz, corners(), far, 1.0, START_M, SPAN_M, LEAST, 1.0) == pytest.approx(LEAST)
    assert floor_scale(fz, corners(), far, 1.0, START_M, SPAN_M, LEAST, 0.1) == pytest.approx(0.9)  # rate-limited
    assert floor_scale(np.zeros(8), corners(), far, 0.5, START_M, SPAN_M, LEAST, 1.0) == 1.0  # no load known: holds


def test_the_trunk_gains_follow_the_floor_factor():
    configured = torque_gains(300.0, 30.0, 50.0, 5.0)
    buffer = configured.copy()
    assert trunk_gains(configured, buffer, 1.0, LEAST, 0.0) is configured
    half = trunk_gains(configured, buffer, 0.5 * (1 + LEAST), LEAST, 0.0)
    assert (half[0].base_kp, half[0].base_kd, half[0].yaw_kp) == pytest.approx((150.0, 15.0, 50.0))
    least = trunk_gains(configured, buffer, LEAST, LEAST, 0.1)
    assert (least[0].base_kp, least[0].base_kd) == pytest.approx((30.0, 3.0))


def test_the_goal_shift_is_the_offset_the_integral_measures_and_is_bounded():
    z_per_g = 0.76 / 9.81
    np.testing.assert_allclose(offset_shift(np.array([0.0, 0.3, 0.1]), z_per_g, 0.04), [0.0, 0.3 * z_per_g])
    np.testing.assert_allclose(np.hypot(*offset_shift(np.array([2.0, -2.0, 0.0]), z_per_g, 0.04)), 0.04)


def _with_floor(phase: PushPhase, relief: bool):
    base = base_scenario("level", phase)
    least = base.controller.floor_relief.least if relief else 1.0
    return dataclasses.replace(base, controller=base.controller.with_flat(floor_relief_least=least))


@pytest.mark.parametrize("phase, impulse_ns", [(PushPhase.STANDING, 21.0), (PushPhase.DOUBLE, 20.0)],
                         ids=["standing-0.75", "double-0.74"])
def test_a_forward_push_is_survived_only_with_the_floor_giving_way(phase, impulse_ns):
    """Bounds 28.0 and 27.1 N s; with the 10 N floor kept these fall (its limits: 0.69 and 0.62 of the bound)."""
    at_s = 1.0 if phase is PushPhase.STANDING else push_time_s(simulate(_with_floor(phase, True)).log, phase)
    assert survives(_with_floor(phase, True), at_s, PushDirection.FORWARD, impulse_ns, 0.1)
    assert not survives(_with_floor(phase, False), at_s, PushDirection.FORWARD, impulse_ns, 0.1)
