"""The report of ``compliant-walk push-limit --all``: push_limits.json, the table push_limits.md
and the figure push_limits.png (experiments/push_limit.py measures them)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from compliant_walk.experiments.push_limit import PushDirection, PushLimit, PushPhase

Y_TOP = 1.5  # the figure's ratio axis ends here; a larger ratio's bar is cut, its value written above it

def plot_limits(limits: list[PushLimit], path: Path) -> Path:
    """push_limits.png: bars of the ratio (largest survived / bound) per phase and direction
    (no bar where the bound is 0: the capture point already outside the support; a bar above
    Y_TOP cut there, its value written on it; a marker where a smaller push fell)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(max(8.0, 1.3 * len(PushPhase)), 3.8), dpi=110)
    phases = [p for p in PushPhase if any(lim.phase is p for lim in limits)]
    width = 0.8 / len(PushDirection)
    marked = False
    for j, direction in enumerate(PushDirection):
        ratios = [next((lim.ratio or 0.0 for lim in limits if lim.phase is p and lim.direction is direction), 0.0)
                  for p in phases]
        x = np.arange(len(phases)) + (j - 1.5) * width
        ax.bar(x, np.minimum(ratios, Y_TOP), width, label=direction.value)
        for k, ratio in enumerate(ratios):  # a bar cut at the top: its value above it
            if ratio > Y_TOP:
                ax.text(x[k], Y_TOP, f"{ratio:.1f}", ha="center", va="bottom", fontsize=6)
        for k, p in enumerate(phases):  # where a smaller push fell: the ratio every push up to held
            lim = next((lim for lim in limits if lim.phase is p and lim.direction is direction), None)
            if lim is not None and not lim.monotone and 0.0 < lim.held_all_ns <= Y_TOP * lim.bound.bound_ns:
                ax.plot(x[k], lim.held_all_ns / lim.bound.bound_ns, "kv", ms=4,
                        label="all pushes up to it held" if not marked else None)
                marked = True
    ax.axhline(0.7, color="k", ls="--", lw=1, label="target 0.7")
    ax.axhline(1.0, color="grey", ls=":", lw=1)
    ax.set_ylim(0.0, 1.1 * Y_TOP)
    ax.set_xticks(np.arange(len(phases)), [p.value for p in phases], fontsize=8)
    ax.set_ylabel("largest survived / m omega d")
    known = " told to the controller" if any(lim.known_push for lim in limits) else ""
    ax.set_title(f"push limits against the capture-point bound (0.1 s pushes on the trunk{known})")
    ax.legend(fontsize=8, ncol=5, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def limits_table(limits: list[PushLimit]) -> str:
    """A Markdown table, a row per phase and a column per direction: largest survived / bound
    [N s] = ratio (n/a where the bound is 0), and in brackets the ratio to standing still on
    that support; where a smaller push fell, the impulse every push up to held."""
    def cell(lim: PushLimit | None) -> str:
        if lim is None:
            return ""
        ratio = "n/a" if lim.ratio is None else f"{lim.ratio:.2f}"
        standing = "n/a" if lim.standing_ratio is None else f"{lim.standing_ratio:.2f}"
        held = "" if lim.monotone else f"; all held up to {lim.held_all_ns:.1f}"
        return f"{lim.survived_ns:.1f} / {lim.bound.bound_ns:.1f} = {ratio} ({standing}){held}"

    rows = ["| phase | " + " | ".join(d.value for d in PushDirection) + " |",
            "|---|" + "---|" * len(PushDirection)]
    for phase in PushPhase:
        found = {lim.direction: lim for lim in limits if lim.phase is phase}
        if found:
            rows.append(f"| {phase.value} | " + " | ".join(cell(found.get(d)) for d in PushDirection) + " |")
    known = ("\nEach push was told to the controller (`--known-push`): the upper bound of a push observer, "
             "not the controller's own limit.\n" if any(lim.known_push for lim in limits) else "")
    return "\n".join(rows) + "\n" + known


def write_limits(limits: list[PushLimit], out_dir: Path, plot: bool) -> Path:
    """push_limits.json (and push_limits.png and the table push_limits.md with ``plot``) in ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "push_limits.json"
    path.write_text(json.dumps([lim.to_json() for lim in limits], indent=2) + "\n")
    if plot:
        plot_limits(limits, out_dir / "push_limits.png")
        (out_dir / "push_limits.md").write_text(limits_table(limits))
    return path
