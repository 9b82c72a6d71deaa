"""The tuning loop: CMA-ES (the ``cma`` package) asks for gain sets, the sweep executor runs
each on every scenario of the suite (local processes or Ray), the log keeps every run.

Evaluation 0 is the suite with its own gains (the "before"); CMA-ES starts there, with a
step size of ``sigma`` in the [0, 1] coordinates of :mod:`.space`, and asks for ``popsize``
candidates per generation until ``budget`` candidates are reached (rounded up to whole
generations). Its random numbers come from ``seed``, the simulations' from each scenario's
``sim.seed``, so a tuning with the same settings asks for the same candidates and gets the
same scores; that is also how ``--resume`` rebuilds CMA-ES from the log.
"""

from __future__ import annotations

import math
import sys
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from compliant_walk.errors import ConfigError
from compliant_walk.experiments.sweep.config import scenario_file, with_value
from compliant_walk.experiments.sweep.executor import check_ray_address, run_local, run_ray, start_ray
from compliant_walk.experiments.tune.log import KEPT, EvaluationLog, check_out_dir
from compliant_walk.experiments.tune.objective import Objective, candidate_cost, run_cost, walked
from compliant_walk.experiments.tune.space import Gain, current_value, parse_gains
from compliant_walk.scenarios import scenario_from_dict

MATCH_TOL = 1e-9  # a logged candidate matches CMA-ES's when every unit coordinate is this close
SEED_MAX = 2**31 - 2  # cma treats seed 0 as "from the clock": it gets seed + 1


@dataclass(frozen=True)
class TuneOptions:
    """What ``compliant-walk tune`` was asked for."""

    scenarios: tuple[str, ...]
    out_dir: Path
    gains: tuple[str, ...] = ()
    bounds: tuple[str, ...] = ()
    budget: int = 40
    popsize: int | None = None
    seed: int = 0
    sigma: float = 0.25
    steps: int | None = None
    workers: int = 1
    use_ray: bool = False
    ray_address: str | None = None
    resume: bool = False


@dataclass(frozen=True)
class Member:
    """One scenario of the suite: its name, file, TOML data as run (``--steps`` applied) and
    as the file has it."""

    name: str
    path: str
    data: dict
    original: dict


@dataclass
class Evaluation:
    """One gain set: its number, generation, unit coordinates, gains and (once all its runs
    are in) its score."""

    number: int
    generation: int
    unit: list[float]
    gains: dict[str, float]
    cost: float | None = None


@dataclass
class TuneOutcome:
    """What a tuning did."""

    suite: list[Member]
    gains: tuple[Gain, ...]
    evaluations: list[Evaluation] = field(default_factory=list)
    log: EvaluationLog | None = None
    ran: int = 0
    errors: int = 0
    interrupted: bool = False

    @property
    def scored(self) -> list[Evaluation]:
        return [e for e in self.evaluations if e.cost is not None]

    @property
    def best(self) -> Evaluation | None:
        return min(self.scored, key=lambda e: (e.cost, e.number), default=None)


def load_suite(refs: tuple[str, ...], steps: int | None) -> list[Member]:
    """The suite's scenarios, validated (a ConfigError names the file and key)."""
    if not refs:
        raise ConfigError("name at least one scenario to tune on", source="SCENARIO")
    suite, names = [], set()
    for ref in refs:
        path = scenario_file(ref, Path.cwd())
        if not path.is_file():
            raise ConfigError("no shipped scenario or .toml file by this name (`compliant-walk scenarios` lists them)",
                              source=ref)
        try:
            data = tomllib.loads(path.read_text())
        except (tomllib.TOMLDecodeError, OSError, UnicodeDecodeError) as err:
            raise ConfigError(f"not a readable TOML file: {err}", source=str(path)) from None
        original = data
        if steps is not None:
            data = with_value(data, "gait.steps", steps)
        scenario = scenario_from_dict(data, str(path))
        if scenario.name in names:
            raise ConfigError("named twice in the suite", source=ref)
        names.add(scenario.name)
        suite.append(Member(scenario.name, str(path), data, original))
    return suite


