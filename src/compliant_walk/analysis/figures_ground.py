"""The ground in the figures: the terrain profile in a side view, patches and heights shaded in
the top view, and the controller's ground estimate under each foot against the truth.

The truth is the plant's (the log's ``terrain_*`` keys and the true sole corners); the
estimate is the controller's own (``ground_estimate``, from its kinematics). Each function
does nothing, or is not called, when the log lacks its keys (analysis/log_format.py).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Patch, Rectangle

from compliant_walk.analysis.log_format import Log
from compliant_walk.controller.swing.ground_estimate import sole_plane

FOOT_COLOURS = ("tab:blue", "tab:orange")  # left, right
GROUND_COLOUR = "0.35"
ZONE_COLOUR = "tab:cyan"
CORNERS_PER_FOOT = 4


def draw_terrain_topview(ax: Axes, log: Log) -> list[Patch]:
    """Shade the ground's height (grey, darker higher) and the patches (cyan, friction
    written on them) under the top view; the legend entries of what was drawn."""
    handles: list[Patch] = []
    if "terrain_heights" in log and np.size(log["terrain_heights"]):
        z = np.asarray(log["terrain_heights"], dtype=float)
        x0, x1, y0, y1 = np.asarray(log["terrain_heights_extent"], dtype=float)
        if np.ptp(z) > 1e-6:
            image = ax.imshow(z, extent=(x0, x1, y0, y1), origin="lower", cmap="Greys", alpha=0.45, zorder=0,
                              interpolation="nearest", aspect="auto")
            image.set_clim(float(z.min()) - 0.5 * np.ptp(z), float(z.max()))
            handles.append(Patch(fc="0.6", alpha=0.45, label=f"ground height {z.min() * 100:.1f} to "
                                                             f"{z.max() * 100:.1f} cm"))
    zones = np.asarray(log.get("terrain_zones", np.zeros((0, 4))), dtype=float).reshape(-1, 4)
    if len(zones):
        for x0, x1, friction, stiffness in zones:
            ax.add_patch(Rectangle((x0, -1.0), x1 - x0, 2.0, fc=ZONE_COLOUR, alpha=0.18, ec=ZONE_COLOUR, zorder=0))
            text = f"friction {friction:g}" + ("" if np.isnan(stiffness) else f", solref {stiffness:g} s")
            ax.text((x0 + x1) / 2, 0.0, text, ha="center", va="center", fontsize=8, color="tab:blue", zorder=0)
        handles.append(Patch(fc=ZONE_COLOUR, alpha=0.18, label="patch"))
    return handles


def touchdowns(log: Log) -> list[tuple[int, int, int]]:
    """(foot, row of the estimate, row it was measured at: the last double-support cycle) of
    each ground estimate, in time order."""
    est = np.asarray(log["ground_estimate"], dtype=float)
    t = np.asarray(log["time"], dtype=float)
    out = []
    for foot in (0, 1):
        stamps = est[:, foot, 3]
        before = np.r_[np.nan, stamps[:-1]]
        new = np.flatnonzero(np.isfinite(stamps) & ~(before == stamps))
        for i in new:
            out.append((foot, int(i), int(min(np.searchsorted(t, stamps[i] - 1e-9), len(t) - 1))))
    return sorted(out, key=lambda row: row[1])


def ground_truth_and_estimate(log: Log) -> np.ndarray:
    """(n, 9) per estimate: foot, time [s] and true sole x [m] where it was measured, then the
    estimated and the true height [m], slope along x [deg] and slope along y [deg]. The true
    height: the terrain's under the sole centre (``terrain_profile`` on the foot's line; where
    the log has none, the true corners' mean), from the start's; the true slopes: the plane
    through the foot's true corners at the same instant."""
    est = np.asarray(log["ground_estimate"], dtype=float)
    corners = np.asarray(log["corner_pos_world"], dtype=float)
    t = np.asarray(log["time"], dtype=float)
    profile = np.asarray(log["terrain_profile"], dtype=float) if "terrain_profile" in log else None
    z0 = 0.0 if profile is not None else float(corners[0, :, 2].mean())
    rows = []
    for foot, i, m in touchdowns(log):
        sole = corners[m, CORNERS_PER_FOOT * foot:CORNERS_PER_FOOT * (foot + 1)]
        true_z, true_sx, true_sy = sole_plane(sole)
        x = float(sole[:, 0].mean())
        if profile is not None:
            true_z = float(np.interp(x, profile[:, 0], profile[:, 1 + foot]))
        e = est[i, foot]
        rows.append((foot, t[m], x, e[0], true_z - z0, e[1], true_sx, e[2], true_sy))
    return np.array(rows, dtype=float).reshape(-1, 9)


