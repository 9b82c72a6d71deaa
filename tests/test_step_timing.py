"""Step-timing adaptation and crossing steps of the dynamic gait's recovery (controller/dcm/step_timing.py,
step_recovery.py), the early landing of a swing (swing/retarget.py) and the sequencer's advance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from compliant_walk.controller.dcm.dcm_plan import new_dcm_reference
from compliant_walk.controller.dcm.dcm_regulator import DCM_LAW
from compliant_walk.controller.dcm.step_recovery import capture_foothold, foothold_box, inward_share, sole_size
from compliant_walk.controller.dcm.step_timing import EULER_STEP_S, touchdown_timing
from compliant_walk.controller.interface.enums import LEFT, RIGHT
from compliant_walk.controller.interface.gait import Hold, HoldReason
from compliant_walk.controller.kernels.records import new_record
from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.planning.gait_sequencer import GaitSequencer
from compliant_walk.controller.swing import retarget as rt
from compliant_walk.controller.swing.swing_trajectory import new_sole_reference

OMEGA, GAIN, MARGIN = 3.92, 3.0, 0.01
HALF_LENGTH, HALF_WIDTH = 0.125, 0.075  # the sole [m]
VRP = (0.2, 0.05)


def _stance():
    corners = np.zeros((8, 3))
    for k, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, -1), (-1, 1)]):
        corners[k, :2] = VRP[0] + sx * HALF_LENGTH, VRP[1] + sy * HALF_WIDTH
    supporting = np.zeros(8, dtype=bool)
    supporting[:4] = True
    return corners, supporting


def _law(error_xy):
    law, reference = new_record(DCM_LAW), new_dcm_reference()
    w, ref = law[0], reference[0]
    ref.xi[:2] = (0.3, 0.1)
    ref.vrp[:2] = VRP
    w.xi[:2] = ref.xi[:2] + np.asarray(error_xy)
    w.gain, w.ki, w.omega, w.margin = GAIN, 0.0, OMEGA, MARGIN
    return law, reference


def _brute_force(error_xy, remaining_s, earliest_s, lo, hi, band, step_s=1e-4):
    """Each touchdown time on a 1 ms grid, the error integrated with 0.1 ms steps: the latest
    time whose shift fits the box, else the one where it leaves it least."""
    clip = [(-HALF_LENGTH + MARGIN, HALF_LENGTH - MARGIN), (-HALF_WIDTH + MARGIN, HALF_WIDTH - MARGIN)]
    e, t, best, fits, best_excess = np.array(error_xy, float), 0.0, None, False, math.inf
    for t_s in np.arange(0.0, remaining_s + 1e-9, 0.001):
        while t < t_s - 1e-12:
            for i in range(2):
                cop = min(max(e[i] * (1.0 + GAIN / OMEGA), clip[i][0]), clip[i][1])
                e[i] += step_s * OMEGA * (e[i] - cop)
            t += step_s
        if t_s < earliest_s - 1e-9:
            continue
        moved = e - np.clip(e, -band, band)
        excess = float(np.hypot(*np.maximum(np.maximum(lo - moved, moved - hi), 0.0)))
        if excess <= 1e-9:
            fits, best = True, (t_s, e.copy())
        elif not fits and excess < best_excess:
            best_excess, best = excess, (t_s, e.copy())
    return best


@pytest.mark.parametrize("error_xy", [(0.0, 0.12), (0.2, 0.0), (0.05, -0.1), (0.0, 0.02)],
                         ids=["sideways", "forward-far", "diagonal", "small"])
def test_the_touchdown_timing_scan_picks_what_a_brute_force_search_picks(error_xy):
    """The chosen time within 2 grid steps (10 ms) of a brute-force search on a finer grid,
    and its predicted error within 3 % (or 2 mm)."""
    config = ControllerConfig()
    planned = np.array([0.4, 0.25])
    lo, hi = foothold_box(planned, LEFT, config)
    band, remaining, earliest = 0.04, 0.5, 0.12
    law, reference = _law(error_xy)
    corners, supporting = _stance()
    out = np.zeros(3)
    excess = touchdown_timing(law, reference, corners, supporting, remaining, earliest, np.vstack((lo, hi)), 0.0, band, out)
    t_best, e_best = _brute_force(error_xy, remaining, earliest, lo, hi, band)
    assert out[0] == pytest.approx(t_best, abs=2 * EULER_STEP_S)
    assert out[1:] == pytest.approx(e_best, rel=0.03, abs=0.002)
    assert (excess == 0.0) == bool(np.all((lo <= out[1:] - np.clip(out[1:], -band, band) + 1e-9)
                                           & (out[1:] - np.clip(out[1:], -band, band) <= hi + 1e-9)))


def test_a_sideways_error_beyond_reach_lands_earlier_and_one_within_reach_on_time():
    config = ControllerConfig()
    planned = np.array([0.4, 0.25])
    lo, hi = foothold_box(planned, LEFT, config)
    corners, supporting = _stance()
    out = np.zeros(3)
    law, reference = _law((0.0, 0.02))  # decays under the ankle: the planned touchdown
    assert touchdown_timing(law, reference, corners, supporting, 0.5, 0.12, np.vstack((lo, hi)), 0.0, 0.04, out) == 0.0
    assert out[0] == pytest.approx(0.5)
    law, reference = _law((0.0, 0.15))  # grows like e^(omega t): needs 0.45 - 0.25 = 0.2 m at most
    assert touchdown_timing(law, reference, corners, supporting, 0.5, 0.12, np.vstack((lo, hi)), 0.0, 0.04, out) == 0.0
    assert 0.12 <= out[0] < 0.5
    assert out[2] - 0.04 == pytest.approx(hi[1], abs=0.02)  # the latest whose foothold is just in reach


def test_the_foothold_box_is_what_capture_foothold_clips_to():
    """Random shifts clipped to the box land where capture_foothold puts them (1e-12 m), for
    both feet and a turned heading, with and without inward steps."""
    rng = np.random.default_rng(3)
    for flat in ({}, {"recovery_max_inward_m": 0.05}):
        config = ControllerConfig.from_flat(flat)
        for swing, planned in ((LEFT, np.array([0.4, 0.25])), (RIGHT, np.array([0.4, -0.25]))):
            lo, hi = foothold_box(planned, swing, config)
            for shift in rng.uniform(-0.8, 0.8, (50, 2)):
                goal = capture_foothold(planned, shift, swing, config)
                assert goal - planned == pytest.approx(np.clip(shift, lo, hi), abs=1e-12)


def test_a_crossing_step_comes_in_line_only_a_sole_length_and_half_a_width_ahead():
    config = ControllerConfig.from_flat({"recovery_crossing": True})
    length, width = 2 * HALF_LENGTH, 2 * HALF_WIDTH
    assert inward_share(0.1, length, width) == 0.0
    assert inward_share(-(length + 0.25 * width), length, width) == pytest.approx(0.5)
    assert inward_share(0.45, length, width) == 1.0
    planned = np.array([0.4, 0.25])
    assert capture_foothold(planned, np.array([0.0, -0.4]), LEFT, config, 0.0, length, width)[1] == pytest.approx(0.0)
    assert capture_foothold(planned, np.array([0.0, -0.1]), LEFT, config, 0.0, length, width)[1] == pytest.approx(0.15)
    beside = capture_foothold(np.array([0.1, 0.25]), np.array([0.0, -0.4]), LEFT, config, 0.0, length, width)
    assert beside[1] == pytest.approx(0.25)  # the soles would touch: not inward (recovery_max_inward_m = 0)
    off = ControllerConfig.from_flat({"recovery_crossing": False})
    assert capture_foothold(planned, np.array([0.0, -0.4]), LEFT, off, 0.0, length, width)[1] == pytest.approx(0.25)
    right = capture_foothold(np.array([0.4, -0.25]), np.array([0.0, 0.4]), RIGHT, config, 0.0, length, width)
    assert right[1] == pytest.approx(0.0)
    assert sole_size(*_stance(), 0.0) == pytest.approx((length, width))


def test_an_early_landing_reaches_its_foothold_on_the_ground_by_its_time_without_a_jump():
    """The nominal reference (a sole 5 cm up, moving) blended to the goal plus the shift:
    continuous at the blend's start (1e-12), on the foothold with zero velocity from its end."""
    shift = rt.new_shift()
    goal = np.array([0.4, 0.25, 0.0])
    rt.retarget(shift, 0.1, 0.3, np.array([0.05, -0.02]))

    def at(elapsed, nominal_z=0.05):
        ref = new_sole_reference()
        ref[0].pos[:] = (0.1 + elapsed, 0.25, nominal_z)
        ref[0].vel[:] = (1.0, 0.0, 0.0)
        rt.add_shift(elapsed, shift, ref)
        return ref[0].pos.copy(), ref[0].vel.copy()

    before = at(0.2)
    rt.land_by(shift, 0.2, 0.35, goal)
    assert at(0.2)[0] == pytest.approx(before[0], abs=1e-12)
    pos, vel = at(0.35)
    assert pos == pytest.approx([0.45, 0.23, 0.0], abs=1e-12) and vel == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)
    assert at(0.5)[0] == pytest.approx([0.45, 0.23, 0.0], abs=1e-12)
    ts = np.arange(0.2, 0.35, 0.002)
    assert np.abs(np.diff([at(t)[0] for t in ts], axis=0)).max() < 0.006  # at most 6 mm per 2 ms cycle
    rt.clear_shift(shift)
    assert at(0.4)[0] == pytest.approx([0.5, 0.25, 0.05])


