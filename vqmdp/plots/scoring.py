"""Figures of the two-robot scoring task (thesis Sec. 6.4.7-6.6): paths of two robots and the
ball (Fig. 6.25-6.29, 6.31) and slices of a map on the field."""
from __future__ import annotations

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

from ..tasks.scoring import ROBOT2_ACTIONS, ScoringGrid, continuous_index5
from .ball import (BALL_COLOUR, FIELD_EXTENT, ball_and_goal_marks, field_frame,
                   field_slice_of)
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


def fig6_24(sweeps, deltas, hours, path, label):
    """Fig. 6.24: the largest change of a value per sweep [steps], log scale, against the
    sweep and against the computation time, the thesis's 135 h to Delta < 1 marked."""
    sweeps, deltas, hours = (np.asarray(v, dtype=float) for v in (sweeps, deltas, hours))
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.8), layout="constrained")
    shown = np.where(deltas > 0, deltas, np.nan)
    for ax, x, xlabel in ((axes[0], sweeps, "sweep"), (axes[1], hours, "computation time [h]")):
        ax.semilogy(x, shown, ".-", ms=3, lw=0.8, label=f"this run ({label})")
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
