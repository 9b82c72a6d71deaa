"""What a tuning writes: the tuned scenario files, ``tune.md`` (before / after) and ``tune.png``.

``tuned-<scenario>.toml``: each scenario of the suite as its file has it (a ``--steps`` of
the tuning is not kept), with the best gains in ``[controller]`` and ``-tuned`` added to its
name. The best gain set is the one of lowest score among all scored evaluations, the
suite's own gains included: a tuning that finds nothing better says so and writes the gains
unchanged.
"""

from __future__ import annotations

from pathlib import Path

from compliant_walk.experiments.tune.objective import Objective
from compliant_walk.experiments.tune.search import Evaluation, Member, TuneOutcome, data_with
from compliant_walk.experiments.tune.toml_text import toml_text

REPORT_FILE, PLOT_FILE = "tune.md", "tune.png"


def tuned_file(member: Member) -> str:
    return f"tuned-{member.name}.toml"


def write_tuned(outcome: TuneOutcome, out_dir: Path) -> list[Path]:
    """The tuned scenario files; none before anything was scored."""
    best, before = outcome.best, outcome.evaluations[0].cost if outcome.evaluations else None
    if best is None:
        return []
    paths = []
    for member in outcome.suite:
        data = data_with(member, best.gains, original=True)  # without --steps
        data["name"] = f"{member.name}-tuned"
        description = data.get("description", "")
        data["description"] = f"{description} (gains from compliant-walk tune)".strip()
        header = (f"{member.name} with gains tuned by `compliant-walk tune` (evaluation {best.number}, "
                  f"score {best.cost:.4g}; the file's own gains scored {_fmt(before, digits=4)}).\n"
                  f"From {member.path}; see tune.md beside this file.")
        path = Path(out_dir) / tuned_file(member)
        path.write_text(toml_text(data, header))
        paths.append(path)
    return paths


def _fmt(value, scale: float = 1.0, digits: int = 3) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    return f"{value * scale:.{digits}g}"


def _run_rows(outcome: TuneOutcome, evaluation: Evaluation, label: str) -> list[str]:
    rows = []
    for member in outcome.suite:
        r = outcome.log.get(evaluation.number, member.name)
        if r is None:
            continue
        steps = f"{r.get('steps_completed')}/{r.get('steps_planned')}"
        rows.append(f"| {member.name} | {label} | {_fmt(r.get('fell'))} | {steps} | {_fmt(r.get('com_error_rms'), 1e3)} | "
                    f"{_fmt(r.get('torque_jump_max'))} | {_fmt(r.get('foot_slip_max'), 1e3)} | {r['cost']:.4g} |")
    return rows


def write_report(outcome: TuneOutcome, out_dir: Path, objective: Objective, budget: int, seed: int) -> Path:
    """tune.md: the gains before and after, each scenario's runs before and after, the score."""
    best, before = outcome.best, outcome.evaluations[0] if outcome.evaluations else None
    scored = outcome.scored
    lines = ["# Gains tuned by `compliant-walk tune`", "",
             f"Suite: {', '.join(m.name for m in outcome.suite)}. CMA-ES, seed {seed}, budget {budget} candidate gain "
             f"sets; {len(scored)} evaluations scored (the suite's own gains among them), {outcome.ran} runs now."]
    if outcome.interrupted:
        lines.append("Interrupted: this covers what ran; `--resume` with the same `--out` continues.")
    if outcome.errors:
        lines.append(f"{outcome.errors} runs raised an error (scored as falls; their rows in evaluations.jsonl say why).")
    lines += ["", "Score of a gain set: the mean over the suite of each run's cost, lower is better. A run that falls, "
              f"raises an error or misses planned steps costs {objective.fall_cost:g} and up to a tenth more for the "
              f"steps it missed; a walking run costs RMS CoM error / {objective.com_error_scale_m * 1e3:g} mm + largest "
              f"torque jump / {objective.torque_jump_scale_nm:g} N m + largest foot slip / "
              f"{objective.slip_scale_m * 1e3:g} mm, each term at most {objective.term_cap:g}.", ""]
    if best is None or before is None or before.cost is None:
        lines.append("Nothing was scored yet.")
        return _write(out_dir, lines)
    verdict = ("no candidate scored below the suite's own gains: the tuned files keep them" if best.number == 0
               else f"best: evaluation {best.number} (generation {best.generation}), score {best.cost:.4g} against "
                    f"{before.cost:.4g} before")
    lines += [f"Result: {verdict}.", "", "| gain | bounds | search | before | after |", "|---|---|---|---|---|"]
    for gain in outcome.gains:
        lines.append(f"| {gain.key} | [{gain.lo:.4g}, {gain.hi:.4g}] | {'log' if gain.log else 'linear'} | "
                     f"{before.gains[gain.key]:.4g} | {best.gains[gain.key]:.4g} |")
    lines += ["", "| scenario | gains | fell | steps | CoM error RMS [mm] | torque jump max [N m] | foot slip max [mm] | cost |",
              "|---|---|---|---|---|---|---|---|"]
    lines += _run_rows(outcome, before, "before") + _run_rows(outcome, best, "after")
    lines += ["", f"Tuned scenario files: {', '.join(tuned_file(m) for m in outcome.suite)}. "
              f"Progress: {PLOT_FILE}. Every run: evaluations.jsonl."]
    return _write(out_dir, lines)


def _write(out_dir: Path, lines: list[str]) -> Path:
    path = Path(out_dir) / REPORT_FILE
    path.write_text("\n".join(lines) + "\n")
    return path


def write_plot(outcome: TuneOutcome, out_dir: Path) -> Path | None:
    """tune.png: each evaluation's score and the best so far, against the evaluation number."""
    scored = sorted(outcome.scored, key=lambda e: e.number)
    if not scored:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    numbers = [e.number for e in scored]
    costs = [max(e.cost, 1e-3) for e in scored]
    best, running = [], float("inf")
    for cost in costs:
        running = min(running, cost)
        best.append(running)
    fig, ax = plt.subplots(figsize=(7.0, 4.0), dpi=110)
    ax.scatter(numbers, costs, s=14, color="tab:blue", label="evaluation")
    ax.step(numbers, best, where="post", color="tab:red", label="best so far")
    ax.axhline(costs[0], color="grey", linestyle="--", linewidth=1.0, label="suite's own gains")
    ax.set_yscale("log")
    ax.set_xlabel("evaluation (0: the suite's own gains)")
    ax.set_ylabel("score (lower is better; a fall >= 1000)")
    ax.set_title(f"compliant-walk tune: {', '.join(m.name for m in outcome.suite)}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    path = Path(out_dir) / PLOT_FILE
    fig.savefig(path)
    plt.close(fig)
    return path
