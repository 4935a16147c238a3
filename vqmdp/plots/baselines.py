"""Figures of the baselines and peers (thesis Fig. 2.15, 2.17, 2.18, 3.16-3.18, 4.16)."""
from __future__ import annotations

import numpy as np

from matplotlib.collections import PatchCollection
from matplotlib.patches import Rectangle

from ..baselines import interpolation, tilecoding, valuefn
from .base import (PUDDLE_ACTION_COLOURS, action_legend, panel_grid, per_n_panels,
                   puddle_outline, save_figure, size_axes, uncompressed_curve, plt)

RASTER = 200     # pixels per axis of a value-function image


def _value_image(ax, img, vmin, title, extent=(0, 1, 0, 1)):
    im = ax.imshow(img, origin="lower", extent=extent, cmap="viridis", vmin=vmin, vmax=0,
                   interpolation="nearest")
    puddle_outline(ax)
    ax.set_title(title, fontsize=9)
    ax.set_xticks([0, 0.5, 1])
    ax.set_yticks([0, 0.5, 1])
    return im


def tile_coded_values(tiles, path):
    """Fig. 2.15: the five tilings of the first tile coding, then the superposed function of
    each (all on one colour scale)."""
    first = tiles[0]
    count = max(first.n_layers, len(tiles))
    fig, axes = plt.subplots(2, count, figsize=(2.9 * count, 6.0), squeeze=False,
                             layout="constrained")
    vmin = min(float(v.min()) for t in tiles for v in t.values)
    for k in range(count):
        ax = axes[0, k]
        if k >= first.n_layers:
            ax.set_visible(False)
            continue
        xe, ye = first.x_edges[k], first.y_edges[k]
        im = ax.pcolormesh(xe, ye, first.values[k].reshape(ye.size - 1, xe.size - 1),
                           cmap="viridis", vmin=vmin, vmax=0)
        puddle_outline(ax)
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_aspect("equal")
        ax.set_title(f"{tilecoding.LAYER_NAMES[k]}, N_tile = {first.n_tile}$^2$", fontsize=9)
    for k in range(count):
        ax = axes[1, k]
        if k >= len(tiles):
            ax.set_visible(False)
            continue
        t = tiles[k]
        _value_image(ax, valuefn.raster(t.value_function(), RASTER), vmin,
                     f"superposed, N_tile = {t.n_tile}$^2$")
    fig.colorbar(im, ax=list(axes.ravel()), shrink=0.6, label="V [step]")
    fig.suptitle("State-value functions by tile coding (Fig. 2.15): tilings (top), their mean (bottom)")
    return save_figure(fig, path)


def interpolated_values(solutions, path):
    """Fig. 2.17: each plain value function (n, V) above its interpolation by Eq. 2.23."""
    fig, axes = plt.subplots(2, len(solutions), figsize=(3.0 * len(solutions), 6.0),
                             squeeze=False, layout="constrained")
    vmin = min(float(V.min()) for _, V in solutions)
    for k, (n, V) in enumerate(solutions):
        im = _value_image(axes[0, k], V.reshape(n, n), vmin, f"N = {n}$^2$")
        _value_image(axes[1, k], valuefn.raster(interpolation.interpolated(V, n), RASTER), vmin,
                     f"interpolated, N = {n}$^2$")
    fig.colorbar(im, ax=list(axes.ravel()), shrink=0.6, label="V [step]")
    fig.suptitle("State-value functions and their interpolation (Fig. 2.17)")
    return save_figure(fig, path)


VALUE_STYLE = {"plain": ("o", "C0", "value function"),
               "interpolation": ("s", "C1", "interpolated value function"),
               "tile": ("^", "C2", "tile coding")}


