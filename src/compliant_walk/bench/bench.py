"""Benchmark of the closed loop: controller cost per cycle and per block, against the
plant's own physics step measured in the same run (these machines are noisy, so ratios
to a same-run reference are what compare across machines).

    compliant-walk bench [SCENARIO] [--json FILE]
"""

from __future__ import annotations

import os
import platform
import time
from typing import Any

import numpy as np

from compliant_walk.bench.host import combined, host_lines, measure_host
from compliant_walk.bench.solvers import compare_solvers, recorder
from compliant_walk.bench.tail import closed_loop_tail, loop_tail_lines, replayed_tail, tail_lines
from compliant_walk.bench.tsid_peer import measure_peer_cost
from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.interface.enums import Support
from compliant_walk.robot import load_robot_model
from compliant_walk.robot.adapter import robot_names
from compliant_walk.scenarios.transforms import without_smooth_allocation
from compliant_walk.sim.closed_loop import pause_collector, resume_collector, simulate

P99_BUDGET = "ratio controller p99 / mj_step <= 4"
LOOP_P99_BUDGET = "ratio closed-loop p99, least of 3 runs / mj_step <= 4"
# (name, key path in the benchmark dict, limit, "<=" or ">="): reported as met or not
BUDGETS = (
    ("controller median <= 100 us (foundation)", ("controller_us", "median"), 100.0, "<="),
    ("real-time factor >= 10 (foundation)", ("real_time_factor",), 10.0, ">="),
    ("controller median <= 40 us", ("controller_us", "median"), 40.0, "<="),
    ("controller max <= 1000 us", ("controller_us", "max"), 1000.0, "<="),
    ("ratio controller / mj_step <= 3", ("ratio_controller_to_mj_step",), 3.0, "<="),
    ("real-time factor >= 25", ("real_time_factor",), 25.0, ">="),
    ("torque jump <= 5 % of the largest torque", ("torque_jump_fraction",), 0.05, "<="),
    ("force-distribution failures == 0", ("solver", "failures"), 0, "<="),
    ("controller <= 0.5 x the TSID peer's cost", ("ratio_controller_to_peer",), 0.5, "<="),
    # the cost budgets the controller is held to
    ("ratio controller / mj_step <= 2.2", ("ratio_controller_to_mj_step",), 2.2, "<="),
    ("controller <= 0.35 x the TSID peer's cost", ("ratio_controller_to_peer",), 0.35, "<="),
    (P99_BUDGET, ("ratio_p99_to_mj_step",), 4.0, "<="),
    # the same p99 with the host's interruptions left out (the per-cycle minimum of identical runs)
    (LOOP_P99_BUDGET, ("loop_tail", "ratio_least_p99_to_mj_step"), 4.0, "<="),
)
LOOP_RUNS = 3  # identical timed runs of the closed loop, for its own tail


def _stats(values: np.ndarray) -> dict[str, float]:
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return {"median": float("nan"), "p99": float("nan"), "max": float("nan")}
    return {"median": float(np.median(values)), "p99": float(np.percentile(values, 99)), "max": float(values.max())}


def by_phase(log) -> dict[str, dict[str, float]]:
    """The controller's cost per cycle [us] in double and in single support, and in the first
    cycle of each phase (where a phase's set-up runs: planning, a swing's lift-off)."""
    times = np.asarray(log["controller_time_us"], dtype=float)
    support = np.asarray(log["support"])
    first = np.r_[True, support[1:] != support[:-1]] if support.size else np.zeros(0, bool)
    return {"double_support": _stats(times[support == Support.DOUBLE]),
            "single_support": _stats(times[support != Support.DOUBLE]),
            "first_cycle_of_phase": _stats(times[first])}


