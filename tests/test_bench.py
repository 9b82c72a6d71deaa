"""`compliant-walk bench`: the JSON carries every field the performance budget names.

Timings are not judged here (tests never time anything); only that each number exists,
is finite where it must be, that the controller-to-mj_step ratio comes from an mj_step
median timed in the same run and is the one printed, that each budget judges the number
the JSON reports, and that a missing optional solver or peer says why.
"""

from __future__ import annotations

import json
import math

from compliant_walk.bench.bench import BUDGETS
from compliant_walk.cli import main

BLOCKS = ("estimation", "gait", "com_trajectory", "com_regulator", "force_distribution", "joint_torques", "swing_leg")


def test_bench_writes_every_field_of_the_budget(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "level", "--steps", "1", "--json", str(out)]) == 0
    table = capsys.readouterr().out
    bench = json.loads(out.read_text())
    for key in ("median", "p99", "max"):
        assert math.isfinite(bench["controller_us"][key]) and bench["controller_us"][key] > 0
        for block in BLOCKS:
            assert math.isfinite(bench["controller_blocks_us"][block][key])
    # the plant's mj_step, timed in this same run, and the controller's cost against it
    assert math.isfinite(bench["mj_step_us"]) and bench["mj_step_us"] > 0
    ratio = bench["ratio_controller_to_mj_step"]
    assert math.isfinite(ratio) and ratio > 0
    assert f"ratio controller / mj_step (medians): {ratio:.2f}" in table
    tail = bench["ratio_p99_to_mj_step"]
    assert tail == bench["controller_us"]["p99"] / bench["mj_step_us"] and tail >= ratio
    assert f"ratio controller p99 / mj_step:       {tail:.2f}" in table
    phases = bench["controller_by_phase_us"]  # one step: double and single support, and each phase's first cycle
    for phase in ("double_support", "single_support", "first_cycle_of_phase"):
        assert math.isfinite(phases[phase]["median"]) and phases[phase]["median"] > 0, phase
    # each budget judges the number the JSON reports, by its own limit
    for name, path, limit, op in BUDGETS:
        value = bench
        for key in path:
            value = value[key]
        budget = bench["budgets"][name]
        assert budget["value"] == value and budget["limit"] == limit, name
        if value is not None:
            assert budget["met"] == (value <= limit if op == "<=" else value >= limit), name
    assert bench["real_time_factor"] > 0
    assert bench["torque_jump_max"] > 0 and bench["torque_jump_max_without_smooth_allocation"] > bench["torque_jump_max"]
    solver = bench["solver"]
    assert solver["failures"] == 0
    assert solver["ours"]["available"] and 0.0 <= solver["ours"]["closed_form_fraction"] <= 1.0
    for name in ("daqp", "quadprog", "proxsuite", "osqp"):
        entry = solver[name]
        assert ("median_us" in entry and "max_force_error_n" in entry) if entry["available"] else entry["why"]
    peer = bench["peer"]
    assert (peer["per_cycle_us"]["median"] > 0 and bench["ratio_controller_to_peer"] > 0) if peer["available"] else peer["why"]
    for key in ("cpu", "cores", "python", "numpy_blas"):
        assert bench["machine"][key]
    # the host's interruptions, measured around the timed run, against the controller's median
    host = bench["host"]
    assert host["spun_s"] >= 1.9 and host["rate_per_s"] >= 0 and host["cycle_us"] == bench["controller_us"]["median"]
    assert 0.0 <= host["cycle_hit_chance"] < 1.0 and host["p99_host_bound"] == (host["cycle_hit_chance"] >= 0.01)
    assert bench["mj_step_tail_us"]["median"] == bench["mj_step_us"] and "interruptions a second" in table
    loop = bench["loop_tail"]  # the timed run and two identical ones: the per-cycle minimum
    assert loop["runs"] == 3 and loop["identical_runs"] and loop["least_p99_us"] <= min(loop["p99_us"])
    assert loop["least_median_us"] <= bench["controller_us"]["median"] and "closed loop's own tail" in table
    assert set(bench["budgets"]) and all({"value", "limit", "met"} <= set(b) for b in bench["budgets"].values())
    assert "budgets:" in table and "mj_step" in table
