"""``sweep.md``: success rates with 95 % Wilson score intervals, overall and per parameter bin,
and one plot per varied parameter (``success_<key>.png``: success rate against the value).

A run succeeds when it raised no error, did not fall and completed every planned step
(``success`` in results.csv). Grid and choice keys are binned by value; uniform and normal
keys into ``NUMERIC_BINS`` equal-width bins over the values drawn.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from pathlib import Path

from compliant_walk.experiments.sweep.config import Distribution, SweepConfig

Z95 = 1.959963984540054  # two-sided 95 % normal quantile
NUMERIC_BINS = 5
REPORT_FILE = "sweep.md"


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion; (0, 1) when ``n`` is 0."""
    if n <= 0:
        return 0.0, 1.0
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def _ok(row: dict) -> bool:
    return str(row.get("success")).lower() == "true"


def _number(text: str) -> float | None:
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def bins(rows: Sequence[dict], key: str, kind: Distribution) -> list[tuple[str, float | None, list[dict]]]:
    """(label, plot position or None, rows) per bin of ``key``."""
    if kind in (Distribution.GRID, Distribution.CHOICE):
        groups: dict[str, list[dict]] = {}
        for row in rows:
            groups.setdefault(str(row.get(key)), []).append(row)
        items = sorted(groups.items(), key=lambda kv: (_number(kv[0]) is None, _number(kv[0]) or 0.0, kv[0]))
        return [(label, _number(label), group) for label, group in items]
    values = [(v, row) for row in rows if (v := _number(row.get(key))) is not None]
    if not values:
        return []
    lo, hi = min(v for v, _ in values), max(v for v, _ in values)
    count = NUMERIC_BINS if hi > lo else 1
    width = (hi - lo) / count if hi > lo else 1.0
    out = []
    for i in range(count):
        a, b = lo + i * width, lo + (i + 1) * width
        group = [row for v, row in values if (a <= v < b) or (i == count - 1 and v == b)]
        if group:
            out.append((f"[{a:.4g}, {b:.4g}]" if hi > lo else f"{a:.4g}", 0.5 * (a + b), group))
    return out


def _rate_cells(group: Sequence[dict]) -> str:
    n = len(group)
    k = sum(_ok(r) for r in group)
    lo, hi = wilson_interval(k, n)
    return f"{k}/{n} | {k / n:.0%} | {lo:.0%}-{hi:.0%}" if n else "0/0 | n/a | n/a"


def _plot(path: Path, key: str, groups: list[tuple[str, float | None, list[dict]]]) -> bool:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    numeric = all(x is not None for _, x, _ in groups)
    xs = [x if numeric else i for i, (_, x, _) in enumerate(groups)]
    rates, errs_lo, errs_hi = [], [], []
    for _, _, group in groups:
        k, n = sum(_ok(r) for r in group), len(group)
        lo, hi = wilson_interval(k, n)
        rates.append(k / n)
        errs_lo.append(max(0.0, k / n - lo))  # rounding can put the bound a hair inside the rate
        errs_hi.append(max(0.0, hi - k / n))
    fig, ax = plt.subplots(figsize=(5.5, 3.5), dpi=110)
    ax.errorbar(xs, rates, yerr=[errs_lo, errs_hi], fmt="o-", capsize=4)
    for x, rate, (_, _, group) in zip(xs, rates, groups, strict=True):
        ax.annotate(f"{sum(_ok(r) for r in group)}/{len(group)}", (x, rate), textcoords="offset points",
                    xytext=(0, 6), ha="center", fontsize=7)
    if not numeric:
        ax.set_xticks(xs, [label for label, _, _ in groups])
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel(key)
    ax.set_ylabel("success rate (95 % Wilson)")
    ax.set_title(f"success against {key}")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return True


def plot_name(key: str) -> str:
    return "success_" + re.sub(r"[^A-Za-z0-9_.-]+", "_", key) + ".png"


def write_report(out_dir: Path, config: SweepConfig, rows: Sequence[dict], *, planned: int,
                 interrupted: bool = False, plots: bool = True) -> Path:
    """Write ``out_dir/sweep.md`` (and the plots) from the rows of results.csv; return its path."""
    n = len(rows)
    k = sum(_ok(r) for r in rows)
    errors = sum(bool(r.get("error")) for r in rows)
    lo, hi = wilson_interval(k, n)
    lines = [f"# Sweep: {Path(config.source).name}", "",
             f"Base scenario `{config.scenario_ref}`, {planned} runs planned, {n} finished"
             + (" (interrupted; `--resume` continues it)" if interrupted else "") + f", seed {config.seed}.",
             "A run succeeds when it raised no error, did not fall and completed every planned step.", "",
             f"**Success: {k}/{n}" + (f" = {k / n:.1%}, 95 % Wilson interval {lo:.1%}-{hi:.1%}**" if n else "**")
             + f"; runs that raised an error: {errors}.", ""]
    if config.vary:
        lines += ["| key | distribution |", "|---|---|"]
        lines += [f"| `{v.key}` | {v.kind.value} {list(v.values)} |" for v in config.vary]
        lines.append("")
    for vary in config.vary:
        groups = bins(rows, vary.key, vary.kind)
        lines += [f"## {vary.key}", "", "| bin | succeeded | rate | 95 % Wilson |", "|---|---|---|---|"]
        lines += [f"| {label} | {_rate_cells(group)} |" for label, _, group in groups]
        lines.append("")
        if plots and groups:
            name = plot_name(vary.key)
            try:
                _plot(out_dir / name, vary.key, groups)
                lines += [f"![success against {name[len('success_'):-4]}]({name})", ""]
            except Exception as err:  # a plot that fails loses the plot, never the report
                lines += [f"(plot skipped: {type(err).__name__}: {err})", ""]
    failed = [r for r in rows if r.get("error")][:10]
    if failed:
        lines += ["## Errors (first 10)", ""] + [f"- run {r.get('run')}: {r.get('error')}" for r in failed] + [""]
    path = out_dir / REPORT_FILE
    path.write_text("\n".join(lines))
    return path
