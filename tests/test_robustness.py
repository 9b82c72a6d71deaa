"""``compliant-walk robustness``: the factors, a tiny real suite (2 factors, one halving,
2 randomised runs of a 1-step walk) on the local process pool, and a small batch of
randomised off-nominal walks in this process that must all walk."""

from __future__ import annotations

import csv

import pytest

from compliant_walk.cli import main
from compliant_walk.experiments.robustness.factors import FACTORS, random_vary
from compliant_walk.experiments.robustness.sets import HALF, HARDWARE, Law
from compliant_walk.experiments.robustness.suite import SuiteOptions, run_suite, set_vary, sweep_text
from compliant_walk.experiments.sweep.config import load_sweep
from compliant_walk.experiments.sweep.plan import plan_runs, run_data
from compliant_walk.experiments.sweep.worker import run_one


def test_factor_targets_are_the_required_values_and_half_ranges_lie_inside_them():
    by_name = {f.name: f for f in FACTORS}
    assert by_name["mass low"].target == 0.8 and by_name["mass high"].target == 1.2
    assert by_name["friction"].target == 0.4 and by_name["joint noise"].target == 0.005
    assert by_name["gyro noise"].target == 0.1 and by_name["torque bandwidth"].target == 20.0
    for f in FACTORS:
        assert f.reaches(f.target) and not f.reaches(f.nominal) and f.reaches(f.worst)
    vary = random_vary(FACTORS)
    assert vary["plant.mass_scale"] == (0.9, 1.1)
    assert vary["plant.com_offset[0]"] == (-0.015, 0.015)


