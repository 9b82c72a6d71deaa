"""The paper's figure kinds, drawn from a run log as PNG files.

``com.png`` (paper Figs. 5, 8, 12, 15), ``topview.png`` (Figs. 6, 9, 13, 16),
``torques_right_leg.png`` (Fig. 7), ``corner_forces_right_foot.png`` (Fig. 10) and, for
rocker-board runs with sole attitudes, ``foot_adaptation.png``, and for dynamic runs
``dcm.png`` (analysis/figures_dcm.py). Support phases are shaded
as in the paper: light grey right-leg support, dark grey left-leg support, white double
support. Long logs are decimated to at most ``series.MAX_PLOT_POINTS`` points per line.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Patch, Polygon  # noqa: E402

from compliant_walk.analysis import figures_dcm, figures_ground, figures_terrain, odometry, series  # noqa: E402
from compliant_walk.analysis.log_format import SUPPORT_LEFT, SUPPORT_RIGHT, Log, check_log  # noqa: E402
from compliant_walk.robot import names  # noqa: E402

DPI = 110
RIGHT_SUPPORT_GREY = "0.88"
LEFT_SUPPORT_GREY = "0.68"
DESIRED = "tab:red"
ACTUAL = "tab:blue"
FOOT_COLOURS = ("tab:blue", "tab:orange")  # left, right
RC = {"font.size": 10, "axes.titlesize": 10.5, "axes.labelsize": 10, "legend.fontsize": 8.5,
      "xtick.labelsize": 9, "ytick.labelsize": 9, "axes.grid": True, "grid.alpha": 0.3}
RIGHT_LEG_TORQUE_JOINTS = tuple(j for j in names.LEG_JOINTS["right"] if j in names.ACTIVE_JOINTS)
RIGHT_FOOT_CORNERS = names.FOOT_CORNER_SITES["right"]


@contextmanager
def _figure(rows: int, title: str, *, width: float = 10.0, row_height: float = 2.3,
            sharex: bool = True) -> Iterator[tuple[Figure, list[Axes]]]:
    """A figure with ``rows`` stacked panels, styled; the caller saves it inside the block."""
    with matplotlib.rc_context(RC):
        fig = Figure(figsize=(width, 0.8 + row_height * rows), dpi=DPI, layout="constrained")
        axes = list(np.atleast_1d(fig.subplots(rows, 1, sharex=sharex, squeeze=False)[:, 0]))
        if title:
            fig.suptitle(title)
        try:
            yield fig, axes
        finally:
            fig.clf()


def _save(fig: Figure, path: Path) -> Path:
    fig.savefig(path, dpi=DPI)
    return path


def _column(log: Log, key: str, names_key: str, name: str, fallback: tuple[str, ...]) -> np.ndarray:
    """Column of a (N, k) series for a named joint or corner."""
    labels = [str(s) for s in np.asarray(log[names_key]).ravel()] if names_key in log else list(fallback)
    return np.asarray(log[key], dtype=float)[:, labels.index(name)]


def shade_support(ax: Axes, t: np.ndarray, support: np.ndarray) -> None:
    """Shade single-support phases: light grey right leg, dark grey left leg, as the paper."""
    t = np.asarray(t, dtype=float)
    for code, grey in ((SUPPORT_RIGHT, RIGHT_SUPPORT_GREY), (SUPPORT_LEFT, LEFT_SUPPORT_GREY)):
        for start, stop in series.intervals(np.asarray(support) == code):
            ax.axvspan(t[start], t[min(stop, len(t) - 1)], color=grey, lw=0, zorder=0)


def support_legend_handles() -> list[Patch]:
    """Legend entries for the support shading."""
    return [Patch(color=RIGHT_SUPPORT_GREY, label="right leg support"),
            Patch(color=LEFT_SUPPORT_GREY, label="left leg support"),
            Patch(facecolor="white", edgecolor="0.6", label="double support")]


def _time_axes(ax: Axes, log: Log, ylabel: str) -> None:
    shade_support(ax, log["time"], log["support"])
    ax.set_ylabel(ylabel)
    ax.margins(x=0)


def plot_com(log: Log, path: Path, title: str = "") -> Path:
    """CoM x and y against time in W: desired, estimated, true; board angle if any."""
    t = np.asarray(log["time"], dtype=float)
    k = series.stride(len(t))
    desired, estimated = series.to_world(log, "com_desired"), series.to_world(log, "com_estimated")
    true = np.asarray(log["com_true_world"], dtype=float)
    has_board = "board_angle_deg" in log
    with _figure(3 if has_board else 2, title) as (fig, axes):
        for ax, axis, label in zip(axes, (0, 1), ("x", "y"), strict=False):
            _time_axes(ax, log, f"CoM {label} [m]")
            ax.plot(t[::k], desired[::k, axis], color=DESIRED, lw=1.4, label="desired")
            ax.plot(t[::k], estimated[::k, axis], color=ACTUAL, lw=1.2, label="estimated")
            ax.plot(t[::k], true[::k, axis], color="k", lw=0.8, ls="--", label="true")
        handles, _ = axes[0].get_legend_handles_labels()
        fig.legend(handles=handles + support_legend_handles(), loc="outside lower center", ncol=6)
        if has_board:
            figures_terrain.plot_board_angle(axes[2], log, k)
            shade_support(axes[2], t, log["support"])
            figures_terrain.mark_rocking(axes, log)
            axes[2].legend(loc="upper left")
        axes[0].set_title("CoM in the world frame (desired and estimated: support frame + its world origin)")
        axes[-1].set_xlabel("time [s]")
        return _save(fig, path)


def _footprint_polygons(log: Log) -> list[tuple[int, np.ndarray]]:
    """(foot, (4, 2) corners) for each stance interval: mean true corner positions."""
    corners = np.asarray(log["corner_pos_world"], dtype=float)
    out = []
    for foot in (0, 1):
        for start, stop in series.intervals(series.foot_supporting(log, foot)):
            xy = corners[start:stop, 4 * foot : 4 * foot + 4, :2]
            if np.isfinite(xy).all():
                out.append((foot, xy.mean(axis=0)))
    return out


def _topview_limits(log: Log, margin: float = 0.15) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) x-y view [m] around footprints, CoM, plan and board; stray CoP samples fall outside."""
    parts = [np.asarray(log["corner_pos_world"], dtype=float)[:, :, :2].reshape(-1, 2),
             np.asarray(log["com_true_world"], dtype=float)[:, :2]]
    for key in ("footstep_plan", "board_corners_world"):
        if key in log and np.size(log[key]):
            parts.append(np.asarray(log[key], dtype=float)[:, :2])
    xy = np.concatenate(parts)
    xy = xy[np.isfinite(xy).all(axis=1)]
    if not len(xy):
        return np.array([-0.5, -0.5]), np.array([0.5, 0.5])
    return xy.min(axis=0) - margin, xy.max(axis=0) + margin


