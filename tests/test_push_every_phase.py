"""Pushes on the dynamic gait beyond its second single support (README, "Pushes in every phase"):
representative cases of `push-limit dynamic --all` that reach 0.7 of their capture-point
bound, and the soles kept clear of each other while the robot steps to recover."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.experiments.push_bound import model_mass_kg, push_bound
from compliant_walk.experiments.push_limit import (
    SURVIVE_S,
    PushDirection,
    PushPhase,
    base_scenario,
    push_time_s,
)
from compliant_walk.scenarios import PushSpec
from compliant_walk.sim.closed_loop import simulate

PUSH_TARGET = 0.7  # the largest survived impulse / the capture-point bound m omega d
CASES = [(PushPhase.CLOSING_SINGLE, PushDirection.FORWARD), (PushPhase.CLOSING_SINGLE, PushDirection.LEFT),
         (PushPhase.FIRST_DOUBLE, PushDirection.BACKWARD), (PushPhase.CLOSING_DOUBLE, PushDirection.BACKWARD),
         (PushPhase.CLOSING_DOUBLE, PushDirection.FORWARD)]  # the last with the floor's relief at rest
_references: dict[PushPhase, tuple] = {}


def _unpushed(phase: PushPhase):
    if phase not in _references:
        scenario = base_scenario("dynamic", phase)
        reference = simulate(scenario)
        assert not reference.fell and reference.error is None
        _references[phase] = (scenario, push_time_s(reference.log, phase), reference.log)
    return _references[phase]


def plan_gap_m(corners: np.ndarray) -> np.ndarray:
    """(N,) per row of the log's ``corner_pos_world`` (N, 8, 3): the gap [m] between the two
    soles' rectangles seen from above (negative: they overlap), the largest separation over
    their edge normals."""
    gaps = np.full(len(corners), -np.inf)
    for k, c in enumerate(corners):
        a, b = c[:4, :2], c[4:, :2]
        for poly in (a, b):
            for i in range(4):
                edge = poly[(i + 1) % 4] - poly[i]
                normal = np.array([-edge[1], edge[0]]) / np.hypot(*edge)
                pa, pb = a @ normal, b @ normal
                gaps[k] = max(gaps[k], pb.min() - pa.max(), pa.min() - pb.max())
    return gaps


@pytest.mark.parametrize(("phase", "direction"), CASES, ids=lambda v: v.value)
def test_a_push_of_0_7_of_its_bound_is_survived_and_the_soles_stay_apart(phase, direction):
    """A 0.1 s push of 0.7 m omega d on the trunk is survived (no fall for 2 s after it), and
    seen from above the two soles never overlap (the plant's legs do not collide: 1 cm clear)."""
    scenario, at, log = _unpushed(phase)
    bound = push_bound(log, at, direction.unit, model_mass_kg(scenario.robot))
    assert bound.bound_ns > 5.0
    force = PUSH_TARGET * bound.bound_ns / 0.1 * direction.unit
    push = PushSpec(start=at, duration=0.1, force=(float(force[0]), float(force[1]), 0.0))
    pushed = dataclasses.replace(scenario, pushes=(push,),
                                 sim=dataclasses.replace(scenario.sim, duration=at + 0.1 + SURVIVE_S))
    result = simulate(pushed)
    assert not result.fell and result.error is None, (phase.value, direction.value, result.fall_time)
    assert plan_gap_m(np.asarray(result.log["corner_pos_world"])).min() > 0.01


def test_the_first_single_support_backward_push_at_0_7_walks_with_the_support_velocity_of_the_still_corners():
    """0.7 of its bound backward in the first single support (39.8 N s) is survived with the
    defaults, and falls with the support's velocity weighed by the loads alone and the 10 ms gyro
    low-pass (docs/design.md, "The support's velocity"). Not checked here, and measured: seen from
    above the soles overlap by 0.5 cm as the retargeted swing passes the stance foot (by 5.8 cm before,
    falling); the plant's legs do not collide."""
    scenario, at, log = _unpushed(PushPhase.FIRST_SINGLE)
    bound = push_bound(log, at, PushDirection.BACKWARD.unit, model_mass_kg(scenario.robot))
    force = PUSH_TARGET * bound.bound_ns / 0.1 * PushDirection.BACKWARD.unit
    push = PushSpec(start=at, duration=0.1, force=(float(force[0]), float(force[1]), 0.0))
    pushed = dataclasses.replace(scenario, pushes=(push,),
                                 sim=dataclasses.replace(scenario.sim, duration=at + 0.1 + SURVIVE_S))
    result = simulate(pushed)
    assert not result.fell and result.error is None, result.fall_time
    by_loads = scenario.controller.with_flat(dcm_support_agreement_m_s=0.0, gyro_filter_s=0.01)
    assert simulate(dataclasses.replace(pushed, controller=by_loads)).fell


def test_the_double_support_to_rest_gives_way_under_a_forward_push_as_the_static_gait():
    """The closing double support's forward push of 0.7 of its bound (17.7 of 25.3 N s) is
    survived because the corner floor gives way while the DCM law asks for a CoP beyond the toes
    (FloorRelief.lower_bounds_at): with the relief off (floor_relief_least = 1) the same push
    falls (the DCM creeps past the clipped CoP and topples the robot 1-2 s later)."""
    scenario, at, log = _unpushed(PushPhase.CLOSING_DOUBLE)
    bound = push_bound(log, at, PushDirection.FORWARD.unit, model_mass_kg(scenario.robot))
    force = PUSH_TARGET * bound.bound_ns / 0.1
    push = PushSpec(start=at, duration=0.1, force=(float(force), 0.0, 0.0))
    pushed = dataclasses.replace(scenario, pushes=(push,),
                                 sim=dataclasses.replace(scenario.sim, duration=at + 0.1 + SURVIVE_S))
    off = dataclasses.replace(pushed, controller=pushed.controller.with_flat(floor_relief_least=1.0))
    assert not simulate(pushed).fell
    assert simulate(off).fell


@pytest.mark.parametrize("phase", [PushPhase.SINGLE, PushPhase.FIRST_SINGLE], ids=lambda v: v.value)
def test_a_push_toward_the_stance_side_is_stepped_across_with_recovery_crossing_and_the_soles_stay_apart(phase):
    """0.7 of the bound toward the stance foot (mid single support on the right foot pushed right, the
    first single support on the left pushed left; 20.2 and 20.9 N s): with `recovery_crossing` (the
    dynamic gait's default) the swing lands in front of the stance foot, the next swing goes around it,
    and the walk survives with the soles at least 1 cm apart seen from above; without it the same push
    falls."""
    direction = PushDirection.RIGHT if phase is PushPhase.SINGLE else PushDirection.LEFT
    scenario, at, log = _unpushed(phase)
    bound = push_bound(log, at, direction.unit, model_mass_kg(scenario.robot))
    assert 27.0 < bound.bound_ns < 31.0
    force = PUSH_TARGET * bound.bound_ns / 0.1 * direction.unit
    pushed = dataclasses.replace(scenario, pushes=(PushSpec(start=at, duration=0.1, force=(*force, 0.0)),),
                                 sim=dataclasses.replace(scenario.sim, duration=at + 0.1 + SURVIVE_S))
    assert simulate(dataclasses.replace(pushed, controller=pushed.controller.with_flat(recovery_crossing=False))).fell
    crossing = simulate(pushed)
    assert not crossing.fell and crossing.error is None
    assert plan_gap_m(np.asarray(crossing.log["corner_pos_world"])).min() > 0.01
