"""``dcm.png``: the dynamic gait's DCM against its reference, next to the CoM and the CoP.

Two panels, x and y against time in the world frame (values in S plus the support frame's
world origin): the DCM reference and the measured DCM x + xd / omega, the estimated CoM,
the CoP the DCM law asked for (after its clip to the support polygon) and the true CoP.
Drawn for logs that hold ``dcm_desired`` (dynamic runs).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from compliant_walk.analysis import series
from compliant_walk.analysis.log_format import Log

DESIRED, ACTUAL = "tab:red", "tab:blue"


def plot_dcm(log: Log, path: Path, title: str, figure, save, time_axes, legend_handles) -> Path:
    """Write ``path``; ``figure``, ``save``, ``time_axes`` and ``legend_handles`` are the
    figure helpers of :mod:`compliant_walk.analysis.figures` (its style and support shading)."""
    t = np.asarray(log["time"], dtype=float)
    k = series.stride(len(t))
    dcm_d, dcm = series.to_world(log, "dcm_desired"), series.to_world(log, "dcm_estimated")
    com = series.to_world(log, "com_estimated")
    cop_d = series.to_world(log, "cop_desired")
    cop = np.asarray(log["cop_true_world"], dtype=float)
    with figure(2, title, row_height=2.8) as (fig, axes):
        for ax, axis, label in zip(axes, (0, 1), ("x", "y"), strict=True):
            time_axes(ax, log, f"{label} [m]")
            ax.plot(t[::k], cop[::k, axis], ".", color="tab:green", ms=1.5, alpha=0.5, label="CoP (true)")
            ax.plot(t[::k], cop_d[::k, axis], color="tab:green", lw=0.9, label="CoP commanded")
            ax.plot(t[::k], com[::k, axis], color="k", lw=1.0, label="CoM (estimated)")
            ax.plot(t[::k], dcm_d[::k, axis], color=DESIRED, lw=1.4, label="DCM reference")
            ax.plot(t[::k], dcm[::k, axis], color=ACTUAL, lw=1.1, ls="--", label="DCM (measured)")
        handles, _ = axes[0].get_legend_handles_labels()
        fig.legend(handles=handles + legend_handles(), loc="outside lower center", ncol=4)
        axes[0].set_title("DCM and its reference, CoM and CoP (world frame)")
        axes[-1].set_xlabel("time [s]")
        return save(fig, path)
