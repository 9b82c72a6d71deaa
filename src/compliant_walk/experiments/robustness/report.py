"""``robustness.md``: the single-factor limits against their targets, the randomised success
rates with 95 % Wilson intervals against the 95 % target, and two plots."""

from __future__ import annotations

import textwrap
from pathlib import Path

from compliant_walk.experiments.robustness.limits import Limit
from compliant_walk.experiments.sweep.report import wilson_interval
from compliant_walk.experiments.sweep.results import RESULTS_FILE, read_rows

SUCCESS_TARGET = 0.95
REPORT_FILE = "robustness.md"


def _fmt(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.4g}"


def success_counts(out_dir: Path) -> tuple[int, int]:
    """(successes, runs) in ``out_dir/results.csv``."""
    path = out_dir / RESULTS_FILE
    rows = read_rows(path) if path.exists() else []
    return sum(r.get("success") == "True" for r in rows), len(rows)


def limit_rows(limits: list[Limit]) -> list[str]:
    lines = ["| factor | key | target | limit found (walks) | first failing | meets target | probes (walked/runs) |",
             "|---|---|---|---|---|---|---|"]
    for lim in limits:
        f = lim.factor
        probes = ", ".join(f"{v:.4g}: {w}/{n}" for v, w, n in lim.evaluations)
        bad = "none up to the far end" if lim.bad is None else _fmt(lim.bad)
        lines.append(f"| {f.name} | `{f.key}` | {_fmt(f.target)} {f.unit} | {_fmt(lim.good)} {f.unit} | {bad} | "
                     f"{'yes' if lim.reaches_target else 'no'} | {probes} |")
    return lines


def _plots(out_dir: Path, limits: list[Limit], rates: list[tuple[str, int, int]], title: str) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    names = []
    if limits:
        fig, ax = plt.subplots(figsize=(7, 3.6), dpi=110)
        labels, fractions = [], []
        for lim in limits:
            f = lim.factor
            if f.geometric:
                frac = np.log(lim.good / f.nominal) / np.log(f.target / f.nominal)
            else:
                frac = (lim.good - f.nominal) / (f.target - f.nominal)
            labels.append(f.name)
            fractions.append(float(frac))
        ax.barh(labels, fractions, color=["tab:green" if x >= 1 else "tab:red" for x in fractions])
        ax.axvline(1.0, color="k", ls="--", lw=1, label="target")
        ax.set_xlabel("limit found / target (from the ideal plant; log scale for bandwidth)")
        ax.invert_yaxis()
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out_dir / "robustness_limits.png")
        plt.close(fig)
        names.append("robustness_limits.png")
    if rates:
        fig, ax = plt.subplots(figsize=(6, 3.4), dpi=110)
        xs = np.arange(len(rates))
        ps = [k / n if n else 0.0 for _, k, n in rates]
        cis = [wilson_interval(k, n) for _, k, n in rates]
        ax.errorbar(xs, ps, yerr=[[max(0.0, p - lo) for p, (lo, _) in zip(ps, cis, strict=True)],
                                  [max(0.0, hi - p) for p, (_, hi) in zip(ps, cis, strict=True)]], fmt="o", capsize=5)
        ax.axhline(SUCCESS_TARGET, color="k", ls="--", lw=1, label="target 95 %")
        ax.set_xticks(xs, [name for name, _, _ in rates])
        ax.set_ylim(-0.05, 1.05)
        ax.set_ylabel("success rate (95 % Wilson)")
        ax.set_title(textwrap.fill(title, 100), fontsize=8)  # a set's title runs longer than the axes
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out_dir / "robustness_success.png")
        plt.close(fig)
        names.append("robustness_success.png")
    return names


def told_text(opts) -> str:
    """What the controller is told in every run (suite.told_keys), as a sentence ('' if nothing)."""
    from compliant_walk.experiments.robustness.suite import told_keys

    told = told_keys(opts)
    if not told:
        return " The controller is told no actuator (the ideal one)." if opts.random_set.told else ""
    return " The controller is told " + ", ".join(f"`{k}` = {v:g}" for k, v in told) + "."


def write_report(opts, limits: list[Limit], outcomes, missing, interrupted: bool) -> Path:
    """Write ``opts.out_dir/robustness.md`` and its plots; return its path."""
    out = opts.out_dir
    steps = "each scenario's own steps" if opts.steps is None else f"{opts.steps} steps"
    rset = opts.random_set
    lines = ["# Robustness", ""]
    if interrupted:
        lines += ["**Interrupted**: the tables cover what ran.", ""]
    if rset.limits:
        lines += [f"Single-factor limits on `{opts.limit_scenario}` ({steps}): bisection between the ideal plant "
                  f"and the factor's far end, {opts.depth} halvings; a value walks when its run completes every step "
                  f"without a fall or error (for the noise factors: all {opts.limit_seeds} runs, noise seeds 0, 1, "
                  "...). Every run is a row of `limits.csv`.", ""] + limit_rows(limits)
        if missing:
            lines += ["", "Not measured (this build's `[plant]` has no such key): "
                      + ", ".join(f"{f.name} (`{f.key}`)" for f in missing) + "."]
        lines.append("")
    rates = []
    draws = ", ".join(f"`{d.key}` {d.lo:g} to {d.hi:g}" + (" (log)" if d.law.value == "loguniform" else "")
                      for d in rset.vary().values()) if rset.name != "half" else ""
    lines += [f"## Randomised runs, set `{rset.name}` ({opts.runs} per scenario, {steps})", "",
              f"{rset.title[0].upper()}{rset.title[1:]}: the sweep files are `<scenario>.sweep.toml`, each sweep's "
              "rows and report in `<scenario>/`." + (f" Ranges: {draws}." if draws else "") + told_text(opts), "",
              "| scenario | succeeded | rate | 95 % Wilson | meets 95 % |", "|---|---|---|---|---|"]
    for outcome in outcomes:
        name = outcome.out_dir.name
        k, n = success_counts(outcome.out_dir)
        lo, hi = wilson_interval(k, n)
        rates.append((name, k, n))
        rate = f"{k / n:.1%}" if n else "n/a"
        lines.append(f"| [{name}]({name}/sweep.md) | {k}/{n} | {rate} | {lo:.1%}-{hi:.1%} | "
                     f"{'yes' if n and k / n >= SUCCESS_TARGET else 'no'} |")
    lines.append("")
    for name in _plots(out, limits, rates, rset.title):
        lines += [f"![{name[:-4]}]({name})", ""]
    path = out / REPORT_FILE
    path.write_text("\n".join(lines))
    return path
