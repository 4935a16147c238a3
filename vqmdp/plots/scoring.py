"""Figures of the two-robot scoring task (thesis Sec. 6.4.7-6.6): paths of two robots and the
ball (Fig. 6.25-6.29, 6.31) and slices of a map on the field."""
from __future__ import annotations

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

from ..tasks.scoring import ROBOT2_ACTIONS, ScoringGrid, continuous_index5
from .ball import (BALL_COLOUR, FIELD_EXTENT, ball_and_goal_marks, field_frame,
                   field_slice_of, qualitative_colours)
from .base import plt, save_figure

ROBOT_COLOURS = ("tab:blue", "tab:red")
ROBOT2_COLOURS = list(plt.get_cmap("tab20").colors[:ROBOT2_ACTIONS.n_actions])


def _robot_path(ax, xy_theta, colour, label, every):
    p = xy_theta[np.isfinite(xy_theta).all(axis=1)]
    if p.shape[0] == 0:
        return
    ax.plot(p[:, 0], p[:, 1], "-", color=colour, lw=1.2, label=label)
    ax.plot(p[0, 0], p[0, 1], "s", color=colour, ms=6)
    at = np.arange(0, p.shape[0], every)
    t = np.radians(p[at, 2])
    ax.quiver(p[at, 0], p[at, 1], np.cos(t), np.sin(t), color=colour, angles="xy",
              scale_units="inches", scale=4.0, width=0.004)
    for n in at:
        ax.annotate(str(n), p[n, :2], fontsize=6, color=colour, xytext=(3, 3),
                    textcoords="offset points")


def trajectories(paths, path, titles, robots: int = 2, every: int = 10):
    """Panels of one trial each: ``paths[k]`` is (T, 8) rows (x_A, y_A, theta_A, x_B, y_B,
    theta_B, ball x, ball y), nan after the end; robot poses are numbered every ``every``
    decisions (the thesis's A_i, B_i) and the ball's resting places drawn as dots."""
    fig, axes = plt.subplots(1, len(paths), figsize=(6.4 * len(paths), 4.6), squeeze=False,
                             layout="constrained")
    for ax, tr, title in zip(axes[0], paths, titles):
        tr = np.asarray(tr, dtype=float)
        field_frame(ax)
        for k in range(robots):
            _robot_path(ax, tr[:, 3 * k:3 * k + 3], ROBOT_COLOURS[k], f"Robot{'AB'[k]}", every)
        ball = tr[np.isfinite(tr[:, 6]), 6:8]
        ax.plot(ball[:, 0], ball[:, 1], ":", color=BALL_COLOUR, lw=1.0)
        ax.plot(ball[:, 0], ball[:, 1], "o", color=BALL_COLOUR, mec="k", ms=4, label="ball")
        ax.legend(fontsize=7, loc="lower left")
        ax.set_title(title, fontsize=9)
    return save_figure(fig, path, dpi=120)


def map5_slices(grid: ScoringGrid, map5, path, balls=((0.0, 0.0), (1500.0, 900.0))):
    """Robot2's action of the 5-D map at each (x2, y2) cell, the robot turned to see the ball
    at phi = 0; one panel per ball position; kick-zone, final and ball-out codes blank."""
    map5 = np.asarray(map5)
    values = np.where(map5 < ROBOT2_ACTIONS.n_actions, map5, -1).astype(float)
    values[values < 0] = np.nan
    cmap = ListedColormap(ROBOT2_COLOURS).with_extremes(bad="white")
    fig, axes = plt.subplots(1, len(balls), figsize=(6.0 * len(balls) + 2.0, 4.2),
                             squeeze=False, layout="constrained")
    present = set()
    for ax, ball in zip(axes[0], balls):
        _, _, v = field_slice_of(grid.edges5(), continuous_index5, grid.n_states5, values, ball)
        present |= {int(a) for a in v[np.isfinite(v)]}
        ax.imshow(np.ma.masked_invalid(v), origin="lower", extent=FIELD_EXTENT, cmap=cmap,
                  vmin=-0.5, vmax=len(ROBOT2_COLOURS) - 0.5, interpolation="nearest")
        field_frame(ax)
        ball_and_goal_marks(ax, ball)
        ax.set_title(f"ball at ({ball[0]:.0f}, {ball[1]:.0f}) mm, seen at phi = 0", fontsize=9)
    handles = [Patch(color=ROBOT2_COLOURS[a], label=ROBOT2_ACTIONS.names[a])
               for a in sorted(present)]
    axes[0, -1].legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle("5-D map (Sec. 6.4.9): Robot2's action per cell", fontsize=10)
    return save_figure(fig, path, dpi=120)


THESIS_HOURS_TO_DELTA_1 = 135.0   # Sec. 6.4.6: Delta < 1 step after 135 h on a Pentium D


