"""Single-factor limits: for each factor alone, the farthest value from the ideal plant at
which the scenario still walks (for a noise factor, every one of ``seeds`` runs with
different noise seeds; the other factors are deterministic and run once), by
bisection between the nominal value (walks) and the factor's far end.

All factors advance together: one round is one batch on the sweep executor (the far ends
first, then ``depth`` midpoints), so the workers stay busy. Every run is a row of
``limits.csv`` (factor, value, seed and the run's summary); a rerun into the same
directory reuses the runs already there.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from compliant_walk.experiments.robustness.factors import Factor
from compliant_walk.experiments.sweep.config import build_scenario, scenario_file, with_value
from compliant_walk.experiments.sweep.results import ResultsFile, header, read_rows

Batch = Callable[[list[tuple]], tuple[list[dict], bool]]
LIMITS_FILE = "limits.csv"


def _finished(path: Path) -> dict[tuple[str, float, int], dict]:
    """Runs already in limits.csv by (factor, value, seed): a rerun into the same directory
    replays them (the bisection is deterministic given its outcomes) instead of running them."""
    if not path.exists():
        return {}
    out = {}
    for row in read_rows(path):
        try:
            out[(row["factor"], float(row["value"]), int(row["seed"]))] = {**row, "value": float(row["value"]),
                                                                          "success": row["success"] == "True"}
        except (KeyError, ValueError):
            continue
    return out


@dataclass
class Limit:
    """A factor's bracket: ``good`` walked, ``bad`` did not (None: the far end walked)."""

    factor: Factor
    good: float
    bad: float | None
    evaluations: list[tuple[float, int, int]] = field(default_factory=list)  # value, walked, runs

    @property
    def reaches_target(self) -> bool:
        return self.factor.reaches(self.good)


def scenario_data(name: str, steps: int | None) -> tuple[str, dict]:
    """The TOML path and data of a scenario, with ``gait.steps`` replaced when given."""
    import tomllib

    path = scenario_file(name, Path.cwd())
    data = tomllib.loads(path.read_text())
    if steps is not None:
        data = with_value(data, "gait.steps", steps)
    build_scenario(str(path), str(path), data)
    return str(path), data


def find_limits(factors: Sequence[Factor], scenario: str, out_dir: Path, batch: Batch, *, seeds: int = 2,
                depth: int = 5, steps: int | None = None) -> tuple[list[Limit], bool]:
    """Bisect every factor; returns the limits and whether Ctrl-C stopped it."""
    path, base = scenario_data(scenario, steps)
    columns = header(["factor", "value"], build_scenario(path, path, base))
    done = _finished(out_dir / LIMITS_FILE)
    results = ResultsFile(out_dir / LIMITS_FILE, columns)
    limits = [Limit(f, good=f.nominal, bad=f.worst) for f in factors]
    counter = 0
    try:
        for round_ in range(depth + 1):
            probes: dict[int, float] = {}
            tasks = []
            for i, lim in enumerate(limits):
                if lim.bad is None:
                    continue
                value = lim.factor.worst if round_ == 0 else lim.factor.midpoint(lim.good, lim.bad)
                probes[i] = value
                for seed in range(seeds if lim.factor.noisy else 1):
                    data = with_value(with_value(base, lim.factor.key, value), "sim.seed", seed)
                    tasks.append((counter, {"factor": lim.factor.name, "value": value}, seed, path, data))
                    counter += 1
            if not tasks:
                break
            rows = [done[k] for t in tasks if (k := (t[1]["factor"], t[1]["value"], t[2])) in done]
            todo = [t for t in tasks if (t[1]["factor"], t[1]["value"], t[2]) not in done]
            new, interrupted = batch(todo) if todo else ([], False)
            for row in new:
                results.write(row)
            rows += new
            if interrupted:
                return limits, True
            for i, value in probes.items():
                mine = [r for r in rows if r["factor"] == limits[i].factor.name and r["value"] == value]
                walked = sum(bool(r.get("success")) for r in mine)
                limits[i].evaluations.append((value, walked, len(mine)))
                if walked == len(mine) == (seeds if limits[i].factor.noisy else 1):
                    limits[i].good = value
                    if round_ == 0:
                        limits[i].bad = None
                else:
                    limits[i].bad = value
    finally:
        results.close()
    return limits, False
