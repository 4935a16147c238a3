"""Figures of the thesis, drawn from computed results (matplotlib, no screen needed)."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402

PUDDLE_ACTION_COLOURS = ("#d95f02", "#1b9e77", "#7570b3", "#e7e7e7")  # left, right, down, up


def _puddle_outline(ax, radius=0.1):
    """Draw the puddle edge (distance 0.1 from L1, L2) and the goal."""
    from .tasks.puddle import puddle_penalty

    g = np.linspace(0, 1, 401)
    xx, yy = np.meshgrid(g, g)
    pen = np.vectorize(lambda x, y: puddle_penalty(x, y, radius, 1.0))(xx, yy)
    ax.contour(xx, yy, pen, levels=[1e-9], colors="k", linewidths=0.8)
    ax.add_patch(Rectangle((0.9, 0.9), 0.1, 0.1, fill=False, ec="k", lw=0.8, ls="--"))


def _panel_grid(count):
    cols = min(3, count)
    rows = int(np.ceil(count / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.5 * rows), squeeze=False,
                             layout="constrained")
    for ax in axes.ravel()[count:]:
        ax.set_visible(False)
    return fig, axes.ravel()[:count]


def puddle_value_functions(values: dict, path):
    """Fig. 2.9: V on the grid for each N (n -> V of n*n values)."""
    fig, axes = _panel_grid(len(values))
    vmin = min(float(v.min()) for v in values.values())
    for ax, (n, V) in zip(axes, sorted(values.items())):
        im = ax.imshow(V.reshape(n, n), origin="lower", extent=(0, 1, 0, 1), cmap="viridis",
                       vmin=vmin, vmax=0, interpolation="nearest")
        _puddle_outline(ax)
        ax.set_title(f"N = {n}$^2$")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    fig.colorbar(im, ax=list(axes), shrink=0.8, label="V [step]")
    fig.suptitle("State-value functions (Fig. 2.9)")
    fig.savefig(path, dpi=130)
    plt.close(fig)


def puddle_maps(policies: dict, path, terminal: dict | None = None):
    """Fig. 2.10: the action of every cell for each N (n -> policy)."""
    from .tasks.puddle import ACTIONS

    cmap = ListedColormap(PUDDLE_ACTION_COLOURS)
    fig, axes = _panel_grid(len(policies))
    for ax, (n, pol) in zip(axes, sorted(policies.items())):
        img = pol.reshape(n, n).astype(float)
        if terminal is not None:
            img = np.where(terminal[n].reshape(n, n), np.nan, img)
        ax.imshow(img, origin="lower", extent=(0, 1, 0, 1), cmap=cmap, vmin=-0.5, vmax=3.5,
                  interpolation="nearest")
        _puddle_outline(ax)
        ax.set_title(f"N = {n}$^2$")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    fig.legend(handles=[Patch(color=c, label=f"a_{a}") for c, a in zip(PUDDLE_ACTION_COLOURS, ACTIONS)],
               loc="outside lower center", ncol=4, frameon=False)
    fig.suptitle("State-action maps (Fig. 2.10); goal cells blank")
    fig.savefig(path, dpi=130)
    plt.close(fig)


def puddle_trajectories(policy, n, paths: dict, path, terminal=None):
    """Fig. 2.11: paths of the agent over the map (name -> (T, 2) points)."""
    cmap = ListedColormap(PUDDLE_ACTION_COLOURS)
    fig, ax = plt.subplots(figsize=(6, 6))
    img = policy.reshape(n, n).astype(float)
    if terminal is not None:
        img = np.where(terminal.reshape(n, n), np.nan, img)
    ax.imshow(img, origin="lower", extent=(0, 1, 0, 1), cmap=cmap, vmin=-0.5,
              vmax=3.5, interpolation="nearest", alpha=0.45)
    _puddle_outline(ax)
    for name, pts in paths.items():
        ax.plot(pts[:, 0], pts[:, 1], "-o", ms=2.5, lw=1.2, color="k")
        ax.annotate(name, pts[0], textcoords="offset points", xytext=(4, 4), fontsize=12,
                    fontweight="bold")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(f"Behaviour of the agent, N = {n}$^2$ (Fig. 2.11)")
    fig.savefig(path, dpi=130)
    plt.close(fig)


def size_efficiency(table, path, thesis: dict | None = None):
    """Fig. 2.13: size L [bit] against -J [step], (a) full range and (b) close up."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, zoom in zip(axes, (False, True)):
        ax.errorbar(table["size_bits"], table["minus_J_steps"], yerr=table["minus_J_stderr"],
                    fmt="o-", label="measured", capsize=3)
        if thesis:
            xs = [2 * n * n for n in thesis]
            ax.plot(xs, list(thesis.values()), "s--", mfc="none", label="thesis (Table 3.1, 4.2)")
        ax.set_xscale("log")
        ax.set_xlabel("L [bit]")
        ax.set_ylabel("-J [step]")
        if not zoom:
            ax.set_ylim(0, max(25.0, float(table["minus_J_steps"].max()) + 1))
            ax.set_title("(a)")
        else:
            ax.set_title("(b)")
        for _, row in table.iterrows():
            ax.annotate(f"{int(round(np.sqrt(row['N'])))}$^2$", (row["size_bits"], row["minus_J_steps"]),
                        textcoords="offset points", xytext=(4, 6), fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle("Size and efficiency of state-action maps (Fig. 2.13)")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