def fig6_24(sweeps, deltas, hours, path, label, full=None):
    """Fig. 6.24: the largest change of a value per sweep [steps], log scale, against the
    sweep and against the computation time, the thesis's 135 h to Delta < 1 marked. ``full``
    (bool per sweep; all when None) marks the full sweeps; the others are evaluation sweeps,
    drawn apart (their Delta is that of fixed actions)."""
    sweeps, deltas, hours = (np.asarray(v, dtype=float) for v in (sweeps, deltas, hours))
    full = np.ones(sweeps.size, bool) if full is None else np.asarray(full, dtype=bool)
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.8), layout="constrained")
    shown = np.where(deltas > 0, deltas, np.nan)
    for ax, x, xlabel in ((axes[0], sweeps, "sweep"), (axes[1], hours, "computation time [h]")):
        ax.semilogy(x[full], shown[full], ".-", ms=3, lw=0.8,
                    label=f"this run, full sweeps ({label})")
        if not full.all():
            ax.semilogy(x[~full], shown[~full], ".", ms=1.5, color="0.6",
                        label="this run, evaluation sweeps")
        if x is hours:   # seconds here against the thesis's days: a log time axis shows both
            ax.set_xscale("log")
        ax.axhline(1.0, color="0.5", lw=0.6, ls=":")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("largest change of V [steps]")
    axes[1].axvline(THESIS_HOURS_TO_DELTA_1, color="tab:red", lw=0.8, ls="--",
                    label="thesis: Delta < 1 after 135 h")
    axes[1].legend(fontsize=7)
    fig.suptitle("8-D value iteration (Fig. 6.24)", fontsize=10)
    return save_figure(fig, path, dpi=120)


def vq_convergence(df, path, title: str, thesis: dict | None = None):
    """Fig. 6.30 / 7.5: the success rate and -J (mean steps over the starts the map and the
    8-D map both score from) of the map after every Lloyd half-step, one colour per Lloyd
    start (``df["start"]``; circles after a composition, squares after a computation), the
    8-D map's as a dashed line and the thesis's converged values dotted."""
    base = df[df["half_step"] == 0].iloc[0]
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 5.8), sharex=True, layout="constrained")
    for ax, col, label, scale in ((axes[0], "success_rate", "success rate [%]", 100.0),
                                  (axes[1], "mean_steps_common_8d", "-J [steps]", 1.0)):
        for k, (start, rows) in enumerate(df[df["half_step"] > 0].groupby("start", sort=False)):
            ax.plot(rows["half_step"], rows[col] * scale, "-", color=f"C{k}", lw=0.8,
                    label=f"start: {start}")
            for kind, marker in (("composition", "o"), ("computation", "s")):
                at = rows[rows["kind"] == kind]
                ax.plot(at["half_step"], at[col] * scale, marker, color=f"C{k}", ms=3.5,
                        mfc="none")
        ax.axhline(base[col] * scale, color="k", lw=0.8, ls="--", label="8-D map")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    if thesis:
        axes[0].axhline(thesis["converged_success_rate"] * 100, color="tab:red", lw=0.8,
                        ls=":", label="thesis: converged")
        axes[1].axhline(thesis["converged_mean_steps"], color="tab:red", lw=0.8, ls=":",
                        label="thesis: converged")
    axes[0].legend(fontsize=7, ncols=2)
    axes[1].set_xlabel("Lloyd half-step (o after a composition, [] after a computation)")
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path, dpi=120)


def quantisation_tables(grid: ScoringGrid, omega, fixed: str, path, panels: int = 8):
    """Fig. 6.32 (``fixed="robot1"``: the codeword index on (x2, y2) for fixed Robot1 cells)
    and Fig. 6.33 (``"robot2"``: on (x1, y1) for fixed Robot2 cells) of a quantisation table
    ``omega`` (x1, x2, y1, y2); the fixed robot's cell framed in blue. Codewords are coloured
    by first appearance over all panels, so a colour is one codeword throughout."""
    nx, ny = grid.shape5[0], grid.shape5[1]
    xe, ye = grid.edges5()[0], grid.edges5()[1]
    cells = [(int(i), int(j)) for i in np.linspace(0, nx - 1, panels // 2).round()
             for j in (ny // 4, ny - 1 - ny // 4)][:panels]
    images = [omega[i, :, j, :] if fixed == "robot1" else omega[:, i, :, j]
              for i, j in cells]            # (x of the other robot, y of the other robot)
    _, first, inverse = np.unique(np.concatenate([im.ravel() for im in images]),
                                  return_index=True, return_inverse=True)
    order = np.argsort(np.argsort(first))[inverse]
    k = int(order.max()) + 1
    cmap = ListedColormap(qualitative_colours(k))
    ncols = 4
    fig, axes = plt.subplots(-(-len(cells) // ncols), ncols, figsize=(13.0, 5.6),
                             squeeze=False, layout="constrained")
    size = nx * ny
    for n, (ax, (i, j)) in enumerate(zip(axes.ravel(), cells)):
        image = order[n * size:(n + 1) * size].reshape(nx, ny).T
        ax.imshow(image, origin="lower", extent=FIELD_EXTENT, cmap=cmap, vmin=-0.5,
                  vmax=k - 0.5, interpolation="nearest", aspect="equal")
        field_frame(ax)
        ax.add_patch(plt.Rectangle((xe[i], ye[j]), xe[i + 1] - xe[i], ye[j + 1] - ye[j],
                                   fill=False, ec="blue", lw=2.0))
        who = "Robot1" if fixed == "robot1" else "Robot2"
        ax.set_title(f"({'abcdefgh'[n]}) {who} in x [{xe[i]:.0f}, {xe[i + 1]:.0f}), "
                     f"y [{ye[j]:.0f}, {ye[j + 1]:.0f})", fontsize=8)
    for ax in axes.ravel()[len(cells):]:
        ax.set_visible(False)
    other = "x2 y2 (Robot2)" if fixed == "robot1" else "x1 y1 (Robot1)"
    fig.suptitle(f"Quantisation table on {other}, {k} codewords shown "
                 f"(Fig. {'6.32' if fixed == 'robot1' else '6.33'})", fontsize=10)
    return save_figure(fig, path, dpi=120)