def _clipped(ax, x, y, top, **style):
    """Points above the panel's top drawn on its edge as open triangles."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    inside = y <= top
    ax.plot(x[inside], y[inside], **style)
    if np.any(~inside):
        ax.plot(x[~inside], np.full((~inside).sum(), top), ls="none", marker="^", mfc="none",
                color=style.get("color"), ms=6, clip_on=False)


def _top(plain, span=2.0):
    return float(plain["minus_J_steps"].min()) + span


def value_functions_vs_maps(table, plain, path):
    """Fig. 2.18: one panel per (l, z); points above the panel drawn on its top edge."""
    combos = sorted({(int(a), int(b)) for a, b in zip(table["samples"], table["bits"])})
    fig, axes = panel_grid(len(combos))
    top = _top(plain, 3.0)
    for ax, (ell, z) in zip(axes, combos):
        uncompressed_curve(ax, plain)
        g = table[(table["samples"] == ell) & (table["bits"] == z)]
        for kind, (marker, colour, label) in VALUE_STYLE.items():
            k = g[g["kind"] == kind].sort_values("size_bits")
            if len(k):
                _clipped(ax, k["size_bits"], k["minus_J_steps"], top, marker=marker, color=colour,
                         ls="-", ms=4, label=label)
        size_axes(ax, plain)
        ax.set_ylim(top - 3.15, top)
        ax.set_title(f"l = {ell}, z = {z} bit", fontsize=9)
        ax.legend(fontsize=7)
    fig.suptitle("Value functions against state-action maps (Fig. 2.18); "
                 "triangles on the top edge are off the scale")
    return save_figure(fig, path)


def tree_policies(trees: dict, path):
    """Fig. 3.16: each binary-tree policy's leaves, coloured by action."""
    fig, axes = plt.subplots(1, len(trees), figsize=(4.4 * len(trees), 4.8), squeeze=False,
                             layout="constrained")
    for ax, (label, t) in zip(axes[0], trees.items()):
        leaves = t.leaf_areas()
        rects = [Rectangle((x0, y0), x1 - x0, y1 - y0) for x0, x1, y0, y1 in
                 zip(leaves["x0"], leaves["x1"], leaves["y0"], leaves["y1"])]
        colours = [PUDDLE_ACTION_COLOURS[a] for a in leaves["action"]]
        ax.add_collection(PatchCollection(rects, facecolors=colours, edgecolors="k",
                                          linewidths=0.15))
        puddle_outline(ax)
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_aspect("equal")
        ax.set_title(f"grown to {label} nodes: N_node = {t.n_nodes}, {t.n_leaves} leaves, "
                     f"{t.size_bits:,} bit", fontsize=8)
    action_legend(fig)
    fig.suptitle("Policies on binary trees (Fig. 3.16)")
    return save_figure(fig, path)


def _tree_curve(ax, trees, x="size_bits", label="binary trees", **style):
    g = trees.sort_values(x)
    ax.plot(g[x], g["minus_J_steps"], ls="none", **{"marker": "x", "color": "C3", "ms": 4, **style},
            label=label)


def trees_vs_maps(trees, plain, path):
    """Fig. 3.17: the trees of each value function against the uncompressed maps."""
    def draw(ax, g):
        ax.plot(g["size_bits"], g["minus_J_steps"], "x-", color="C3", ms=4, lw=0.6,
                label="binary trees from this SVF")
    return per_n_panels(trees, plain, path,
                        "Binary-tree policies against state-action maps (Fig. 3.17)", draw,
                        order="size_bits")


