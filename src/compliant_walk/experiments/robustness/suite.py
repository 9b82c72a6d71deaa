"""The robustness suite: single-factor limits, then randomised runs of each scenario with every
factor drawn at once (a sweep per scenario, ``DIR/<scenario>/``), then ``robustness.md``. The
randomised set is ``half`` (half of each factor's range, after the limits) or ``hardware``
(every imperfection of a real robot over its hardware range, no limits; sets.py). Exit codes:
0 every run ran (a fall is a result), 1 a run raised, 2 bad input, 130 interrupted.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from compliant_walk.experiments.robustness.factors import FACTORS, available
from compliant_walk.experiments.robustness.limits import Limit, find_limits
from compliant_walk.experiments.robustness.sets import HALF, SETS, Draw, Law, RandomSet
from compliant_walk.experiments.sweep.config import load_sweep
from compliant_walk.experiments.sweep.executor import run_local, run_ray, start_ray
from compliant_walk.experiments.sweep.runner import SweepOutcome, default_workers, execute
from compliant_walk.scenarios.loader import looks_like_path

SCENARIOS = HALF.scenarios
DEFAULT_RUNS = 100


@dataclass(frozen=True)
class SuiteOptions:
    """What to run, and where."""

    out_dir: Path
    runs: int = DEFAULT_RUNS
    workers: int | None = None
    use_ray: bool = False
    ray_address: str | None = None
    limit_scenario: str = "level"
    limit_seeds: int = 2
    depth: int = 5
    steps: int | None = None  # gait.steps of every walk (None: each scenario's own)
    scenarios: tuple[str, ...] | None = None  # None: the set's own
    seed: int = 0
    factors: tuple[str, ...] | None = None  # names of the factors to bisect (None: all)
    set_name: str = HALF.name  # the randomised set (sets.SETS)
    ideal_actuator: bool = False  # True: the controller is told no actuator, even where the set tells one

    @property
    def random_set(self) -> RandomSet:
        return SETS[self.set_name]

    @property
    def scenario_names(self) -> tuple[str, ...]:
        return self.random_set.scenarios if self.scenarios is None else self.scenarios


def run_name(scenario: str) -> str:
    """The name of a scenario's sweep file and run directory: a shipped name, or a .toml path's stem."""
    return Path(scenario).stem if looks_like_path(scenario) else scenario


def sweep_text(scenario: str, opts: SuiteOptions, vary: dict[str, Draw]) -> str:
    """The sweep file of one scenario's randomised runs (a .toml path as an absolute one: the
    sweep file lives in the output directory)."""
    named = Path(scenario).resolve().as_posix() if looks_like_path(scenario) else scenario
    lines = [f'scenario = "{named}"', f"runs = {opts.runs}", f"seed = {opts.seed}", "[vary]"]
    if opts.steps is not None:
        lines.append(f'"gait.steps" = {{ grid = [{opts.steps}] }}')
    for key, d in vary.items():
        lines.append(f'"{key}" = {{ {d.law.value} = [{d.lo!r}, {d.hi!r}] }}')
    for key, value in told_keys(opts):
        lines.append(f'"{key}" = {{ grid = [{value!r}] }}')
    return "\n".join(lines) + "\n"


def told_keys(opts: SuiteOptions) -> tuple[tuple[str, float], ...]:
    """The keys every run of the set shares (the controller's assumed actuator), none with ``ideal_actuator``."""
    return () if opts.ideal_actuator else opts.random_set.told


def set_vary(opts: SuiteOptions, factors) -> dict[str, Draw]:
    """The draws of the randomised runs: the hardware set's, or the half ranges of ``factors``."""
    if opts.random_set is not HALF:
        return opts.random_set.vary()
    out: dict[str, Draw] = {}
    for f in factors:
        out.setdefault(f.key, Draw(f.key, *f.half, Law.LOG_UNIFORM if f.geometric else Law.UNIFORM))
    return out


def run_suite(opts: SuiteOptions, *, show_progress: bool | None = None) -> tuple[list[Limit], list[SweepOutcome], bool]:
    """Limits and randomised sweeps into ``opts.out_dir``; returns them and whether interrupted."""
    from compliant_walk.experiments.robustness.report import write_report

    workers = opts.workers or default_workers()
    if opts.set_name not in SETS:
        from compliant_walk.errors import ConfigError

        raise ConfigError(f"unknown set {opts.set_name!r}; sets: {', '.join(SETS)}", key="--set")
    factors, missing = available(FACTORS)
    if opts.factors is not None:
        unknown = set(opts.factors) - {f.name for f in FACTORS}
        if unknown:
            from compliant_walk.errors import ConfigError

            raise ConfigError(f"unknown factor(s) {', '.join(sorted(unknown))}; factors: "
                              + ", ".join(f.name for f in FACTORS), key="--factors")
        factors = tuple(f for f in factors if f.name in opts.factors)
    started_ray = start_ray(workers, opts.ray_address) if opts.use_ray else False  # a bad address: nothing written
    opts.out_dir.mkdir(parents=True, exist_ok=True)

    def batch(tasks: list[tuple]) -> tuple[list[dict], bool]:
        rows: list[dict] = []
        if opts.use_ray:
            interrupted = run_ray(tasks, rows.append, workers, opts.ray_address)
        else:
            interrupted = run_local(tasks, rows.append, min(workers, len(tasks)))
        return rows, interrupted

    outcomes: list[SweepOutcome] = []
    try:
        limits, interrupted = [], False
        if opts.random_set.limits:
            limits, interrupted = find_limits(factors, opts.limit_scenario, opts.out_dir, batch,
                                              seeds=opts.limit_seeds, depth=opts.depth, steps=opts.steps)
        vary = set_vary(opts, factors)
        for scenario in opts.scenario_names if not interrupted else ():
            path = opts.out_dir / f"{run_name(scenario)}.sweep.toml"
            path.write_text(sweep_text(scenario, opts, vary))
            outcome = execute(load_sweep(path), opts.out_dir / run_name(scenario), workers=workers, use_ray=opts.use_ray,
                              ray_address=opts.ray_address, resume=True, show_progress=show_progress)
            outcomes.append(outcome)
            if outcome.interrupted:
                interrupted = True
                break
    finally:
        if started_ray:
            import ray

            ray.shutdown()
    write_report(opts, limits, outcomes, missing, interrupted)
    return limits, outcomes, interrupted
