"""State owned by its block, and the enumerations shared by the controller and the analysis.

The CoM regulator carries its own low-pass state, last cycle's corner loads and CoM error
(tolerance 1e-12 N or m: the same arithmetic in the same order); feet, phase kinds and
support codes are IntEnums whose values are the log's integers.
"""

from __future__ import annotations

import numpy as np
import pytest

from compliant_walk.analysis.series import foot_supporting
from compliant_walk.controller.estimation.estimation import KinematicState
from compliant_walk.controller.interface.enums import NO_FOOT, Foot, PhaseKind, Support, kernel_foot
from compliant_walk.controller.params.config import GaitParams
from compliant_walk.controller.planning import gait_sequencer
from compliant_walk.controller.static_gait.com_regulator import ComRegulator
from compliant_walk.controller.static_gait.com_trajectory import new_com_reference

TOL = 1e-12


def _regulator(**extra) -> ComRegulator:
    return ComRegulator(mass_kg=60.0, gravity_m_s2=9.81, kp=(40.0, 40.0, 100.0), kd=(12.0, 12.0, 20.0), **extra)


def _update(reg, reference, com, com_vel, corners, corner_vel, supporting):
    """ComRegulator.update on an estimator state holding these arrays."""
    state = KinematicState(1)
    state.com[:], state.com_vel[:], state.corners[:], state.corner_vel[:] = com, com_vel, corners, corner_vel
    return reg.update(reference, state, supporting)


def _standing_inputs(com_x_m: float):
    reference = new_com_reference()  # at the origin, at rest
    corners = np.zeros((8, 3))
    corners[:, 2] = -0.76
    return reference, np.array([com_x_m, 0.0, 0.0]), np.zeros(3), corners, np.zeros((8, 3)), np.ones(8, bool)


def test_support_codes_are_the_logs_integers_and_defined_once():
    assert [int(s) for s in (Support.DOUBLE, Support.LEFT, Support.RIGHT)] == [0, 1, 2]
    assert Support.of(PhaseKind.DOUBLE, Foot.RIGHT) is Support.DOUBLE
    assert Support.of(PhaseKind.SINGLE, Foot.LEFT) is Support.LEFT
    assert Support.of(PhaseKind.SINGLE, Foot.RIGHT) is Support.RIGHT
    assert Foot.LEFT.other is Foot.RIGHT and Foot.RIGHT.other is Foot.LEFT
    assert kernel_foot(None) == NO_FOOT == -1 and kernel_foot(Foot.RIGHT) == 1
    log = {"support": np.array([0, 1, 2, 1], dtype=np.int8)}
    assert foot_supporting(log, Foot.LEFT).tolist() == [True, True, False, True]
    assert foot_supporting(log, Foot.RIGHT).tolist() == [True, False, True, False]


def test_the_gait_sequencer_names_are_the_enum_members():
    assert gait_sequencer.DOUBLE is PhaseKind.DOUBLE and gait_sequencer.SINGLE is PhaseKind.SINGLE
    assert gait_sequencer.LEFT is Foot.LEFT and gait_sequencer.RIGHT is Foot.RIGHT
    _, phases = gait_sequencer.make_plan(GaitParams(steps=2))
    assert all(isinstance(p.stance, Foot) and isinstance(p.other, Foot) for p in phases)
    assert [p.lifts_next for p in phases if p.kind == PhaseKind.DOUBLE] == [Foot.RIGHT, Foot.LEFT, None, None]
    assert all(p.foothold is None for p in phases if p.kind == PhaseKind.DOUBLE)


def test_the_regulator_low_passes_its_own_last_force():
    reg = _regulator(filter_s=0.018, period_s=0.002)
    inputs = _standing_inputs(0.01)
    first, _ = _update(reg, *inputs)  # no state yet: unfiltered
    raw = np.array([60.0 * 40.0 * -0.01, 0.0, 60.0 * 9.81])
    np.testing.assert_allclose(first, raw, rtol=0, atol=TOL)
    second, _ = _update(reg, *_standing_inputs(0.02))
    raw_2 = np.array([60.0 * 40.0 * -0.02, 0.0, 60.0 * 9.81])
    np.testing.assert_allclose(second, first + 0.1 * (raw_2 - first), rtol=0, atol=TOL)
    assert second is not first, "each cycle's f_P is a fresh array (the log keeps it)"
    np.testing.assert_allclose(first, raw, rtol=0, atol=TOL, err_msg="last cycle's f_P left untouched")


def test_the_regulator_weights_the_support_by_the_loads_it_was_given():
    reg = _regulator()
    reference, com, com_vel, corners, corner_vel, supporting = _standing_inputs(0.0)
    corner_vel[:4, 0] = 0.1  # the left foot's corners move forward at 0.1 m/s
    corners[4:, 2] = -0.70
    reg.loads_applied(np.array([100.0] * 4 + [0.0] * 4))  # all the load on the left foot
    f_p, cop = _update(reg, reference, com, com_vel, corners, corner_vel, supporting)
    np.testing.assert_allclose(f_p[0], 60.0 * 12.0 * 0.1, rtol=0, atol=TOL)  # Kd (0 - (0 - 0.1))
    np.testing.assert_allclose(cop[2], -0.76, rtol=0, atol=TOL)
    with pytest.raises(ValueError, match="shape"):
        reg.loads_applied(np.ones(4))


def test_readiness_is_the_regulators_last_horizontal_error():
    reg = _regulator()
    assert reg.converged(0.02), "before the first cycle nothing holds the gait back"
    _update(reg, *_standing_inputs(0.03))
    assert not reg.converged(0.02)
    np.testing.assert_allclose(reg.error_xy, [-0.03, 0.0], rtol=0, atol=TOL)
    _update(reg, *_standing_inputs(0.01))
    assert reg.converged(0.02)
