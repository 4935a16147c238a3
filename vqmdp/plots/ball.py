"""Figures of the going-to-ball task (thesis Fig. 6.10-6.17), drawn from computed arrays.

Field slices fix the ball's field position and the ball's direction phi seen from the robot:
each (x, y) cell centre then has one heading theta (the bearing to the ball minus phi) and one
distance r, so a per-state array (costs or actions) can be drawn over the field.
"""
from __future__ import annotations

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch, Rectangle

from ..tasks.ball import ACTION_NAMES, BallGrid, state_index
from ..tasks.robocup import FIELD_X, FIELD_Y, GOAL, GOAL_WIDTH, relative_ball
from .base import panel_grid, plt, save_figure

SATURATED_STEPS = 655.0      # 65535 x 0.01 step: no way to a final state found
GOAL_HALF_WIDTH = GOAL_WIDTH / 2   # the goal mouth spans y = -300 .. 300 mm at x = 2100
FIELD_EXTENT = (FIELD_X[0], FIELD_X[1], FIELD_Y[0], FIELD_Y[1])
BALL_COLOUR = "tab:orange"


def qualitative_colours(n: int) -> list:
    """n distinct qualitative colours (tab20, then tab20b, then tab20c, cycled beyond 60)."""
    base = (list(plt.get_cmap("tab20").colors) + list(plt.get_cmap("tab20b").colors)
            + list(plt.get_cmap("tab20c").colors))
    return [base[k % len(base)] for k in range(n)]


ACTION_COLOURS = qualitative_colours(len(ACTION_NAMES))  # 38 distinct colours


def field_frame(ax, goal=True):
    ax.add_patch(Rectangle((FIELD_X[0], FIELD_Y[0]), FIELD_X[1] - FIELD_X[0],
                           FIELD_Y[1] - FIELD_Y[0], fill=False, ec="k", lw=1.0))
    if goal:
        ax.plot([GOAL[0], GOAL[0]], [GOAL[1] - GOAL_HALF_WIDTH, GOAL[1] + GOAL_HALF_WIDTH],
                "-", color="deepskyblue", lw=4, solid_capstyle="butt", label="goal")
    ax.set_xlim(FIELD_X[0] - 100, FIELD_X[1] + 100)
    ax.set_ylim(FIELD_Y[0] - 100, FIELD_Y[1] + 100)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")


def ball_and_goal_marks(ax, ball_xy):
    ax.plot(*ball_xy, "o", color=BALL_COLOUR, mec="k", ms=8, label="ball")
    ax.plot(*GOAL, "*", color="deepskyblue", mec="k", ms=13, label="goal (2100, 0)")


# ----------------------------------------------------------------------------- slices
def field_slice(grid: BallGrid, per_state, ball_xy=(0.0, -1200.0), phi=0.0):
    """(xs, ys, values (n_y, n_x)) of ``per_state`` at each (x, y) cell centre, the robot
    turned so that it sees the ball at ``phi`` [deg]; nan where the state is outside the state
    space (the ball nearer than r_edges[0] or beyond r_edges[-1], or phi outside its range)."""
    return field_slice_of(grid.edges(), state_index, grid.n_states, per_state, ball_xy, phi)


def field_slice_of(edges, index_of, n_states, per_state, ball_xy=(0.0, -1200.0), phi=0.0):
    """``field_slice`` for any (x, y, theta, r, phi) grid: ``edges`` its five axes' edges and
    ``index_of(*edges, x, y, theta, r, phi)`` its state index (-1 outside)."""
    per_state = np.asarray(per_state)
    if per_state.shape != (n_states,):
        raise ValueError(f"per_state must have {n_states} entries, got {per_state.shape}")
    ex, ey = edges[0], edges[1]
    xs, ys = 0.5 * (ex[:-1] + ex[1:]), 0.5 * (ey[:-1] + ey[1:])
    bx, by = float(ball_xy[0]), float(ball_xy[1])
    values = np.full((ys.size, xs.size), np.nan)
    for i, x in enumerate(xs):
        for j, y in enumerate(ys):
            r, bearing = relative_ball(float(x), float(y), 0.0, bx, by)  # field bearing
            theta = (bearing - phi + 180.0) % 360.0 - 180.0
            s = index_of(*edges, float(x), float(y), theta, r, float(phi))
            if s >= 0:
                values[j, i] = per_state[s]
    return xs, ys, values