def plot_sideview(log: Log, path: Path, title: str, figure: Callable, save: Callable) -> Path:
    """Side view (world x against z): the terrain under each foot's line, the true sole and CoM
    paths, and where the controller put the ground at each touchdown."""
    profile = np.asarray(log["terrain_profile"], dtype=float)
    corners = np.asarray(log["corner_pos_world"], dtype=float)
    com = np.asarray(log["com_true_world"], dtype=float)
    with figure(1, title, row_height=4.0, sharex=False) as (fig, axes):
        ax = axes[0]
        ax.fill_between(profile[:, 0], np.minimum(profile[:, 1], profile[:, 2]), profile[:, 1:].min() - 0.05,
                        color="0.85", zorder=0)
        for foot, name in ((0, "left"), (1, "right")):
            ax.plot(profile[:, 0], profile[:, 1 + foot], color=GROUND_COLOUR, lw=1.0, ls="-" if foot == 0 else ":",
                    label=f"ground under the {name} footholds (true)")
            sole = corners[:, CORNERS_PER_FOOT * foot:CORNERS_PER_FOOT * (foot + 1)].mean(axis=1)
            ax.plot(sole[:, 0], sole[:, 2], color=FOOT_COLOURS[foot], lw=0.9, label=f"{name} sole (true)")
        ax.plot(com[:, 0], com[:, 2] - (com[0, 2] - corners[0, :, 2].mean()) + 0.15, color="k", lw=1.0,
                label="CoM (true), lowered to 15 cm above the start's soles")
        if "ground_estimate" in log:
            data = ground_truth_and_estimate(log)
            z0 = float(corners[0, :, 2].mean())
            for foot in (0, 1):
                sel = data[:, 0] == foot
                ax.plot(data[sel, 2], data[sel, 3] + z0, "v", color=FOOT_COLOURS[foot], ms=6, mfc="none",
                        label=f"{'left' if foot == 0 else 'right'} ground, controller's estimate")
        ax.set_xlabel("world x [m]")
        ax.set_ylabel("z [m]")
        ax.set_title("Side view: the terrain profile, the soles and the ground the controller felt")
        ax.legend(loc="upper left", fontsize=8, ncol=2, framealpha=0.6)
        return save(fig, path)


def plot_ground_estimate(log: Log, path: Path, title: str, figure: Callable, save: Callable) -> Path:
    """The controller's ground height and slope under each foot at each touchdown, against the
    truth (the plane through the foot's true corners at the same instant)."""
    data = ground_truth_and_estimate(log)
    with figure(3, title, row_height=2.3, sharex=True) as (fig, axes):
        panels = ((3, 4, 100.0, "height [cm]"), (5, 6, 1.0, "slope along x [deg]"), (7, 8, 1.0, "slope along y [deg]"))
        for ax, (e, tr, scale, label) in zip(axes, panels, strict=True):
            for foot in (0, 1):
                sel = data[:, 0] == foot
                name = "left" if foot == 0 else "right"
                ax.plot(data[sel, 1], data[sel, tr] * scale, "o", color=FOOT_COLOURS[foot], mfc="none", ms=6,
                        label=f"{name}: true")
                ax.plot(data[sel, 1], data[sel, e] * scale, "x", color=FOOT_COLOURS[foot], ms=6,
                        label=f"{name}: controller's estimate")
            ax.set_ylabel(label)
        err = np.abs(data[:, 3] - data[:, 4])
        axes[0].set_title("Ground under each foot at touchdown, from the controller's kinematics"
                          + (f" (height error max {err.max() * 100:.1f} cm)" if len(err) else ""))
        axes[0].legend(loc="upper left", fontsize=8, ncol=4)
        axes[-1].set_xlabel("time [s]")
        return save(fig, path)