def test_a_negative_hold_advances_the_sequencer_clock():
    sequencer = GaitSequencer(GaitParams(steps=2))
    sequencer.update(1.0)
    sequencer.hold_back(Hold(HoldReason.STEP_TIMING, -0.2, 1.1, 0.0))
    assert sequencer.elapsed_s(1.1) == pytest.approx(0.3, abs=1e-12)
    assert sequencer.held_s[HoldReason.STEP_TIMING] == pytest.approx(-0.2, abs=1e-12)


def test_the_soles_guard_holds_a_swing_beside_the_stance_sole_until_it_has_passed_it():
    """The guard (for the swing after a crossing step): a reference shifted in line with the stance
    foot is held min_width (0.18 m) beside it while within a sole length plus the 3 cm clearance
    (0.28 m) ahead, ramped out over another sole length (free from 0.53 m); exact arithmetic."""
    shift = rt.new_shift()
    rt.retarget(shift, 0.0, 1e-3, np.array([0.0, -0.25]))  # the whole way inward at once
    rt.keep_clear(shift, 1.0, 0.18, 2 * HALF_LENGTH, 2 * HALF_WIDTH)

    def y_at(x):
        ref = new_sole_reference()
        ref[0].pos[:] = (x, 0.25, 0.05)
        rt.add_shift(0.1, shift, ref)
        return ref[0].pos[1]

    clear = 0.18 - 2 * HALF_WIDTH
    assert y_at(-0.1) == pytest.approx(0.18) and y_at(-(0.25 + clear) + 1e-6) == pytest.approx(0.18, abs=1e-5)
    assert y_at(0.25 + clear + HALF_LENGTH) == pytest.approx(0.09)
    assert y_at(0.6) == pytest.approx(0.0)