def fig6_10(deltas, path, title="Value iteration: {sweeps} sweeps (Fig. 6.10)", on_field=None,
            thesis_sweeps=None):
    """Fig. 6.10: the largest change of the cost-to-go in each sweep [steps], log scale;
    ``title`` (with ``{sweeps}``) lets another task's figure reuse it (Fig. C.4).
    ``on_field`` {label: Delta per sweep}: Delta over subsets of the states (those whose ball
    is on the field), drawn beside;
    ``thesis_sweeps`` {label: sweep}: the thesis's counts as vertical marks."""
    deltas = np.asarray(deltas, dtype=float)
    sweeps = np.arange(1, deltas.size + 1)
    keep = deltas > 0
    fig, ax = plt.subplots(figsize=(6.5, 4.0), layout="constrained")
    ax.semilogy(sweeps[keep], deltas[keep], "k.-", ms=3, lw=0.8,
                label="max |ΔC| per sweep" + (", all states" if on_field else ""))
    for n, (label, values) in enumerate((on_field or {}).items()):
        on = np.asarray(values, dtype=float)
        k = on > 0
        ax.semilogy(sweeps[k], on[k], ".-", color=("C2", "C4", "C1")[n % 3], ms=3, lw=0.8,
                    label=f"max |ΔC|, {label}")
    ax.axhline(1.0, color="C3", ls="--", lw=0.8, label="1 step")
    ax.axhline(0.01, color="C0", ls=":", lw=0.8, label="0.01 step (resolution)")
    for n, (label, sweep) in enumerate((thesis_sweeps or {}).items()):
        ax.axvline(sweep, color="0.5", ls=(0, (1, 2 + n)), lw=0.8, label=f"thesis: {label}")
    ax.set_xlabel("sweep")
    ax.set_ylabel("max value change [steps]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    ax.set_title(title.format(sweeps=deltas.size), fontsize=10)
    return save_figure(fig, path, dpi=120)


def fig6_11(grid: BallGrid, costs_steps, path, ball_xy=(0.0, -1200.0)):
    """Fig. 6.11: cost-to-go [steps] over the field, ball at ``ball_xy`` seen at phi = 0;
    saturated cells (>= 655 steps, no way found) drawn in a colour of their own."""
    _, _, v = field_slice(grid, np.asarray(costs_steps, dtype=float), ball_xy, 0.0)
    saturated = np.isfinite(v) & (v >= SATURATED_STEPS)
    shown = np.ma.masked_where(~np.isfinite(v) | saturated, v)
    cmap = plt.get_cmap("viridis").with_extremes(bad="white")
    fig, ax = plt.subplots(figsize=(7.5, 5.0), layout="constrained")
    im = ax.imshow(shown, origin="lower", extent=FIELD_EXTENT, cmap=cmap,
                   interpolation="nearest", aspect="equal")
    fig.colorbar(im, ax=ax, shrink=0.8, label="cost-to-go [steps]")
    if saturated.any():
        ax.imshow(np.ma.masked_where(~saturated, np.ones_like(v)), origin="lower",
                  extent=FIELD_EXTENT, cmap=ListedColormap(["crimson"]), vmin=0, vmax=1,
                  interpolation="nearest", aspect="equal")
    field_frame(ax, goal=False)
    ball_and_goal_marks(ax, ball_xy)
    handles, _ = ax.get_legend_handles_labels()
    handles += [Patch(color="crimson", label="saturated (≥ 655 steps)"),
                Patch(fc="white", ec="k", label="outside the state space")]
    ax.legend(handles=handles, fontsize=7, loc="upper left", framealpha=0.9)
    ax.set_title(f"Cost-to-go, ball at ({ball_xy[0]:.0f}, {ball_xy[1]:.0f}) mm seen at "
                 f"phi = 0 (Fig. 6.11)", fontsize=10)
    return save_figure(fig, path, dpi=120)


def fig6_12(grid: BallGrid, policy, path, ball_xy=(0.0, -1200.0),
            title="Uncompressed map (Fig. 6.12)"):
    """Fig. 6.12 / 6.17: the action of each (x, y) cell, ball at ``ball_xy`` seen at phi = 0;
    one colour per action, the legend lists the actions that appear."""
    _, _, v = field_slice(grid, np.asarray(policy, dtype=float), ball_xy, 0.0)
    shown = np.ma.masked_invalid(v)
    cmap = ListedColormap(ACTION_COLOURS).with_extremes(bad="white")
    present = sorted({int(a) for a in v[np.isfinite(v)]})
    fig, ax = plt.subplots(figsize=(9.5, 5.0), layout="constrained")
    ax.imshow(shown, origin="lower", extent=FIELD_EXTENT, cmap=cmap, vmin=-0.5,
              vmax=len(ACTION_NAMES) - 0.5, interpolation="nearest", aspect="equal")
    field_frame(ax, goal=False)
    ball_and_goal_marks(ax, ball_xy)
    handles, _ = ax.get_legend_handles_labels()
    handles += [Patch(color=ACTION_COLOURS[a], label=f"{a}: {ACTION_NAMES[a]}")
                for a in present]
    ax.legend(handles=handles, fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              borderaxespad=0.0)
    ax.set_title(f"{title}: {len(present)} distinct actions, phi = 0", fontsize=10)
    return save_figure(fig, path, dpi=120)


# ----------------------------------------------------------------------------- trajectories
def fig6_13(trajectories, starts, path, arrows: int = 4):
    """Fig. 6.13: robot paths (n, T, 3) on the field, heading arrows at a few points along each
    path, each trial's ball (starts[:, 3:5]) as an orange dot."""
    trajectories = np.asarray(trajectories, dtype=float)
    starts = np.asarray(starts, dtype=float)
    fig, ax = plt.subplots(figsize=(8.0, 5.4), layout="constrained")
    field_frame(ax)
    for k, tr in enumerate(trajectories):
        tr = tr[np.isfinite(tr).all(axis=1)]
        if tr.shape[0] == 0:
            continue
        colour = f"C{k % 10}" if k % 10 != 1 else "C9"  # C1 is close to the ball's orange
        ax.plot(tr[:, 0], tr[:, 1], "-", color=colour, lw=1.0)
        ax.plot(tr[0, 0], tr[0, 1], "s", color=colour, ms=4)
        at = np.unique(np.linspace(0, tr.shape[0] - 1, min(arrows, tr.shape[0])).astype(int))
        t = np.radians(tr[at, 2])
        ax.quiver(tr[at, 0], tr[at, 1], np.cos(t), np.sin(t), color=colour, angles="xy",
                  scale_units="inches", scale=4.0, width=0.004)
    if starts.size:
        ax.plot(starts[:, 3], starts[:, 4], "o", color=BALL_COLOUR, mec="k", ms=7, ls="none",
                label="ball")
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(f"Paths of {trajectories.shape[0]} trials on the 4200 × 2700 mm field "
                 "(Fig. 6.13)", fontsize=10)
    return save_figure(fig, path, dpi=120)


# ----------------------------------------------------------------------------- VQ grid
def fig6_14(picks: dict, path):
    """Fig. 6.14: per target ratio (a column), step loss (top) and failure rate (bottom) against
    the blocking's entropy; ``picks`` maps each ratio to its rows, one per blocking (its largest
    map within the ratio, as ``experiments.ball_vq.at_ratio`` picks them)."""
    fig, axes = plt.subplots(2, len(picks), figsize=(4.6 * len(picks), 6.8), squeeze=False,
                             layout="constrained")
    for col, (ratio, pick) in zip(axes.T, picks.items()):
        for ax, y, label in ((col[0], "step_loss", "step loss [steps]"),
                             (col[1], "failure_rate_percent", "failure rate [%]")):
            ax.plot(pick["entropy"], pick[y], "o", color="C0", ms=4, mfc="none")
            ax.set_xlabel("entropy")
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        col[0].set_title(f"compression ratio ≤ {ratio:g} ({len(pick)} blockings)", fontsize=9)
    fig.suptitle("Entropy of the blocking against the VQ map's performance (Fig. 6.14)",
                 fontsize=10)
    return save_figure(fig, path, dpi=120)


def fig6_15(df, path):
    """Fig. 6.15: failure rate and step loss against the compression ratio, sets A, B, C."""
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.0), layout="constrained")
    for k, (name, rows) in enumerate(df.groupby("set", sort=True)):
        rows = rows.sort_values("compression_ratio")
        label = f"set {name}"
        if "blocking" in rows:
            label += f" ({rows['blocking'].iloc[0]})"
        for ax, y in zip(axes, ("failure_rate_percent", "step_loss")):
            ax.plot(rows["compression_ratio"], rows[y], "o-", color=f"C{k}", ms=3, lw=0.9,
                    label=label)
    for ax, label in zip(axes, ("failure rate [%]", "step loss [steps]")):
        ax.set_xscale("log")
        ax.set_xlabel("compression ratio")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.suptitle("VQ maps of the three lowest-entropy blockings (Fig. 6.15)", fontsize=10)
    return save_figure(fig, path, dpi=120)