def data_with(member: Member, gains: dict[str, float], *, original: bool = False) -> dict:
    """The member's scenario data (as run, or as its file has it) with ``gains`` in ``[controller]``."""
    data = member.original if original else member.data
    for key, value in gains.items():
        data = with_value(data, f"controller.{key}", value)
    return data


def check_corners(suite: list[Member], gains: tuple[Gain, ...]) -> None:
    """Every scenario must accept every gain at each of its bounds (others as they are)."""
    for member in suite:
        for gain in gains:
            for value in (gain.lo, gain.hi):
                try:
                    scenario_from_dict(data_with(member, {gain.key: value}), member.path)
                except ConfigError as err:
                    raise ConfigError(f"{gain.key} = {value:g} (a bound) makes {member.name} invalid: {err.detail}",
                                      source=f"--bound {gain.key}") from None


def settings_of(opts: TuneOptions, suite: list[Member], gains: tuple[Gain, ...], popsize: int) -> dict[str, Any]:
    return {"scenarios": [m.path for m in suite], "gains": [[g.key, g.lo, g.hi, g.log] for g in gains],
            "popsize": popsize, "seed": opts.seed, "sigma": opts.sigma, "steps": opts.steps}


def _row(evaluation: Evaluation, member: Member, result: dict[str, Any], objective: Objective) -> dict[str, Any]:
    row = {"eval": evaluation.number, "generation": evaluation.generation, "scenario": member.name,
           "gains": evaluation.gains, **{k: result.get(k) for k in KEPT}}
    row["walked"] = walked(row)
    row["cost"] = run_cost(row, objective)
    return row


