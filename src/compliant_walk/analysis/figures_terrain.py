"""Rocker-board parts of the figures: board angle, rocking interval, board in the top view,
and the feet's adaptation to the board.

Drawn into axes that :mod:`compliant_walk.analysis.figures` creates; each function does
nothing when the log has no board (see the optional keys of
:mod:`compliant_walk.analysis.log_format`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon

from compliant_walk.analysis import series
from compliant_walk.analysis.log_format import Log

BOARD_FILL = "#f8d3dc"  # light pink, as the paper's Fig. 16
BOARD_COLOUR = "tab:red"
FOOT_COLOURS = ("tab:blue", "tab:orange")  # left, right


def plot_board_angle(ax: Axes, log: Log, k: int = 1) -> None:
    """Board tilt against time.

    Args:
        ax: the panel.
        log: run log with ``board_angle_deg``.
        k: decimation stride.
    """
    t = np.asarray(log["time"], dtype=float)
    ax.plot(t[::k], np.asarray(log["board_angle_deg"], dtype=float)[::k], color="tab:purple", lw=1.3,
            label="board angle")
    ax.set_ylabel("board angle [deg]")
    ax.margins(x=0)


def mark_rocking(axes: Sequence[Axes], log: Log) -> None:
    """Red dashed vertical lines where the board started and finished rocking (Fig. 12).

    The first line in the last panel carries the legend label "board rocking (between)".
    """
    interval = series.board_rocking_interval(log)
    if interval is None:
        return
    for ax in axes:
        for i, x in enumerate(interval):
            label = "board rocking (between)" if ax is axes[-1] and i == 0 else None
            ax.axvline(x, color=BOARD_COLOUR, ls="--", lw=1.2, label=label)


def _axis_direction_is_x(log: Log) -> bool:
    """Whether the rocking axis runs along world x (the "along" board of paper III-C)."""
    if "board_axis_world" not in log:
        return False
    a = np.asarray(log["board_axis_world"], dtype=float)
    d = a[1] - a[0]
    return bool(abs(d[0]) > abs(d[1]))


def draw_board_topview(ax: Axes, log: Log) -> None:
    """Board footprint (light pink) and rocking axis (red dashed) in the top view."""
    if "board_corners_world" in log:
        xy = np.asarray(log["board_corners_world"], dtype=float)[:, :2]
        ax.add_patch(Polygon(xy, closed=True, fc=BOARD_FILL, ec="none", zorder=0))
        ax.update_datalim(xy)
    if "board_axis_world" in log:
        a = np.asarray(log["board_axis_world"], dtype=float)
        ax.plot(a[:, 0], a[:, 1], color=BOARD_COLOUR, ls="--", lw=1.3, zorder=1)


def board_legend_handles(log: Log) -> list[Artist]:
    """Legend entries for what :func:`draw_board_topview` drew."""
    handles: list[Artist] = []
    if "board_corners_world" in log:
        handles.append(Patch(fc=BOARD_FILL, label="rocker board"))
    if "board_axis_world" in log:
        handles.append(Line2D([], [], color=BOARD_COLOUR, ls="--", label="rocking axis"))
    return handles


def plot_foot_adaptation(axes: Sequence[Axes], log: Log) -> None:
    """Sole pitch (top) and roll (bottom) of each foot against the board angle.

    Args:
        axes: two panels, sharing time.
        log: run log with ``sole_rpy_deg`` (N, 2, 3) [deg] and ``board_angle_deg`` [deg].
    """
    t = np.asarray(log["time"], dtype=float)
    k = series.stride(len(t))
    rpy = np.asarray(log["sole_rpy_deg"], dtype=float)
    board = np.asarray(log["board_angle_deg"], dtype=float)
    tilts_roll = _axis_direction_is_x(log)
    for ax, (component, label) in zip(axes, ((1, "pitch"), (0, "roll")), strict=False):
        for foot, side in enumerate(("left", "right")):
            ax.plot(t[::k], rpy[::k, foot, component], color=FOOT_COLOURS[foot], lw=1.2, label=f"{side} sole {label}")
        board_here = tilts_roll == (label == "roll")
        ax.plot(t[::k], board[::k], color="tab:purple", lw=1.0 if board_here else 0.7, ls="-" if board_here else ":",
                label="board angle" + ("" if board_here else " (tilts the other axis)"))
        ax.set_ylabel(f"{label} [deg]")
        ax.margins(x=0)
    mark_rocking(axes, log)
    for ax in axes:
        ax.legend(loc="upper left", ncol=4, fontsize=8, framealpha=0.6)
    axes[0].set_title("Foot adaptation: sole attitude against the board")
    axes[-1].set_xlabel("time [s]")