def test_a_tiny_suite_writes_limits_randomised_runs_and_the_report(tmp_path):
    opts = SuiteOptions(out_dir=tmp_path, runs=2, workers=2, depth=1, limit_seeds=1, steps=1,
                        scenarios=("level",), factors=("mass high", "friction"))
    limits, outcomes, interrupted = run_suite(opts, show_progress=False)
    assert not interrupted and [lim.factor.name for lim in limits] == ["mass high", "friction"]
    for lim in limits:  # the far end, then one midpoint unless the far end walked
        assert len(lim.evaluations) == (1 if lim.bad is None else 2)
        assert lim.reaches_target, f"{lim.factor.name}: walks up to {lim.good}, short of {lim.factor.target}"
    with (tmp_path / "limits.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == sum(len(lim.evaluations) for lim in limits)
    (outcome,) = outcomes
    assert outcome.planned == 2 and outcome.errors == 0
    report = (tmp_path / "robustness.md").read_text()
    assert "| mass high |" in report and "[level](level/sweep.md)" in report
    assert (tmp_path / "robustness_limits.png").exists() and (tmp_path / "robustness_success.png").exists()
    again, outcomes, _ = run_suite(opts, show_progress=False)  # a rerun replays limits.csv, resumes the sweep
    assert [(a.good, a.bad) for a in again] == [(b.good, b.bad) for b in limits]
    assert outcomes[0].ran == 0 and outcomes[0].skipped == 2
    with (tmp_path / "limits.csv").open(newline="") as fh:
        assert len(list(csv.DictReader(fh))) == len(rows)


BATCH_RUNS = 4  # randomised runs, every factor drawn at once within half of its range
BATCH_STEPS = 4  # of `level`


def test_a_small_batch_with_every_factor_drawn_at_once_walks_every_run(tmp_path):
    """The README's randomised runs (100 of 100 walk on each scenario), in small and in this
    process: 4 draws of the suite's own sweep of `level`, cut to 4 steps, each with its own
    mass, CoM offset, friction, noises, torque lag and delay; all 4 walk every step (a 95 %
    rate would allow none to fall in 4)."""
    opts = SuiteOptions(out_dir=tmp_path, runs=BATCH_RUNS, steps=BATCH_STEPS)
    path = tmp_path / "level.sweep.toml"
    path.write_text(sweep_text("level", opts, set_vary(opts, FACTORS)))
    config = load_sweep(path)
    runs = plan_runs(config)
    assert len(runs) == BATCH_RUNS
    assert all(abs(r.params["plant.mass_scale"] - 1.0) > 1e-6 for r in runs)  # off nominal, drawn
    rows = [run_one((r.index, r.params, r.seed, config.scenario_path, run_data(config, r))) for r in runs]
    walked = [row for row in rows if row["success"]]
    assert all(int(row["steps_planned"]) == BATCH_STEPS for row in rows)
    assert len(walked) == BATCH_RUNS, [(row["plant.mass_scale"], row.get("error"), row.get("fall_time")) for row in rows]


def test_cli_rejects_bad_counts(tmp_path, capsys):
    assert main(["robustness", "--runs", "0", "--out", str(tmp_path / "o")]) == 2
    assert "--runs" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("bad", ["nope"])
def test_unknown_factor_is_a_config_error(tmp_path, bad):
    from compliant_walk.errors import ConfigError

    with pytest.raises(ConfigError, match="--factors"):
        run_suite(SuiteOptions(out_dir=tmp_path, factors=(bad,)))


def test_the_half_set_keeps_the_factor_ranges_and_adds_the_dynamic_scenarios():
    opts = SuiteOptions(out_dir=None)
    assert opts.scenario_names == ("level", "rocker-across", "step-up", "step-down", "dynamic", "rocker-across-dynamic")
    vary = set_vary(opts, FACTORS)
    assert {k: (d.lo, d.hi) for k, d in vary.items()} == random_vary(FACTORS)
    assert vary["plant.torque_bandwidth_hz"].law is Law.LOG_UNIFORM and HALF.limits


#: the issue's hardware ranges, every one drawn uniformly at once
HARDWARE_RANGES = {"mass_scale": (0.9, 1.1), "com_offset[0]": (-0.02, 0.02), "com_offset[1]": (-0.02, 0.02),
                   "friction": (0.5, 1.0), "joint_noise": (0.0, 0.003), "gyro_noise": (0.0, 0.05),
                   "torque_bandwidth_hz": (20.0, 60.0), "torque_delay_s": (0.0, 0.004), "torque_noise": (0.0, 2.0),
                   "sensor_delay_s": (0.0, 0.004), "encoder_resolution": (0.0, 0.001), "gyro_bias[0]": (-0.02, 0.02),
                   "gyro_bias[1]": (-0.02, 0.02), "imu_tilt_bias_deg[0]": (-1.0, 1.0),
                   "imu_tilt_bias_deg[1]": (-1.0, 1.0), "joint_friction": (0.0, 3.0), "link_mass_noise": (0.0, 0.1),
                   "ground_stiffness": (0.01, 0.04)}


def test_the_hardware_set_draws_every_imperfection_uniformly_over_its_range(tmp_path):
    opts = SuiteOptions(out_dir=tmp_path, runs=3, set_name="hardware")
    assert opts.scenario_names == ("level", "rocker-across", "step-down", "dynamic") and not HARDWARE.limits
    vary = set_vary(opts, FACTORS)
    assert {k.removeprefix("plant."): (d.lo, d.hi) for k, d in vary.items()} == HARDWARE_RANGES
    assert all(d.law is Law.UNIFORM for d in vary.values())
    path = tmp_path / "level.sweep.toml"
    path.write_text(sweep_text("level", opts, vary))
    runs = plan_runs(load_sweep(path))
    for key, (lo, hi) in HARDWARE_RANGES.items():
        values = [r.params[f"plant.{key}"] for r in runs]
        assert all(lo <= v <= hi for v in values) and len(set(values)) == 3, key
    told = {key: {r.params[key] for r in runs} for key in ("controller.actuator_bandwidth_hz",
                                                          "controller.actuator_sensor_delay_s",
                                                          "controller.actuator_torque_delay_s")}
    assert told == {"controller.actuator_bandwidth_hz": {40.0}, "controller.actuator_sensor_delay_s": {0.002},
                    "controller.actuator_torque_delay_s": {0.002}}, "the ranges' middles, in every run"


def test_the_hardware_set_told_no_actuator_writes_no_controller_keys(tmp_path):
    opts = SuiteOptions(out_dir=tmp_path, runs=2, set_name="hardware", ideal_actuator=True)
    assert "controller." not in sweep_text("level", opts, set_vary(opts, FACTORS))


def test_a_tiny_hardware_suite_runs_no_limits_and_reports_its_set(tmp_path):
    opts = SuiteOptions(out_dir=tmp_path, runs=1, workers=1, steps=1, scenarios=("level",), set_name="hardware")
    limits, outcomes, interrupted = run_suite(opts, show_progress=False)
    assert not interrupted and limits == [] and not (tmp_path / "limits.csv").exists()
    assert outcomes[0].planned == 1 and outcomes[0].errors == 0
    report = (tmp_path / "robustness.md").read_text()
    assert "set `hardware`" in report and "`plant.ground_stiffness` 0.01 to 0.04" in report
    assert "`controller.actuator_bandwidth_hz` = 40" in report


def test_a_scenario_file_runs_under_its_stem(tmp_path, monkeypatch):
    """`robustness --scenarios walks/my-level.toml`: the sweep file and its run directory are
    named after the file's stem, and the sweep names the scenario by its absolute path (the
    sweep file lives in the output directory)."""
    from pathlib import Path

    import compliant_walk.scenarios

    walks = tmp_path / "walks"
    walks.mkdir()
    (walks / "my-level.toml").write_text((Path(compliant_walk.scenarios.__file__).parent / "level.toml").read_text())
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    opts = SuiteOptions(out_dir=out, runs=1, workers=1, steps=1, scenarios=("walks/my-level.toml",), set_name="hardware")
    _, outcomes, interrupted = run_suite(opts, show_progress=False)
    assert not interrupted and outcomes[0].planned == 1 and outcomes[0].errors == 0
    assert (out / "my-level.sweep.toml").exists() and (out / "my-level").is_dir()
    assert f'scenario = "{(walks / "my-level.toml").resolve().as_posix()}"' in (out / "my-level.sweep.toml").read_text()
