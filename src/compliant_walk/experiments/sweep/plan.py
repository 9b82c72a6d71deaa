"""The runs of a sweep: every grid point crossed with ``runs`` random draws, each with its seed.

The plan depends only on the sweep file, so a resumed sweep plans the same runs with the
same values and seeds and skips those already in ``results.csv``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from compliant_walk.experiments.sweep.config import Distribution, SweepConfig, Vary, with_value

SEED_KEY = "sim.seed"


@dataclass(frozen=True)
class RunSpec:
    """One run: its index in the plan, the value of every varied key, and the simulation seed."""

    index: int
    params: dict
    seed: int


def _draw(vary: Vary, rng: np.random.Generator) -> float | int | str | bool:
    if vary.kind is Distribution.UNIFORM:
        return float(rng.uniform(*vary.values))
    if vary.kind is Distribution.LOGUNIFORM:
        return float(np.exp(rng.uniform(np.log(vary.values[0]), np.log(vary.values[1]))))
    if vary.kind is Distribution.NORMAL:
        value = float(rng.normal(*vary.values))
        lo = -np.inf if vary.lo is None else vary.lo
        hi = np.inf if vary.hi is None else vary.hi
        return float(np.clip(value, lo, hi))
    return vary.values[int(rng.integers(len(vary.values)))]


def plan_runs(config: SweepConfig) -> list[RunSpec]:
    """Every run of the sweep, in a fixed order: grid points, then draws within each."""
    rng = np.random.default_rng(config.seed)
    grid = config.grid_keys
    random_keys = config.random_keys
    draws = config.runs if random_keys else 1
    runs: list[RunSpec] = []
    for point in itertools.product(*(g.values for g in grid)):
        for _ in range(draws):
            params = {g.key: value for g, value in zip(grid, point, strict=True)}
            params.update({v.key: _draw(v, rng) for v in random_keys})
            seed = int(rng.integers(2**32))
            if SEED_KEY in params:
                seed = int(params[SEED_KEY])
            runs.append(RunSpec(index=len(runs), params=params, seed=seed))
    return runs


def run_data(config: SweepConfig, run: RunSpec) -> dict:
    """The scenario data (TOML as a dict) of one run: the base with its values and seed set."""
    data = config.base
    for key, value in run.params.items():
        data = with_value(data, key, value)
    return with_value(data, SEED_KEY, run.seed)