def plot_topview(log: Log, path: Path, title: str = "") -> Path:
    """Top view: true CoM, desired and actual CoP, footprints, board (Figs. 6/9/13/16)."""
    com = np.asarray(log["com_true_world"], dtype=float)
    cop_d = series.to_world(log, "cop_desired")
    cop = np.asarray(log["cop_true_world"], dtype=float)
    k = series.stride(len(com))
    lo, hi = _topview_limits(log)
    dx, dy = hi - lo
    ax_w = float(np.clip(5.0 * dx, 5.0, 12.0))  # in, axes width; equal aspect sets the height
    ax_h = float(np.clip(ax_w * dy / dx, 2.5, 7.0))
    with _figure(1, title, width=ax_w + 1.2, row_height=ax_h + 1.3, sharex=False) as (fig, axes):
        ax = axes[0]
        ground = figures_ground.draw_terrain_topview(ax, log)
        figures_terrain.draw_board_topview(ax, log)
        for foot, xy in _footprint_polygons(log):
            ax.add_patch(Polygon(xy, closed=True, fill=False, ec=FOOT_COLOURS[foot], lw=1.3))
        if "footstep_plan" in log and np.size(log["footstep_plan"]):
            plan = np.asarray(log["footstep_plan"], dtype=float)
            ax.plot(plan[:, 0], plan[:, 1], "+", color="0.45", ms=7, label="planned footholds")
        ax.plot(cop[::k, 0], cop[::k, 1], ".", color="tab:green", ms=3.0, alpha=0.45, label="actual CoP")
        ax.plot(cop_d[::k, 0], cop_d[::k, 1], color=DESIRED, lw=1.0, label="desired CoP")
        ax.plot(com[::k, 0], com[::k, 1], color="k", lw=1.6, label="CoM (true)")
        handles, _ = ax.get_legend_handles_labels()
        handles += [Patch(fill=False, ec=FOOT_COLOURS[0], label="left footprint"),
                    Patch(fill=False, ec=FOOT_COLOURS[1], label="right footprint")]
        handles += figures_terrain.board_legend_handles(log) + ground
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=4, frameon=False)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("world x [m]")
        ax.set_ylabel("world y [m]")
        ax.set_title("Top view (world frame)")
        return _save(fig, path)


