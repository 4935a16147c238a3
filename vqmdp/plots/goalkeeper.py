"""Figures of the goalkeeper (thesis Fig. C.4-C.6), drawn from computed arrays."""
from __future__ import annotations

import numpy as np
from matplotlib.patches import Rectangle

from ..tasks.goalkeeper import GoalkeeperGrid, state_index
from ..tasks.robocup import FIELD_X, FIELD_Y, GOAL, GOAL_DEPTH, GOAL_WIDTH
from .ball import BALL_COLOUR, field_slice_of, fig6_10
from .base import panel_grid, plt, save_figure


def figC_4(deltas, path):
    """Fig. C.4: the largest change of the cost-to-go in each sweep [steps], log scale."""
    return fig6_10(deltas, path, title="Goalkeeper value iteration: {sweeps} sweeps (Fig. C.4)")


def goal_area(ax, grid: GoalkeeperGrid):
    """The goalkeeper's x range of the field, its walls and the sky-blue goal."""
    x0, x1 = grid.x_range
    ax.plot([x0, FIELD_X[1], FIELD_X[1]], [FIELD_Y[0], FIELD_Y[0], -GOAL_WIDTH / 2], "k-", lw=1)
    ax.plot([x0, FIELD_X[1], FIELD_X[1]], [FIELD_Y[1], FIELD_Y[1], GOAL_WIDTH / 2], "k-", lw=1)
    ax.add_patch(Rectangle((FIELD_X[1], -GOAL_WIDTH / 2), GOAL_DEPTH, GOAL_WIDTH, fc="lightblue",
                           ec="deepskyblue", lw=1.5, label="own goal"))
    ax.plot(*GOAL, "*", color="deepskyblue", mec="k", ms=11)
    ax.set_xlim(x0 - 50, x1 + 50)
    ax.set_ylim(FIELD_Y[0] - 50, FIELD_Y[1] + 50)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")


def figC_5(grid: GoalkeeperGrid, costs_steps, balls, path):
    """Fig. C.5: the state value V = -cost [steps] over (x, y) cell centres with theta turned
    to the ball (phi = 0), one panel per ball position; white: outside S (ball nearer than
    120 mm or 2020 mm away or more)."""
    values = -np.asarray(costs_steps, dtype=float)
    fig, axes = panel_grid(len(balls), width=3.4, height=4.6)
    edges = grid.edges()
    slices = [field_slice_of(edges, state_index, grid.n_states, values, ball, 0.0)[2]
              for ball in balls]
    vmin = min(np.nanmin(v) for v in slices)  # one colour scale over the panels shown
    for ax, ball, v in zip(axes, balls, slices):
        shown = np.ma.masked_invalid(v)
        im = ax.imshow(shown, origin="lower", extent=(*grid.x_range, *grid.y_range),
                       cmap=plt.get_cmap("viridis").with_extremes(bad="white"),
                       vmin=vmin, vmax=0.0, interpolation="nearest", aspect="equal")
        goal_area(ax, grid)
        ax.plot(*ball, "o", color=BALL_COLOUR, mec="k", ms=8, label="ball")
        ax.set_title(f"ball at ({ball[0]:.0f}, {ball[1]:.0f}) mm", fontsize=9)
    fig.colorbar(im, ax=list(axes), shrink=0.7, label="V [steps], θ towards the ball")
    fig.suptitle("Goalkeeper state values with the robot facing the ball (Fig. C.5)",
                 fontsize=10)
    return save_figure(fig, path, dpi=120)


def figC_6(grid: GoalkeeperGrid, trajectories, starts, trials, path, arrows: int = 5):
    """Fig. C.6: paths of the map from a few starts on the goal area, heading arrows along
    each, its ball (none: ball-invisible throughout) and how the trial ended."""
    from ..sim.goalkeeper import OUTCOMES

    fig, ax = plt.subplots(figsize=(6.0, 7.4), layout="constrained")
    goal_area(ax, grid)
    for k, tr in enumerate(np.asarray(trajectories, dtype=float)):
        tr = tr[np.isfinite(tr).all(axis=1)]
        colour = f"C{k % 10}" if k % 10 != 1 else "C9"
        end = OUTCOMES[trials.outcome[k]]
        ball = starts[k, 3:5]
        label = (f"{k + 1}: {'no ball' if np.isnan(ball[0]) else 'ball'} → "
                 f"{'final ' + end if end in ('i', 'ii', 'iii') else end}, "
                 f"{trials.steps[k]} steps")
        ax.plot(tr[:, 0], tr[:, 1], "-", color=colour, lw=1.2, label=label)
        ax.plot(tr[0, 0], tr[0, 1], "s", color=colour, ms=5)
        at = np.unique(np.linspace(0, tr.shape[0] - 1, min(arrows, tr.shape[0])).astype(int))
        t = np.radians(tr[at, 2])
        ax.quiver(tr[at, 0], tr[at, 1], np.cos(t), np.sin(t), color=colour, angles="xy",
                  scale_units="inches", scale=4.0, width=0.005)
        if not np.isnan(ball[0]):
            ax.plot(*ball, "o", color=colour, mec="k", ms=8)
            ax.annotate(str(k + 1), ball, textcoords="offset points", xytext=(6, 4),
                        fontsize=8)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.08), ncol=1)
    ax.set_title("Goalkeeper behaviours with π* (Fig. C.6): squares start, dots the balls",
                 fontsize=9)
    return save_figure(fig, path, dpi=120)
