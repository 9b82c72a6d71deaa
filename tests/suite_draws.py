"""One randomised run of the robustness suite's hardware or half set, drawn as the suite draws it
(its sweep file written and read back), as the scenario data a test can change and run."""

from __future__ import annotations

from pathlib import Path

from compliant_walk.experiments.robustness.factors import FACTORS, available
from compliant_walk.experiments.robustness.sets import HALF, HARDWARE
from compliant_walk.experiments.robustness.suite import SuiteOptions, set_vary, sweep_text
from compliant_walk.experiments.sweep.config import load_sweep
from compliant_walk.experiments.sweep.plan import plan_runs, run_data


def suite_draw(tmp_path: Path, *, set_name: str, scenario: str, seed: int = 0, runs: int = 100, index: int = 0) -> dict:
    """Run ``index`` of the set ``set_name``'s ``runs`` draws of ``scenario`` with ``seed`` (the draws
    depend on ``runs``: keep the one a case was found with)."""
    opts = SuiteOptions(out_dir=tmp_path, runs=runs, seed=seed, set_name=set_name, scenarios=(scenario,))
    path = tmp_path / f"{scenario}.sweep.toml"
    path.write_text(sweep_text(scenario, opts, set_vary(opts, available(FACTORS)[0])))
    config = load_sweep(path)
    return run_data(config, plan_runs(config)[index])


def hardware_draw(tmp_path: Path, *, scenario: str = "dynamic", seed: int = 0, runs: int = 100, index: int = 0) -> dict:
    """:func:`suite_draw` of the hardware set (every imperfection at once over its hardware range)."""
    return suite_draw(tmp_path, set_name=HARDWARE.name, scenario=scenario, seed=seed, runs=runs, index=index)


def half_draw(tmp_path: Path, *, scenario: str, seed: int = 0, runs: int = 100, index: int = 0) -> dict:
    """:func:`suite_draw` of the half set (every factor at once within half its range)."""
    return suite_draw(tmp_path, set_name=HALF.name, scenario=scenario, seed=seed, runs=runs, index=index)
