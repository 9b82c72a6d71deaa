"""The dynamic (DCM) gait: its plan, its law's sign, its walk and its configuration.

Plan tolerances: the plan is closed-form, so xi_dot = omega (xi - vrp) holds to 1e-9 m/s;
a central difference of xi over 1 ms matches the planned xi_dot to 2e-3 m/s (the cubic's
third-derivative term, omega^2 h^2 / 6 xi_dot-scale); consecutive 1 ms samples across phase
boundaries differ by at most 1.5 mm in xi (0.55 m/s of DCM speed plus no jump).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from compliant_walk.analysis.figures import write_figures
from compliant_walk.analysis.metrics import summarize
from compliant_walk.controller.dcm import dcm_plan as dp
from compliant_walk.controller.params.config import GaitParams
from compliant_walk.controller.planning.gait_sequencer import make_plan
from compliant_walk.controller.static_gait.com_trajectory import new_com_reference
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import PushSpec, load_scenario
from compliant_walk.sim.closed_loop import simulate

DT_S = 0.001
OMEGA = math.sqrt(9.81 / 0.64)


def _gait(**values) -> GaitParams:
    base = {"mode": "dynamic", "steps": 8, "step_length_m": 0.4, "step_width_m": 0.25, "lift_height_m": 0.06,
            "double_support_s": 0.15, "single_support_s": 0.6}
    return GaitParams(**{**base, **values})


def _sampled(gait: GaitParams, rest_s: float = 2.0) -> tuple[np.ndarray, dict[str, np.ndarray], np.ndarray]:
    """The planned reference on a 1 ms grid through every phase: (phase index, rows, plan positions)."""
    plan, phases = make_plan(gait)
    table = dp.build_plan(plan, phases, OMEGA)
    out = dp.new_dcm_reference()
    index, rows = [], {k: [] for k in ("xi", "xi_dot", "com", "com_vel", "vrp")}
    for j, phase in enumerate(phases):
        duration = phase.duration_s if math.isfinite(phase.duration_s) else rest_s
        for t in np.arange(0.0, duration - 1e-12, DT_S):
            dp.plan_reference(table, j, t, OMEGA, out)
            index.append(j)
            for key in rows:
                rows[key].append(getattr(out[0], key)[:2].copy())
    return np.array(index), {k: np.array(v) for k, v in rows.items()}, plan.positions[:, :2]


def test_the_dcm_plan_is_continuous_obeys_the_pendulum_and_ends_at_rest_over_the_last_feet():
    index, ref, footholds = _sampled(_gait())
    xi, xi_dot, vrp, com = ref["xi"], ref["xi_dot"], ref["vrp"], ref["com"]
    assert np.abs(np.diff(xi, axis=0)).max() < 1.5e-3          # no jump, at phase changes either
    assert np.abs(np.diff(com, axis=0)).max() < 1.5e-3
    assert np.abs(xi_dot - OMEGA * (xi - vrp)).max() < 1e-9     # xi_dot = omega (xi - vrp)
    numeric = (xi[2:] - xi[:-2]) / (2 * DT_S)
    same_phase = index[2:] == index[:-2]
    assert np.abs(numeric - xi_dot[1:-1])[same_phase].max() < 2e-3
    end = 0.5 * (footholds[-1] + footholds[-2])                  # between the last two footholds
    assert np.linalg.norm(xi[-1] - end) < 1e-9 and np.linalg.norm(xi_dot[-1]) < 1e-9
    assert np.linalg.norm(com[-1] - end) < 2e-3 and np.linalg.norm(ref["com_vel"][-1]) < 1e-2
    # the VRP stays between the footholds it moves between: x within the plan, |y| within the feet
    assert vrp[:, 0].min() > -0.01 and vrp[:, 0].max() < footholds[-1, 0] + 0.01
    assert np.abs(vrp[:, 1]).max() < 0.5 * 0.25 + 0.03


def test_the_dcm_reference_follows_the_feet_it_is_referred_to():
    """Re-expressed in G through the measured soles: moving both soles moves the reference by as much."""
    gait = _gait(steps=2)
    plan, phases = make_plan(gait)
    table = dp.build_plan(plan, phases, OMEGA)
    soles = np.zeros((2, 3))
    soles[:, :2] = plan.positions[:2, :2]
    a, b, com = dp.new_dcm_reference(), dp.new_dcm_reference(), new_com_reference()
    dp.dcm_reference(table, 1, 0.3, OMEGA, 0.64, soles, a, com)
    shift = np.array([0.1, -0.05, 0.02])
    dp.dcm_reference(table, 1, 0.3, OMEGA, 0.64, soles + shift, b, com)
    assert np.allclose(b[0].xi - a[0].xi, shift) and np.allclose(b[0].com - a[0].com, shift)
    assert a[0].com[2] == pytest.approx(0.64)


def _dynamic(steps: int, **changes):
    scenario = load_scenario("dynamic")
    return dataclasses.replace(scenario, gait=dataclasses.replace(scenario.gait, steps=steps), **changes)


def test_the_dynamic_gait_walks_8_steps_at_half_a_metre_per_second(tmp_path: Path):
    result = simulate(_dynamic(8))
    summary = summarize(result)
    assert result.error is None and not result.fell and result.steps_completed == 8, result.fall_time
    assert summary["mean_speed_m_s"] >= 0.5, summary["mean_speed_m_s"]
    assert summary["cop_desired_inside_fraction"] == 1.0 and summary["cop_desired_margin_min"] >= 0.0
    assert summary["com_error_rms"] < 0.05 and summary["torque_jump_max"] < 60.0, summary
    # a stance foot turns 1.1 deg at most on this walk; a single support shorter than 0.6 s
    # turns it 68 deg on a corner and falls (docs/design.md, "A shorter single support: the swing leg's momentum")
    assert summary["foot_turn_max_deg"] < 2.5, summary["foot_turn_max_deg"]
    paths = write_figures(result.log, tmp_path)
    assert tmp_path / "dcm.png" in paths and (tmp_path / "dcm.png").stat().st_size > 10_000
    # at rest after the closing step the true CoM stays over the middle of the feet: within
    # 2.5 cm of the final support centre, 1 cm sideways (without it the feet rested 0.4 m apart,
    # the rear ankle on its -1 rad limit, and the CoM drifted 3.6 cm sideways by the end of this
    # run, still rising)
    corners = np.asarray(result.log["corner_pos_world"])[-1, :, :2]
    off = np.asarray(result.log["com_true_world"])[-1, :2] - corners.mean(axis=0)
    assert np.linalg.norm(off) < 0.025 and abs(off[1]) < 0.01, off


def test_a_dcm_ahead_of_its_reference_gets_a_restoring_ground_force():
    """A forward push on the trunk while the robot waits in its first double support: while
    the measured DCM is ahead of the reference the law's f_P points backward, and the DCM
    error comes back under 1 cm."""
    push = PushSpec(start=0.2, duration=0.1, force=(80.0, 0.0, 0.0))
    records = []

    def hook(controller):
        def recorded(reading, tau):
            dcm = controller.dcm
            error = dcm.dcm_estimated()[0] - dcm.dcm_desired()[0]
            records.append((reading.time_s, error, controller.diag.ground_force[0]))
        controller.add_observer(recorded)
    result = simulate(_dynamic(1, pushes=(push,)), on_controller=hook)
    assert not result.fell and result.error is None
    t, error, force = np.array(records).T
    ahead = (t > 0.2) & (t < 0.8) & (error > 0.01)
    assert ahead.sum() > 20, "the push must move the DCM ahead of its reference"
    assert np.all(force[ahead] < 0.0)
    assert np.abs(error[(t > 0.7) & (t < 0.8)]).max() < 0.01


@pytest.mark.parametrize("width_m", [0.2, 0.3])
def test_the_hardest_corner_of_the_dynamic_region_walks(width_m):
    """The longest, highest step in the shortest single support and the longest double
    support (0.55 s single support fell here, so the region starts at 0.6 s)."""
    scenario = _dynamic(4)
    gait = dataclasses.replace(scenario.gait, step_length_m=0.4, single_support_s=0.6, double_support_s=0.2,
                               lift_height_m=0.1, step_width_m=width_m)
    result = simulate(dataclasses.replace(scenario, gait=gait))
    assert result.error is None and not result.fell and result.steps_completed == 4, result.fall_time


@pytest.mark.parametrize(("text", "key", "words"), [
    ('[gait]\nmode = "dynamic"\nsingle_support = 0.9\n', "gait.single_support", "dynamic gait walks with"),
    ('[gait]\nmode = "dynamic"\ndouble_support = 0.5\n', "gait.double_support", "[0.1, 0.2] s"),
    ('[gait]\nmode = "dynamic"\nstep_length = -0.1\n', "gait.step_length", "dynamic"),
    ('[gait]\nmode = "static"\ndouble_support = 0.15\n', "gait.double_support", "static"),
    ('[gait]\nmode = "walk"\n', "gait.mode", '"dynamic"'),
])
def test_dynamic_mode_values_outside_its_region_are_rejected_naming_the_key(tmp_path, text, key, words):
    path = tmp_path / "my.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    assert info.value.key == key and words in str(info.value) and "my.toml" in str(info.value)


def test_the_dynamic_mode_brings_its_own_defaults_and_a_file_overrides_them(tmp_path):
    path = tmp_path / "my.toml"
    path.write_text('[gait]\nmode = "dynamic"\nstep_length = 0.3\n[controller]\ncom_height_m = 0.66\n')
    scenario = load_scenario(path)
    gait, config = scenario.gait, scenario.controller
    assert (gait.step_length_m, gait.double_support_s, gait.single_support_s) == pytest.approx((0.3, 0.15, 0.6))
    assert config.com_plan.height_m == pytest.approx(0.66) and config.torques.base_kp_nm_rad == pytest.approx(1500.0)
    assert load_scenario("level").controller.torques.base_kp_nm_rad == pytest.approx(300.0)  # the other gaits: unchanged