def _desired_against_actual(log: Log, path: Path, title: str, items: tuple[str, ...], keys: tuple[str, str],
                            names_key: str, all_names: tuple[str, ...], ylabel: str, actual_label: str,
                            row_height: float) -> Path:
    """One panel per item: the log's desired series against its actual one, support shaded."""
    t = np.asarray(log["time"], dtype=float)
    k = series.stride(len(t))
    desired_key, actual_key = keys
    with _figure(len(items), title, row_height=row_height) as (fig, axes):
        for ax, item in zip(axes, items, strict=True):
            _time_axes(ax, log, ylabel)
            ax.plot(t[::k], _column(log, desired_key, names_key, item, all_names)[::k],
                    color=DESIRED, lw=1.3, label="desired")
            ax.plot(t[::k], _column(log, actual_key, names_key, item, all_names)[::k],
                    color=ACTUAL, lw=0.9, ls="--", label=actual_label)
            ax.set_title(item.replace("_", " "), loc="left", pad=2)
        handles, _ = axes[0].get_legend_handles_labels()
        fig.legend(handles=handles + support_legend_handles(), loc="outside lower center", ncol=5)
        axes[-1].set_xlabel("time [s]")
        return _save(fig, path)


def _logged_names(log: Log, key: str, fallback: tuple[str, ...]) -> tuple[str, ...]:
    """The log's joint or corner names (another robot's joints have other names), else ``fallback``."""
    return tuple(str(s) for s in np.asarray(log[key]).ravel()) if key in log else fallback


def plot_right_leg_torques(log: Log, path: Path, title: str = "") -> Path:
    """Desired against applied torque of the 5 active right-leg joints (Fig. 7)."""
    joints = _logged_names(log, "joint_names", names.JOINTS)
    right = joints[names.LEG + 1:2 * names.LEG] if joints != names.JOINTS else RIGHT_LEG_TORQUE_JOINTS  # hip yaw locked
    return _desired_against_actual(log, path, title, right, ("tau_desired", "tau_applied"),
                                   "joint_names", names.JOINTS, "torque [N m]", "applied", row_height=1.7)


def plot_right_foot_corner_forces(log: Log, path: Path, title: str = "") -> Path:
    """Desired against simulated vertical force at the 4 right-foot corners (Fig. 10)."""
    return _desired_against_actual(log, path, title, RIGHT_FOOT_CORNERS, ("corner_force_desired", "corner_force_true"),
                                   "corner_names", names.CORNER_SITES, "f_z [N]", "simulated", row_height=1.9)


def write_figures(log: Log, out_dir: Path, *, title: str = "") -> list[Path]:
    """Write every figure that the log supports.

    Args:
        log: run log (checked with :func:`check_log`).
        out_dir: folder for the PNGs, created if missing.
        title: text put above every figure (e.g. the scenario name).

    Returns:
        Paths of the PNGs written: com, topview, torques_right_leg,
        corner_forces_right_foot, odometry when the log has ``com_odometry``,
        foot_adaptation when the log has ``sole_rpy_deg`` and ``board_angle_deg``, sideview
        when it has ``terrain_profile``, ground when it has ``ground_estimate``, and dcm
        when it has ``dcm_desired``.
    """
    check_log(log)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [
        plot_com(log, out_dir / "com.png", title),
        plot_topview(log, out_dir / "topview.png", title),
        plot_right_leg_torques(log, out_dir / "torques_right_leg.png", title),
        plot_right_foot_corner_forces(log, out_dir / "corner_forces_right_foot.png", title),
    ]
    if odometry.has_odometry(log):  # a run that fell in its first cycle has no path to draw
        with _figure(2, title, row_height=3.2, sharex=False) as (fig, axes):
            odometry.draw_odometry(axes, log)
            shade_support(axes[1], log["time"], log["support"])
            axes[1].legend(handles=support_legend_handles(), loc="upper left", fontsize=8)
            paths.append(_save(fig, out_dir / "odometry.png"))
    if "sole_rpy_deg" in log and "board_angle_deg" in log:
        with _figure(2, title, row_height=2.4) as (fig, axes):
            figures_terrain.plot_foot_adaptation(axes, log)
            for ax in axes:
                shade_support(ax, log["time"], log["support"])
            paths.append(_save(fig, out_dir / "foot_adaptation.png"))
    if "terrain_profile" in log:
        paths.append(figures_ground.plot_sideview(log, out_dir / "sideview.png", title, _figure, _save))
    if "ground_estimate" in log and len(figures_ground.touchdowns(log)):
        paths.append(figures_ground.plot_ground_estimate(log, out_dir / "ground.png", title, _figure, _save))
    if "dcm_desired" in log:
        paths.append(figures_dcm.plot_dcm(log, out_dir / "dcm.png", title, _figure, _save, _time_axes,
                                          support_legend_handles))
    return paths
