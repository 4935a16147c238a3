"""What the figure modules share: matplotlib without a screen, panel grids, saving, and the
puddle world's colours, outline, legend and size-efficiency axes (the puddle and baselines
figures both draw on them)."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402

PUDDLE_ACTION_COLOURS = ("#d95f02", "#1b9e77", "#7570b3", "#e7e7e7")  # left, right, down, up


def save_figure(fig, path, dpi=130):
    """Write ``fig`` to ``path`` and close it; the closed Figure is returned so that callers
    (tests) can still read its axes and artists."""
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return fig


def panel_grid(count, width=3.6, height=3.5):
    """A figure of ``count`` panels, at most three a row, each ``width`` x ``height`` inches;
    the spare cells of the last row hidden. Returns (fig, the ``count`` axes)."""
    cols = min(3, count)
    rows = int(np.ceil(count / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(width * cols, height * rows), squeeze=False,
                             layout="constrained")
    for ax in axes.ravel()[count:]:
        ax.set_visible(False)
    return fig, axes.ravel()[:count]


# ----------------------------------------------------------------------------- puddle world
def puddle_outline(ax, radius=0.1):
    """Draw the puddle edge (distance 0.1 from L1, L2) and the goal."""
    from ..tasks.puddle import puddle_penalty

    g = np.linspace(0, 1, 401)
    xx, yy = np.meshgrid(g, g)
    pen = np.vectorize(lambda x, y: puddle_penalty(x, y, radius, 1.0))(xx, yy)
    ax.contour(xx, yy, pen, levels=[1e-9], colors="k", linewidths=0.8)
    ax.add_patch(Rectangle((0.9, 0.9), 0.1, 0.1, fill=False, ec="k", lw=0.8, ls="--"))


def action_legend(fig):
    """The puddle world's four action colours, below the panels."""
    from ..tasks.puddle import ACTIONS

    fig.legend(handles=[Patch(color=c, label=f"a_{a}") for c, a in zip(PUDDLE_ACTION_COLOURS, ACTIONS)],
               loc="outside lower center", ncol=4, frameon=False)


def uncompressed_curve(ax, plain):
    """The uncompressed maps' size-efficiency curve, the reference of every compressed kind."""
    p = plain.sort_values("size_bits")
    ax.plot(p["size_bits"], p["minus_J_steps"], "k:", marker="D", ms=4, label="uncompressed maps")


def size_axes(ax, plain):
    """Log size [bit] against -J [step], -J from just under the best uncompressed map."""
    ax.set_xscale("log")
    ax.set_xlabel("L [bit]")
    ax.set_ylabel("-J [step]")
    lo = float(plain["minus_J_steps"].min())
    ax.set_ylim(lo - 0.15, lo + 2.0)
    ax.grid(alpha=0.3)


def per_n_panels(table, plain, path, title, draw, order="n_codewords"):
    """One size-efficiency panel per N of ``table``, the uncompressed maps in each;
    ``draw(ax, rows of that N sorted by order)`` adds the panel's curves."""
    Ns = sorted(table["N"].unique())
    fig, axes = panel_grid(len(Ns))
    for ax, N in zip(axes, Ns):
        uncompressed_curve(ax, plain)
        draw(ax, table[table["N"] == N].sort_values(order))
        size_axes(ax, plain)
        ax.set_title(f"N = {int(round(np.sqrt(N)))}$^2$", fontsize=9)
        ax.legend(fontsize=7)
    fig.suptitle(title)
    return save_figure(fig, path)