def fig6_16(labels_by_nc: dict, shape_xy, path):
    """Fig. 6.16: the clusters of the (1, 1, 6, 9, 15) blocking, one vector per (x, y) cell
    (vector index i_x * n_y + i_y), one panel per N_c, largest first."""
    n_x, n_y = (int(n) for n in shape_xy)
    ncs = sorted(labels_by_nc, reverse=True)
    fig, axes = panel_grid(len(ncs), width=4.4, height=3.2)
    for ax, nc in zip(axes, ncs):
        labels = np.asarray(labels_by_nc[nc]).astype(int)
        if labels.size != n_x * n_y:
            raise ValueError(f"N_c = {nc}: {labels.size} labels for a {n_x} x {n_y} grid")
        # renumber by first appearance so colours stay distinct whatever the label values
        _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
        order = np.argsort(np.argsort(first))
        image = order[inverse].reshape(n_x, n_y).T  # (n_y, n_x), x horizontal
        k = int(image.max()) + 1
        ax.imshow(image, origin="lower", extent=FIELD_EXTENT, cmap=ListedColormap(
            qualitative_colours(k)), vmin=-0.5, vmax=k - 0.5, interpolation="nearest", aspect="equal")
        ax.set_title(f"N_c = {nc} ({k} clusters used)", fontsize=9)
        ax.set_xlabel("x [mm]", fontsize=8)
        ax.set_ylabel("y [mm]", fontsize=8)
        ax.tick_params(labelsize=7)
    fig.suptitle("Clusters of (x, y) cells, blocking (1, 1, 6, 9, 15) (Fig. 6.16)", fontsize=10)
    return save_figure(fig, path, dpi=120)