def trees_vs_vq(trees, plain, vq, path):
    """Fig. 3.18: (a) against size, (b) against the number of discrete states."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained")
    n_eps = np.sqrt(vq["N"]).round()
    states = {"vq": vq["n_codewords"] * n_eps, "trees": trees["n_leaves"], "plain": plain["N"]}
    for ax, mode in zip(axes, ("size", "states")):
        if mode == "size":
            uncompressed_curve(ax, plain)
            ax.plot(vq["size_bits"], vq["minus_J_steps"], "o", color="C0", ms=3, mfc="none",
                    label="VQ maps (Fig. 3.11)")
            _tree_curve(ax, trees)
            size_axes(ax, plain)
            ax.set_title("(a) size", fontsize=9)
        else:
            p = plain.sort_values("N")
            ax.plot(p["N"], p["minus_J_steps"], "k:", marker="D", ms=4, label="uncompressed maps")
            ax.plot(states["vq"], vq["minus_J_steps"], "o", color="C0", ms=3, mfc="none",
                    label="VQ maps (N_c N_eps)")
            ax.plot(states["trees"], trees["minus_J_steps"], "x", color="C3", ms=4,
                    label="binary trees (leaves)")
            size_axes(ax, plain)
            ax.set_xlabel("discrete states")
            ax.set_title("(b) number of discrete states", fontsize=9)
        ax.legend(fontsize=7)
    fig.suptitle("VQ maps and binary-tree policies (Fig. 3.18)")
    return save_figure(fig, path)


def trees_vs_dlvq(trees, plain, dlvq, path):
    """Fig. 4.16: DLVQ maps (of the VQ maps after value iteration) against the trees."""
    fig, ax = plt.subplots(figsize=(6.5, 4.6), layout="constrained")
    uncompressed_curve(ax, plain)
    ax.plot(dlvq["dlvq_size_bits"], dlvq["minus_J_steps"], "s", color="C2", ms=3, mfc="none",
            label="DLVQ maps")
    _tree_curve(ax, trees)
    size_axes(ax, plain)
    ax.legend(fontsize=8)
    ax.set_title("DLVQ maps and binary-tree policies (Fig. 4.16)", fontsize=10)
    return save_figure(fig, path)


PEER_STYLE = {
    "map": ("D", "k", "state-action maps"),
    "vq_map": ("o", "C0", "VQ maps"),
    "vq_map_after_vi": ("o", "C9", "VQ maps after VQ value iteration"),
    "dlvq_map": ("s", "C2", "DLVQ maps"),
    "binary_tree": ("x", "C3", "binary trees (Sec. 3.6.2)"),
    "decision_tree": ("+", "C4", "CART trees, VIPER weights"),
    "kdtree": ("*", "C1", "k-d trees pruned for the distortion (ours)"),
    "kdtree_vi": ("*", "C3", "k-d trees after VQ value iteration (ours)"),
    "searched_vq": ("o", "C1", "VQ maps, searched blockings and N_c"),
    "searched_vq_after_vi": ("o", "C6", "... after VQ value iteration"),
    "searched_dlvq": ("s", "C8", "DLVQ maps, searched blockings and N_c"),
    "partitioned_vq": ("h", "C9", "partitioned VQ maps (Eq. 4.14)"),
    "kmeans_vq": ("v", "C5", "k-means one-hot VQ maps"),
    "plain_value_function": ("P", "C7", "value functions"),
    "interpolation_value_function": ("P", "C8", "interpolated value functions"),
    "tile_value_function": ("P", "C6", "tile coding"),
    "zlib": ("<", "0.3", "map + zlib (no random access)"),
    "lzma": (">", "0.5", "map + lzma (no random access)"),
    "zstd": ("^", "0.7", "map + zstd (no random access)"),
}


def pareto(points):
    """Rows not beaten by a smaller-or-equal policy with better -J."""
    g = points.sort_values(["size_bits", "minus_J_steps"])
    best, keep = np.inf, []
    for i, r in g.iterrows():
        if r["minus_J_steps"] < best:
            keep.append(i)
            best = r["minus_J_steps"]
    return points.loc[keep]


def peers(points, path):
    """Every kind on one plot: (a) all points, (b) each kind's Pareto front only."""
    plain = points[points["kind"] == "map"]
    fig, axes = plt.subplots(1, 2, figsize=(14, 5.6), layout="constrained")
    top = _top(plain, 2.0)
    for ax, front in zip(axes, (False, True)):
        for kind, (marker, colour, label) in PEER_STYLE.items():
            g = points[points["kind"] == kind]
            if not len(g):
                continue
            if front:
                g = pareto(g)
            g = g.sort_values("size_bits")
            _clipped(ax, g["size_bits"], g["minus_J_steps"], top, marker=marker, color=colour,
                     ls="-" if front else "none", lw=0.8, ms=4, label=label)
        size_axes(ax, plain)
        ax.set_ylim(top - 2.15, top)
        ax.set_title("(b) each kind's smallest policy for its -J" if front else "(a) every policy",
                     fontsize=9)
    axes[1].legend(fontsize=7, loc="upper right")
    fig.suptitle("What a user would pick instead: every policy on the maps' axes "
                 "(triangles on the top edge are off the scale)")
    return save_figure(fig, path)