def test_the_soles_guard_rises_from_where_the_swing_starts_so_its_reference_does_not_jump():
    """A swing starting 0.4 m behind a crossed stance foot and 0.5 cm beside it (a tandem stance):
    behind the guard's zone the width it must keep rises from those 0.5 cm at the start (and behind
    it) to the full 0.18 m at 0.28 m behind, linearly; ahead the ramp is the sole length's (exact
    arithmetic)."""
    shift = rt.new_shift()
    rt.keep_clear(shift, 1.0, 0.18, 2 * HALF_LENGTH, 2 * HALF_WIDTH, (-0.4, 0.005))

    def y_at(x, y=0.0):
        ref = new_sole_reference()
        ref[0].pos[:] = (x, y, 0.05)
        rt.add_shift(0.1, shift, ref)
        return ref[0].pos[1]

    inner = 0.25 + 0.18 - 2 * HALF_WIDTH
    assert y_at(-0.4) == pytest.approx(0.005) and y_at(-0.45) == pytest.approx(0.005)  # behind the start: held
    assert y_at(-0.5 * (0.4 + inner)) == pytest.approx(0.5 * (0.005 + 0.18))
    assert y_at(-inner) == pytest.approx(0.18) and y_at(-0.1) == pytest.approx(0.18)
    assert y_at(inner + HALF_LENGTH) == pytest.approx(0.09)
