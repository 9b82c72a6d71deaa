"""The score of a candidate gain set: the mean over the suite of each run's cost (lower is better).

A run that falls, raises an error or does not complete its planned steps costs
``fall_cost`` plus up to a tenth of it for the share of steps it did not complete; that is
more than any walking run can cost, so a fall dominates. A run that walks costs the sum of
three terms, each a metric of its summary over a scale, capped at ``term_cap``: the RMS
CoM error (``com_error_rms`` over ``com_error_scale_m``), the largest torque jump between
two cycles (``torque_jump_max`` over ``torque_jump_scale_nm``) and the largest foot slip
(``foot_slip_max`` over ``slip_scale_m``). A missing metric costs the cap.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Objective:
    """Weights of the cost of one run; see the module docstring."""

    fall_cost: float = 1000.0
    com_error_scale_m: float = 0.01      # 1 cm of RMS CoM error costs 1
    torque_jump_scale_nm: float = 10.0   # a 10 N m jump between two 2 ms cycles costs 1
    slip_scale_m: float = 0.005          # 5 mm of foot slip costs 1
    term_cap: float = 100.0              # each term at most this: three terms stay below fall_cost

    def terms(self) -> tuple[tuple[str, float], ...]:
        """(summary field, scale) of the walking run's three terms."""
        return (("com_error_rms", self.com_error_scale_m), ("torque_jump_max", self.torque_jump_scale_nm),
                ("foot_slip_max", self.slip_scale_m))


DEFAULT = Objective()


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        return None
    return float(value)


def walked(row: Mapping[str, Any]) -> bool:
    """No error, no fall, every planned step completed."""
    planned = int(row.get("steps_planned") or 0)
    return not row.get("error") and row.get("fell") is False and int(row.get("steps_completed") or 0) >= planned


def run_cost(row: Mapping[str, Any], objective: Objective = DEFAULT) -> float:
    """The cost of one run from its summary fields (``fell``, ``steps_completed``, ``steps_planned``,
    ``error`` and the three metrics)."""
    if not walked(row):
        planned = int(row.get("steps_planned") or 0)
        missed = 1.0 - min(int(row.get("steps_completed") or 0) / planned, 1.0) if planned else 1.0
        return objective.fall_cost * (1.0 + 0.1 * missed)
    total = 0.0
    for name, scale in objective.terms():
        value = _number(row.get(name))
        total += objective.term_cap if value is None else min(value / scale, objective.term_cap)
    return total


def candidate_cost(costs: Sequence[float]) -> float:
    """A candidate's score: the mean of its runs' costs."""
    return float(sum(costs) / len(costs))
