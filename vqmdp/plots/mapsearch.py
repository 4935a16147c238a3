"""The map search's figure (``experiments.mapsearch``): size against -J, the Pareto front of
every map kind, the chosen map marked, the budget or the quality target drawn."""
from __future__ import annotations

from .base import panel_grid, save_figure

STYLE = {"plain": ("D", "k", "plain map"), "vq": ("o", "C0", "VQ"),
         "vq_vi": ("o", "C9", "VQ after VQ VI"), "dlvq": ("s", "C2", "DLVQ"),
         "partitioned": ("p", "C8", "partitioned VQ"), "cart": ("+", "C4", "CART, VIPER weights"),
         "kdtree": ("*", "C1", "k-d tree (ours)"), "kdtree_vi": ("*", "C3", "k-d tree after VQ VI (ours)")}


def size_quality(res, path, title):
    fig, (ax,) = panel_grid(1, width=6.0, height=4.2)
    tried, fronts = res["tried"], res["fronts"]
    finite = tried[tried["minus_J"] < float("inf")]
    for kind, (marker, colour, label) in STYLE.items():
        g = finite[finite["kind"] == kind]
        if not len(g):
            continue
        ax.scatter(g["size_bits"], g["minus_J"], s=10, marker=marker, color=colour, alpha=0.35)
        f = fronts[(fronts["kind"] == kind) & (fronts["minus_J"] < float("inf"))].sort_values(
            "size_bits")
        ax.step(f["size_bits"], f["minus_J"], where="post", color=colour, lw=1.2, label=label)
    if res["mode"] == "budget":
        ax.axvline(res["limit"], color="tab:red", ls="--", lw=1, label=f"budget {res['limit']:,} bit")
    else:
        ax.axhline(res["threshold_minus_J"], color="tab:red", ls="--", lw=1,
                   label=f"target -J {res['threshold_minus_J']:.4g}")
    ax.axhline(res["plain_minus_J"], color="0.5", ls=":", lw=1, label="plain map's -J")
    c = res["chosen"]
    if c is not None:
        ax.plot([c["size_bits"]], [c["minus_J"]], "r*", ms=14, mfc="none", mew=1.5,
                label=f"chosen: {c['kind']}, {c['size_bits']:,} bit")
    if len(finite):          # the region near the target: far worse maps run off the top
        plain, lo = res["plain_minus_J"], float(finite["minus_J"].min())
        target = res["threshold_minus_J"] if res["threshold_minus_J"] is not None else plain
        top = max(target, plain) + max(4 * abs(target - plain), 0.03 * abs(plain), 1e-6)
        ax.set_ylim(lo - 0.1 * (top - lo), top)
    ax.set_xscale("log")
    ax.set_xlabel("L [bit]")
    ax.set_ylabel("-J on the model")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6, loc="upper left")
    ax.set_title(title, fontsize=9)
    return save_figure(fig, path)