class Tuner:
    """Runs one tuning; :meth:`run` returns its :class:`TuneOutcome`."""

    def __init__(self, opts: TuneOptions, say: Callable[[str], None] | None = None, objective: Objective | None = None):
        if opts.budget < 1:
            raise ConfigError(f"expected an integer >= 1 (candidate gain sets), got {opts.budget}", source="--budget")
        if opts.popsize is not None and opts.popsize < 2:
            raise ConfigError(f"expected an integer >= 2, got {opts.popsize}", source="--popsize")
        if not 0 <= opts.seed <= SEED_MAX:
            raise ConfigError(f"expected an integer in [0, {SEED_MAX}], got {opts.seed}", source="--seed")
        if not 0.0 < opts.sigma <= 0.5:
            raise ConfigError(f"expected a step size in (0, 0.5] (of each gain's [0, 1] span), got {opts.sigma:g}",
                              source="--sigma")
        if opts.workers < 1:
            raise ConfigError(f"expected an integer >= 1, got {opts.workers}", source="--workers")
        try:
            import cma  # noqa: F401
        except ImportError:
            raise ConfigError("tune needs the cma package: pip install 'compliant-walk[tune]'", source="tune") from None
        self.opts, self.objective, self.say = opts, objective or Objective(), say or (lambda line: None)
        self.suite = load_suite(opts.scenarios, opts.steps)
        base = scenario_from_dict(self.suite[0].data, self.suite[0].path).controller
        self.gains = parse_gains(opts.gains, opts.bounds, base)
        check_corners(self.suite, self.gains)
        if opts.use_ray:
            check_ray_address(opts.ray_address)
        self.base_values = [current_value(base, g.key) for g in self.gains]
        n = len(self.gains)
        self.popsize = opts.popsize or 4 + int(3 * math.log(n))
        self.settings = settings_of(opts, self.suite, self.gains, self.popsize)
        check_out_dir(opts.out_dir, self.settings, opts.resume)

    def run(self) -> TuneOutcome:
        """Tune; Ctrl-C ends it with ``interrupted`` set (the log keeps every finished run)."""
        import cma

        opts = self.opts
        outcome = TuneOutcome(suite=self.suite, gains=self.gains)
        log = EvaluationLog(opts.out_dir, self.settings, opts.resume)
        outcome.log = log
        x0 = [g.unit(v) for g, v in zip(self.gains, self.base_values, strict=True)]
        es = cma.CMAEvolutionStrategy(x0, opts.sigma, {"bounds": [0.0, 1.0], "seed": opts.seed + 1,
                                                       "popsize": self.popsize, "verbose": -9})
        started = start_ray(opts.workers, opts.ray_address) if opts.use_ray else False
        try:
            before = Evaluation(0, 0, x0, {g.key: v for g, v in zip(self.gains, self.base_values, strict=True)})
            pending = [before]
            generations = math.ceil(opts.budget / self.popsize)
            for generation in range(1, generations + 1):
                unit = [list(map(float, x)) for x in es.ask()]
                first = 1 + (generation - 1) * self.popsize
                batch = [Evaluation(first + k, generation, u, {g.key: g.value(x) for g, x in zip(self.gains, u, strict=True)})
                         for k, u in enumerate(unit)]
                self._check_logged(log, batch)
                pending += batch
                if not self._evaluate(pending, outcome):
                    outcome.interrupted = True
                    break
                es.tell(unit, [e.cost for e in batch])
                best = outcome.best
                self.say(f"generation {generation}/{generations}: this generation "
                         f"{min(e.cost for e in batch):.4g} to {max(e.cost for e in batch):.4g}; best so far "
                         f"{best.cost:.4g} (evaluation {best.number}; before: {before.cost:.4g})")
                pending = []
        except KeyboardInterrupt:
            outcome.interrupted = True
        finally:
            log.close()
            if started:
                import ray

                ray.shutdown()
        return outcome

    def _check_logged(self, log: EvaluationLog, batch: list[Evaluation]) -> None:
        """A resumed log must hold the candidates CMA-ES asks for now (same settings, same versions)."""
        for evaluation in batch:
            for member in self.suite:
                row = log.get(evaluation.number, member.name)
                if row and any(abs(row["gains"][g.key] - evaluation.gains[g.key]) > MATCH_TOL * max(1.0, abs(g.hi))
                               for g in self.gains):
                    raise ConfigError(f"evaluation {evaluation.number} in the log has other gains than CMA-ES asks "
                                      "for now (another version of the package or of cma?); tune into another --out",
                                      source=f"--out {self.opts.out_dir}")

    def _evaluate(self, evaluations: list[Evaluation], outcome: TuneOutcome) -> bool:
        """Score ``evaluations``: the runs the log lacks are run; False if interrupted."""
        log = outcome.log
        tasks, where = [], {}
        for evaluation in evaluations:
            outcome.evaluations.append(evaluation)
            for j, member in enumerate(self.suite):
                if log.get(evaluation.number, member.name) is None:
                    index = evaluation.number * len(self.suite) + j
                    where[index] = (evaluation, member)
                    tasks.append((index, {}, 0, member.path, data_with(member, evaluation.gains)))

        def on_row(result: dict[str, Any]) -> None:
            evaluation, member = where[int(result["run"])]
            row = _row(evaluation, member, result, self.objective)
            log.append(row)
            outcome.ran += 1
            outcome.errors += bool(row["error"])

        if tasks:
            if self.opts.use_ray:
                interrupted = run_ray(tasks, on_row, self.opts.workers, self.opts.ray_address)
            else:
                interrupted = run_local(tasks, on_row, min(self.opts.workers, len(tasks)))
            if interrupted:
                return False
        for evaluation in evaluations:
            rows = [log.get(evaluation.number, m.name) for m in self.suite]
            evaluation.cost = candidate_cost([r["cost"] for r in rows])
        return True


def print_line(line: str) -> None:
    print(f"compliant-walk tune: {line}", file=sys.stderr, flush=True)