def machine() -> dict[str, Any]:
    """CPU model, cores, Python and numpy's BLAS."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    blas = "unknown"
    try:
        config = np.show_config(mode="dicts")
        blas = config.get("Build Dependencies", {}).get("blas", {}).get("name", "unknown")
    except Exception:  # older numpy: no dict mode
        pass
    import mujoco
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(), "numpy": np.__version__,
            "numpy_blas": blas, "mujoco": mujoco.__version__, "platform": platform.platform()}


def _jump(log) -> float | None:
    tau = log["tau_desired"]
    return float(np.abs(np.diff(tau, axis=0)).max()) if len(tau) > 1 else None


def _recording(readings: list):
    """on_controller hook: keep every sensor reading the controller is given (its observer hook)."""
    def hook(controller) -> None:
        controller.add_observer(lambda reading, torques: readings.append(reading))
    return hook


class _Replay:
    """A fresh controller stepped through a run's readings, each cycle timed; ``up_to(row)``
    advances it to that row (called between the peer's timed cycles)."""

    def __init__(self, scenario, readings: list):
        self.controller = CompliantWalkController(scenario.gait, scenario.controller,
                                                  model=load_robot_model(scenario.robot),
                                                  control_period_s=scenario.sim.control_period,
                                                  robot=robot_names(scenario.robot))  # as the closed loop builds it
        self.readings, self.next, self.times_us = readings, 0, []

    def up_to(self, row: int) -> None:
        clock, step = time.perf_counter_ns, self.controller.step
        for reading in self.readings[self.next:row + 1]:
            t0 = clock()
            step(reading)
            self.times_us.append((clock() - t0) * 1e-3)
        self.next = max(self.next, row + 1)


def run_benchmark(scenario, *, solvers: bool = True) -> dict[str, Any]:
    """Simulate ``scenario`` and measure every cycle (the host's interruptions measured before
    and after, the same run timed ``LOOP_RUNS - 1`` times more for the loop's own tail); then,
    in a run with smooth allocation off, record the force-distribution problems and compare
    solvers on them; then replay the run's readings beside the TSID peer and alone."""
    host_before = measure_host()
    result = simulate(scenario)
    host = combined(host_before, measure_host())
    log = result.log
    repeats = [simulate(scenario).log for _ in range(LOOP_RUNS - 1)]
    blocks = [str(b) for b in log["controller_blocks"]]
    block_us = np.asarray(log["controller_block_us"], dtype=float)
    controller = _stats(log["controller_time_us"])
    mj_step_tail = _stats(log["physics_step_us"])  # the log's float32 times, their median taken in float64
    mj_step = mj_step_tail["median"]
    out: dict[str, Any] = {
        "scenario": scenario.name,
        "cycles": int(len(log["time"])),
        "sim_time_s": result.sim_time,
        "fell": result.fell,
        "controller_us": controller,
        "controller_blocks_us": {name: _stats(block_us[:, i]) for i, name in enumerate(blocks)},
        "mj_step_us": mj_step,
        "mj_step_tail_us": mj_step_tail,
        "ratio_controller_to_mj_step": controller["median"] / mj_step if mj_step > 0 else None,
        "ratio_p99_to_mj_step": controller["p99"] / mj_step if mj_step > 0 else None,
        "controller_by_phase_us": by_phase(log),
        "real_time_factor": result.sim_time / result.wall_time_s if result.wall_time_s > 0 else None,
        "torque_jump_max": _jump(log),
        "torque_max": float(np.abs(log["tau_desired"]).max()),
        "machine": machine(),
        "host": host.summary(controller["median"]),
        "loop_tail": closed_loop_tail([x["controller_time_us"] for x in (log, *repeats)],
                                      [x["physics_step_us"] for x in (log, *repeats)]),
    }
    identical = all(np.array_equal(x["tau_desired"], log["tau_desired"]) for x in repeats)
    out["loop_tail"]["identical_runs"] = identical
    if not identical:  # cycle k is not the same computation in each run: no per-cycle minimum to take
        out["loop_tail"]["ratio_least_p99_to_mj_step"] = None
    out["torque_jump_fraction"] = out["torque_jump_max"] / out["torque_max"] if out["torque_max"] else None
    problems: list = []
    rough = simulate(without_smooth_allocation(scenario),
                     on_controller=lambda c: c.use_force_distribution(recorder(problems)) if solvers else None)
    out["torque_jump_max_without_smooth_allocation"] = _jump(rough.log)
    readings: list = []
    simulate(scenario, on_controller=_recording(readings))  # the same run again (deterministic), untimed
    replay = _Replay(scenario, readings)
    collector = pause_collector()  # as in the closed loop: no collection inside a timed call
    try:
        out["solver"] = compare_solvers(problems) if solvers else {"skipped": True, "failures": 0}
        out["peer"] = measure_peer_cost(log, between=replay.up_to, robot=scenario.robot)
        out["tail"] = replayed_tail(lambda: _Replay(scenario, readings), len(readings))
    finally:
        resume_collector(collector)
    peer = out["peer"].get("per_cycle_us", {}).get("median") if out["peer"].get("available") else None
    out["controller_replayed_us"] = _stats(np.array(replay.times_us)) if replay.times_us else None
    # both replayed, in the same minutes: the comparison the budget uses
    out["ratio_controller_to_peer"] = (out["controller_replayed_us"]["median"] / peer
                                       if peer and replay.times_us else None)
    out["ratio_controller_in_loop_to_peer"] = controller["median"] / peer if peer else None
    out["budgets"] = {name: _check(out, path, limit, op) for name, path, limit, op in BUDGETS}
    return out


def _check(out: dict[str, Any], path: tuple[str, ...], limit: float, op: str) -> dict[str, Any]:
    value: Any = out
    for key in path:
        value = value.get(key) if isinstance(value, dict) else None
    met = value is not None and (value <= limit if op == "<=" else value >= limit)
    return {"value": value, "limit": limit, "met": bool(met)}


def format_table(bench: dict[str, Any]) -> str:
    """The benchmark as a plain-text table (microseconds)."""
    lines = [f"benchmark: {bench['scenario']}, {bench['cycles']} control cycles, {bench['sim_time_s']:.1f} s simulated",
             f"machine:   {bench['machine']['cpu']} ({bench['machine']['cores']} cores), "
             f"Python {bench['machine']['python']}, numpy {bench['machine']['numpy']} ({bench['machine']['numpy_blas']})",
             "", f"{'':24s}{'median':>10s}{'p99':>10s}{'max':>10s}  [us]"]
    c = bench["controller_us"]
    lines.append(f"{'controller (total)':24s}{c['median']:10.1f}{c['p99']:10.1f}{c['max']:10.1f}")
    for name, s in bench["controller_blocks_us"].items():
        lines.append(f"{'  ' + name:24s}{s['median']:10.1f}{s['p99']:10.1f}{s['max']:10.1f}")
    labels = {"double_support": "double support", "single_support": "single support",
              "first_cycle_of_phase": "a phase's first cycle"}
    for name, s in bench["controller_by_phase_us"].items():
        lines.append(f"{'  ' + labels[name]:24s}{s['median']:10.1f}{s['p99']:10.1f}{s['max']:10.1f}")
    lines.append(f"{'mj_step (physics)':24s}{bench['mj_step_us']:10.1f}")
    lines += ["", f"ratio controller / mj_step (medians): {bench['ratio_controller_to_mj_step']:.2f}",
              f"ratio controller p99 / mj_step:       {bench['ratio_p99_to_mj_step']:.2f}",
              f"real-time factor (closed loop):       {bench['real_time_factor']:.1f}",
              f"largest desired-torque jump:          {bench['torque_jump_max']:.2f} N m per cycle "
              f"({100 * bench['torque_jump_fraction']:.1f} % of the largest torque, {bench['torque_max']:.0f} N m)",
              f"  ... with smooth allocation off:     {bench['torque_jump_max_without_smooth_allocation']:.2f} N m per cycle"]
    solver = bench.get("solver", {})
    if solver.get("problems"):
        lines += ["", f"force distribution, {solver['problems']} recorded vertical QPs:",
                  f"{'':24s}{'median':>10s}{'max':>10s}{'max |f - f_best|':>20s}  [us, us, N]"]
        labels = {"ours": "ours (controller)", "daqp": "daqp (one-shot)"}
        for name in ("ours", "daqp", "quadprog", "proxsuite", "osqp"):
            entry = solver.get(name, {})
            if entry.get("available"):
                lines.append(f"{'  ' + labels.get(name, name):24s}{entry['median_us']:10.1f}{entry['max_us']:10.1f}"
                             f"{entry['max_force_error_n']:20.2e}")
            else:
                lines.append(f"{'  ' + name:24s}  {entry.get('why', 'not run')}")
        if "ours" in solver:
            closed = 100 * solver["ours"]["closed_form_fraction"]
            lines.append(f"  ours: closed form from last cycle's active set for {closed:.1f} %"
                         f" of the {solver['problems_recorded']} problems in order, daqp for the rest")
        lines.append(f"  our solver's failures or iteration caps: {solver['failures']}")
    peer = bench.get("peer", {})
    if peer.get("available"):
        p, ours = peer["per_cycle_us"], bench.get("controller_replayed_us") or {}
        lines += ["", f"peer: {peer.get('what', 'TSID')}",
                  f"{'  TSID per cycle':24s}{p['median']:10.1f}{p['p99']:10.1f}{p['max']:10.1f}  [us] on {peer['cycles']} "
                  "replayed states"]
        if ours:
            lines += [f"{'  ours, replayed':24s}{ours['median']:10.1f}{ours['p99']:10.1f}{ours['max']:10.1f}  [us] every cycle, "
                      "interleaved with the peer's",
                      f"  ours / peer (medians): {bench['ratio_controller_to_peer']:.2f} replayed side by side, "
                      f"{bench['ratio_controller_in_loop_to_peer']:.2f} with ours timed in the closed loop"]
    else:
        lines += ["", f"peer: not measured: {peer.get('why', 'unknown')}"]
    lines += tail_lines(bench.get("tail"))
    lines += loop_tail_lines(bench.get("loop_tail"))
    lines += host_lines(bench.get("host"), bench.get("mj_step_tail_us"))
    lines += ["", "budgets:"]
    for name, b in bench["budgets"].items():
        if b["value"] is None:
            lines.append(f"  [not measured] {name}")
            continue
        value = f"{b['value']:.3g}"
        lines.append(f"  [{'met' if b['met'] else 'NOT met'}] {name} (measured {value}){_why(bench, name, b)}")
    return "\n".join(lines)


def _why(bench: dict[str, Any], name: str, budget: dict[str, Any]) -> str:
    """A missed single-run p99 whose closed loop's own p99 meets the same limit: the host's."""
    own = bench["budgets"].get(LOOP_P99_BUDGET, {})
    if name != P99_BUDGET or budget["met"] or not own.get("met"):
        return ""
    return f": the host's interruptions; the closed loop's own p99 is {own['value']:.3g}"


def _rss_mb() -> float:
    """Resident set size of this process now [MB] (Linux /proc)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


def run_memory_check(scenario, marks_s: tuple[float, ...] = (60.0, 600.0)) -> dict[str, Any]:
    """Resident memory at simulated times ``marks_s`` and the size of the log of a long run.

    The log grows in chunks of 60 s as rows arrive (``sim.run_log.RunLog``), so RSS grows by
    the log's row size per cycle (up to a chunk ahead); ``rss_minus_log_mb`` is everything else and must
    stay flat.
    """
    import io

    from compliant_walk.sim.run_log import ROW_FIELDS

    row_bytes = sum(int(np.prod(shape, dtype=int)) * np.dtype(dt).itemsize for shape, dt in ROW_FIELDS.values())
    rss: dict[str, dict[str, float]] = {"start": {"rss_mb": _rss_mb(), "log_filled_mb": 0.0}}
    pending = list(marks_s)

    def progress(sim_time_s: float, duration_s: float, steps_done: int, steps_total: int) -> None:
        while pending and sim_time_s >= pending[0]:
            filled = sim_time_s / scenario.sim.control_period * row_bytes / 2**20
            rss[f"{pending.pop(0):g} s"] = {"rss_mb": _rss_mb(), "log_filled_mb": filled,
                                           "rss_minus_log_mb": _rss_mb() - filled}

    result = simulate(scenario, progress=progress)
    log_mb = sum(np.asarray(v).nbytes for v in result.log.values()) / 2**20
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **result.log)
    return {"scenario": scenario.name, "sim_time_s": result.sim_time, "wall_time_s": result.wall_time_s,
            "fell": result.fell, "steps_completed": result.steps_completed, "rss_mb": rss,
            "log_in_memory_mb": log_mb, "log_npz_mb": buffer.tell() / 2**20}
