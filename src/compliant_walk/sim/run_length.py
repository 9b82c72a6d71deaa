"""How long a run may last, and what its log will need.

One limit holds for the simulated time of every run, whether ``sim.duration`` sets it or
the gait plan does: :data:`MAX_RUN_S` (``sim.duration``'s range ends there too). The log
grows as rows arrive (``RunLog``), so memory follows what ran; a run longer than
:data:`LONG_RUN_S` is worth a warning with what its whole log would take.
"""

from __future__ import annotations

from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.controller.planning.gait_sequencer import MAX_WAIT_S, SETTLE_S, plan_duration_s
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios.schema import MAX_RUN_S
from compliant_walk.sim.run_log import DCM_FIELDS, ROW_FIELDS, TERRAIN_FIELDS, row_bytes

LONG_RUN_S = 3600.0  # runs longer than this get a warning with their log's size [s]
BOARD_ROW_BYTES = 8  # board_angle_deg, float64, on a rocker


def run_duration_s(scenario) -> float:
    """Longest simulated time of a scenario [s]: ``sim.duration``, or the gait plan's length
    plus the most the quasi-dynamic gait may wait for its CoM: at the end of each double
    support, and through a transfer longer than the double support, plus the most a static
    swing may reach down for the ground (``touchdown.reach_down_m``: a single support a step; a walk ends earlier,
    once it has stood ``SETTLE_S`` in its final stance)."""
    if scenario.sim.duration:
        return scenario.sim.duration
    gait, wait = scenario.gait, 0.0
    if gait.mode is GaitMode.QUASI_DYNAMIC:
        transfer = max(0.0, scenario.controller.com_plan.quasi_dynamic_transfer_s - gait.double_support_s)
        wait = (MAX_WAIT_S + transfer) * gait.steps
    if gait.mode is not GaitMode.DYNAMIC and scenario.controller.touchdown.reach_down_m > 0.0:
        wait += gait.single_support_s * gait.steps
    return plan_duration_s(scenario.gait, SETTLE_S) + wait


def check_run_length(scenario) -> float:
    """The run's longest simulated time [s]; a ConfigError naming ``gait.steps`` if the plan
    runs past :data:`MAX_RUN_S` (``sim.duration`` is range-checked against it already)."""
    duration = run_duration_s(scenario)
    if duration > MAX_RUN_S:
        per_step = (duration - run_duration_s(scenario.with_steps(0))) / max(scenario.gait.steps, 1)
        most = int((MAX_RUN_S - run_duration_s(scenario.with_steps(0))) // per_step) if per_step > 0 else 0
        raise ConfigError(f"{scenario.gait.steps} steps take up to {duration:.0f} s, longer than a run may last "
                          f"({MAX_RUN_S:.0f} s); at this step timing at most {most} steps",
                          key="gait.steps", source=scenario.source)
    return duration


def log_size_mb(scenario, duration_s: float | None = None) -> float:
    """Memory the whole log of a run of ``duration_s`` (default: its longest) needs [MB]."""
    duration_s = run_duration_s(scenario) if duration_s is None else duration_s
    per_row = row_bytes(ROW_FIELDS)
    if not scenario.terrain.is_flat:
        per_row += row_bytes(TERRAIN_FIELDS) + (BOARD_ROW_BYTES if scenario.terrain.type == "rocker" else 0)
    if scenario.gait.mode is GaitMode.DYNAMIC:
        per_row += row_bytes(DCM_FIELDS)
    return duration_s / scenario.sim.control_period * per_row / 1e6


def long_run_warning(scenario, duration_s: float) -> str | None:
    """One line for a run longer than :data:`LONG_RUN_S`, else None."""
    if duration_s <= LONG_RUN_S:
        return None
    return (f"warning: this run may simulate {duration_s:.0f} s ({duration_s / 3600:.1f} h); its log grows "
            f"to about {log_size_mb(scenario, duration_s):.0f} MB in memory if it runs to the end")
