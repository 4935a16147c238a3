"""Figures of the puddle world (thesis ch. 2-4, 7), drawn from computed results."""
from __future__ import annotations

import numpy as np
from matplotlib.colors import ListedColormap, LogNorm
from matplotlib.patches import Rectangle

from .base import (PUDDLE_ACTION_COLOURS, action_legend, panel_grid, per_n_panels,
                   puddle_outline, save_figure, size_axes, uncompressed_curve, plt)


def puddle_value_functions(values: dict, path):
    """Fig. 2.9: V on the grid for each N (n -> V of n*n values)."""
    fig, axes = panel_grid(len(values))
    vmin = min(float(v.min()) for v in values.values())
    for ax, (n, V) in zip(axes, sorted(values.items())):
        im = ax.imshow(V.reshape(n, n), origin="lower", extent=(0, 1, 0, 1), cmap="viridis",
                       vmin=vmin, vmax=0, interpolation="nearest")
        puddle_outline(ax)
        ax.set_title(f"N = {n}$^2$")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    fig.colorbar(im, ax=list(axes), shrink=0.8, label="V [step]")
    fig.suptitle("State-value functions (Fig. 2.9)")
    return save_figure(fig, path)


def map_image(ax, policy, n, terminal=None, title=None, alpha=1.0, outline=True):
    """One puddle-world map: a colour per action, goal cells blank."""
    img = np.asarray(policy).reshape(n, n).astype(float)
    if terminal is not None:
        img = np.where(np.asarray(terminal).reshape(n, n), np.nan, img)
    ax.imshow(img, origin="lower", extent=(0, 1, 0, 1), cmap=ListedColormap(PUDDLE_ACTION_COLOURS),
              vmin=-0.5, vmax=3.5, interpolation="nearest", alpha=alpha)
    if outline:
        puddle_outline(ax)
    if title:
        ax.set_title(title, fontsize=9)
    ax.set_xticks([0, 0.5, 1])
    ax.set_yticks([0, 0.5, 1])


def puddle_maps(policies: dict, path, terminal: dict | None = None):
    """Fig. 2.10: the action of every cell for each N (n -> policy)."""
    fig, axes = panel_grid(len(policies))
    for ax, (n, pol) in zip(axes, sorted(policies.items())):
        map_image(ax, pol, n, None if terminal is None else terminal[n], f"N = {n}$^2$")
    action_legend(fig)
    fig.suptitle("State-action maps (Fig. 2.10); goal cells blank")
    return save_figure(fig, path)


def puddle_trajectories(policy, n, paths: dict, path, terminal=None):
    """Fig. 2.11: paths of the agent over the map (name -> (T, 2) points)."""
    fig, ax = plt.subplots(figsize=(6, 6))
    map_image(ax, policy, n, terminal, alpha=0.45)
    for name, pts in paths.items():
        ax.plot(pts[:, 0], pts[:, 1], "-o", ms=2.5, lw=1.2, color="k")
        ax.annotate(name, pts[0], textcoords="offset points", xytext=(4, 4), fontsize=12,
                    fontweight="bold")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(f"Behaviour of the agent, N = {n}$^2$ (Fig. 2.11)")
    return save_figure(fig, path)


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
    return save_figure(fig, path)


# ----------------------------------------------------------------------------- VQ maps (ch. 3)
MEASURE_STYLE = {"state_value": ("o", "C0", "state-value (Eq. 3.22)"),
                 "difference_count": ("s", "C1", "difference count (Eq. 7.1)"),
                 "control_input": ("^", "C2", "control input (Eq. 7.3)")}


def vq_size_efficiency(table, path, title):
    """Fig. 3.11: per original map, its VQ maps against the uncompressed size-efficiency curve."""
    plain = table[table["kind"] == "uncompressed"]
    vq = table[table["kind"] == "vq"]
    Ns = sorted(vq["N"].unique())
    fig, axes = panel_grid(len(Ns))
    for ax, N in zip(axes, Ns):
        uncompressed_curve(ax, plain)
        g = vq[vq["N"] == N].sort_values("n_codewords")
        ax.plot(g["size_bits"], g["minus_J_steps"], "o-", color="C0", ms=4,
                label=f"VQ maps of N = {int(round(np.sqrt(N)))}$^2$")
        for _, r in g.iterrows():
            if r["n_codewords"] <= 10 or r["n_codewords"] in (16, 32, 64, 128, 256):
                ax.annotate(str(int(r["n_codewords"])), (r["size_bits"], r["minus_J_steps"]),
                            fontsize=6, textcoords="offset points", xytext=(2, 3))
        size_axes(ax, plain)
        ax.legend(fontsize=7)
    fig.suptitle(title)
    return save_figure(fig, path)


def distortion_measures(table, path):
    """Fig. 7.1: the three distortion measures on every N."""
    plain = table[table["distortion"] == "uncompressed"]
    vq = table[table["distortion"] != "uncompressed"]
    Ns = sorted(vq["N"].unique())
    fig, axes = panel_grid(len(Ns))
    for ax, N in zip(axes, Ns):
        uncompressed_curve(ax, plain)
        for m, (marker, colour, label) in MEASURE_STYLE.items():
            g = vq[(vq["N"] == N) & (vq["distortion"] == m)].sort_values("n_codewords")
            if len(g):
                ax.plot(g["size_bits"], g["minus_J_steps"], marker=marker, color=colour, ms=4,
                        lw=0.8, label=label)
        size_axes(ax, plain)
        ax.set_title(f"N = {int(round(np.sqrt(N)))}$^2$", fontsize=9)
        ax.legend(fontsize=6)
    fig.suptitle("Three distortion measures: PNN + Lloyd, horizontal blocking (Fig. 7.1)")
    return save_figure(fig, path)


def _cluster_strip(ax, vqmap, n):
    """The quantisation table of a blocked 2-D map: the codeword of each block."""
    by, bx = vqmap.blocking.blocks_shape
    img = vqmap.omega.reshape(by, bx)
    ax.imshow(img, origin="lower", extent=(0, 1, 0, 1), cmap="tab20", interpolation="nearest",
              vmin=-0.5, vmax=19.5, aspect="auto")
    ax.set_xticks([])
    ax.set_yticks([0, 0.5, 1])


def _codebook_image(ax, vqmap):
    """Codewords as their blocks: rows stacked for row vectors, else side by side."""
    wy, wx = vqmap.blocking.widths
    cmap = ListedColormap(PUDDLE_ACTION_COLOURS)
    labels = [f"c{k}" for k in range(vqmap.n_codewords)]
    if wy == 1:
        ax.imshow(vqmap.codebook.astype(float), origin="lower", cmap=cmap, vmin=-0.5, vmax=3.5,
                  interpolation="nearest", aspect="auto")
        ax.set_xticks([])
        ax.set_yticks(range(vqmap.n_codewords))
        ax.set_yticklabels(labels, fontsize=6)
        return
    cb = vqmap.codebook.reshape(-1, wy, wx)
    img = np.concatenate([np.pad(c.astype(float), ((0, 0), (0, 1)), constant_values=np.nan)
                          for c in cb], axis=1)
    ax.imshow(img, origin="lower", cmap=cmap, vmin=-0.5, vmax=3.5, interpolation="nearest",
              aspect="auto")
    ax.set_yticks([])
    ax.set_xticks([(wx + 1) * k + wx / 2 - 0.5 for k in range(len(cb))])
    ax.set_xticklabels(labels, fontsize=6)


def vq_structure(original, terminal, n, vqmaps: dict, path, title):
    """Fig. 3.10: original map, then per blocking its quantisation table, codebook and policy."""
    rows = len(vqmaps)
    fig = plt.figure(figsize=(12, 3.6 * rows), layout="constrained")
    grid = fig.add_gridspec(rows, 4, width_ratios=[1, 0.35, 1.3, 1])
    for r, (label, vqmap) in enumerate(vqmaps.items()):
        ax = fig.add_subplot(grid[r, 0])
        map_image(ax, original, n, terminal, f"(a) uncompressed, N = {n}$^2$, {2 * n * n} bit")
        ax = fig.add_subplot(grid[r, 1])
        _cluster_strip(ax, vqmap, n)
        ax.set_title(f"(b) quantisation table\n{label}", fontsize=8)
        ax = fig.add_subplot(grid[r, 2])
        _codebook_image(ax, vqmap)
        ax.set_title(f"(b) codebook, N_c = {vqmap.n_codewords}", fontsize=8)
        ax = fig.add_subplot(grid[r, 3])
        map_image(ax, vqmap.to_policy(), n, terminal, f"(c) VQ map, {vqmap.size_bits} bit")
    action_legend(fig)
    fig.suptitle(title)
    return save_figure(fig, path)


def map_pairs(pairs, path, title):
    """Fig. 3.12: columns of (uncompressed map, efficiency-equivalent VQ map)."""
    fig, axes = plt.subplots(2, len(pairs), figsize=(4 * len(pairs), 8), squeeze=False,
                             layout="constrained")
    for k, (top, bottom) in enumerate(pairs):
        for r, (pol, n, term, label) in enumerate((top, bottom)):
            map_image(axes[r, k], pol, n, term, label)
    action_legend(fig)
    fig.suptitle(title)
    return save_figure(fig, path)


def visit_trails(counts: dict, path, title):
    """Fig. 3.13: visit frequencies on a fine grid, darker = more visits."""
    fig, axes = plt.subplots(1, len(counts), figsize=(4.2 * len(counts), 4.4), squeeze=False,
                             layout="constrained")
    for ax, (label, c) in zip(axes[0], counts.items()):
        m = int(round(np.sqrt(c.size)))
        ax.imshow(np.log1p(c.reshape(m, m)), origin="lower", extent=(0, 1, 0, 1), cmap="Greys",
                  interpolation="nearest")
        puddle_outline(ax)
        ax.set_title(label, fontsize=9)
    fig.suptitle(title)
    return save_figure(fig, path)


def measure_maps(original, terminal, n, vqmaps: dict, path, title):
    """Fig. 7.2: one map compressed with each measure, with the cluster of each vector."""
    cols = 1 + len(vqmaps)
    fig = plt.figure(figsize=(4.2 * cols, 4.3), layout="constrained")
    grid = fig.add_gridspec(1, 2 * cols - 1, width_ratios=[1] + [0.12, 1] * len(vqmaps))
    map_image(fig.add_subplot(grid[0, 0]), original, n, terminal, f"(a) N = {n}$^2$ map")
    for k, (label, vqmap) in enumerate(vqmaps.items()):
        _cluster_strip(fig.add_subplot(grid[0, 1 + 2 * k]), vqmap, n)
        ax = fig.add_subplot(grid[0, 2 + 2 * k])
        map_image(ax, vqmap.to_policy(), n, terminal, label)
        ax.set_yticks([])
    action_legend(fig)
    fig.suptitle(title)
    return save_figure(fig, path)


def ratio_limit(table, path):
    """Fig. 4.8: Eq. 4.1 against N_eps, one line per N_c."""
    fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
    groups = list(table.groupby("n_codewords"))
    colours = plt.cm.viridis(np.linspace(0, 0.95, len(groups)))
    for colour, (c, g) in zip(colours, groups):
        g = g.sort_values("n_elements")
        ax.plot(g["n_elements"], g["compression_ratio"], marker=".", color=colour,
                label=f"N_c = {c}")
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("N_eps (elements per vector)")
    ax.set_ylabel("L_VQ / L (Eq. 4.1)")
    N = int(table["N"].iloc[0])
    ax.set_title(f"Limit of the compression ratio, N = {int(round(np.sqrt(N)))}$^2$ (Fig. 4.8)")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3, which="both")
    return save_figure(fig, path)


def vqvi_size_efficiency(table, plain, path):
    """Fig. 4.6: VQ maps before and after value iteration (the better algorithm drawn)."""
    def draw(ax, g):
        ax.plot(g["size_bits"], g["before_minus_J_steps"], "o--", color="C0", ms=4, mfc="none",
                label="VQ maps (Fig. 3.11)")
        ax.plot(g["size_bits"], g["best_minus_J_steps"], "o-", color="C3", ms=4,
                label="after value iteration")
    return per_n_panels(table, plain, path,
                        "VQ maps before and after value iteration for VQ maps (Fig. 4.6)", draw)


def map_row(maps, path, title):
    """Maps side by side: (policy, n, terminal, label) each (Fig. 4.7)."""
    fig, axes = plt.subplots(1, len(maps), figsize=(4.2 * len(maps), 4.6), squeeze=False,
                             layout="constrained")
    for ax, (pol, n, term, label) in zip(axes[0], maps):
        map_image(ax, pol, n, term, label)
    action_legend(fig)
    fig.suptitle(title)
    return save_figure(fig, path)


def dlvq_size_efficiency(table, plain, path):
    """Fig. 4.15: VQ maps after value iteration and their DLVQ maps (same policy, fewer bits)."""
    def draw(ax, g):
        ax.plot(g["size_bits"], g["minus_J_steps"], "o--", color="C0", ms=4, mfc="none",
                label="VQ maps after VI")
        ax.plot(g["dlvq_size_bits"], g["minus_J_steps"], "s-", color="C2", ms=4,
                label="DLVQ maps")
    return per_n_panels(table[table["kind"] == "vq_after_vi"], plain, path,
                        "Double layered VQ maps (Fig. 4.15)", draw)


def value_loss_maps(result, path, title, with_original=True):
    """Fig. 4.1-4.3: maps with changed actions (circled) and, under each, V - V_changed in grey;
    states the changed map may strand (infinite loss) in red."""
    n, maps, losses = result["n"], result["maps"], result["losses"]
    cols = len(maps) + (1 if with_original else 0)
    fig, axes = plt.subplots(2, cols, figsize=(3.6 * cols, 7.0), squeeze=False,
                             layout="constrained")
    finite = np.concatenate([x[np.isfinite(x)] for x in losses])
    vmax = max(float(finite.max()) if finite.size else 1.0, 1e-9)
    col = 0
    if with_original:
        map_image(axes[0, 0], result["policy"], n, result["terminal"], "original map")
        axes[1, 0].set_visible(False)
        col = 1
    for k, (m, loss, changes) in enumerate(zip(maps, losses, result["changes"])):
        label = "; ".join(f"{c['from']}→{c['to']}" for c in changes)
        map_image(axes[0, col + k], m, n, result["terminal"], f"({'abc'[k]}) {label}")
        for c in changes:
            for ax in axes[:, col + k]:
                ax.plot(c["x"], c["y"], "o", ms=9, mfc="none", mec="k", mew=1.5)
        ax = axes[1, col + k]
        img = np.where(np.isfinite(loss), np.maximum(loss, 0.0), np.nan).reshape(n, n)
        # log scale: upstream losses are orders of magnitude below the changed cell's
        im = ax.imshow(np.where(img > 0, img, np.nan), origin="lower", extent=(0, 1, 0, 1),
                       cmap="Greys", norm=LogNorm(vmin=vmax * 1e-4, vmax=vmax, clip=True),
                       interpolation="nearest")
        stranded = ~np.isfinite(loss).reshape(n, n)
        if stranded.any():
            ax.imshow(np.where(stranded, 1.0, np.nan), origin="lower", extent=(0, 1, 0, 1),
                      cmap=ListedColormap(["#d7301f"]), interpolation="nearest")
        puddle_outline(ax)
        total = loss[np.isfinite(loss)].sum()
        ax.set_title(f"loss: {total:.1f} step summed" + (f", {int(stranded.sum())} stranded (red)"
                                                         if stranded.any() else ""), fontsize=8)
    fig.colorbar(im, ax=list(axes[1, col:]), shrink=0.8, label="V − V_changed [step]")
    fig.suptitle(title)
    return save_figure(fig, path)


def blocking_comparison(table, plain, path):
    """Fig. 4.10: horizontal against vertical blocking, one panel per N."""
    def draw(ax, g):
        for kind, style in (("horizontal", "o-"), ("vertical", "s--")):
            sel = g[g["blocking"] == kind]
            ax.plot(sel["size_bits"], sel["minus_J_steps"], style, ms=4, label=kind)
    return per_n_panels(table[table["blocking"].isin(["horizontal", "vertical"])], plain, path,
                        "Horizontal (√N, 1) and vertical (1, √N) blocking (Fig. 4.10)", draw)


def entropy_vs_ratio(table, path):
    """Fig. 4.11: normalised entropy of each blocking against the compression ratio of its
    smallest VQ map meeting a target -J; marks by vector dimension (which axes are blocked)."""
    targets = list(table.groupby(["target_kind", "target_value"], sort=True))
    fig, axes = panel_grid(len(targets))
    for ax, ((kind, value), g) in zip(axes, targets):
        g = g.dropna(subset=["compression_ratio", "normalised_entropy"])
        dims = np.where((g["w_x"] > 1) & (g["w_y"] > 1), "2-D blocks",
                        np.where(g["w_x"] > 1, "rows (w_y = 1)",
                                 np.where(g["w_y"] > 1, "columns (w_x = 1)", "single cells")))
        for label, marker in (("2-D blocks", "o"), ("rows (w_y = 1)", "^"),
                              ("columns (w_x = 1)", "v"), ("single cells", "x")):
            sel = g[dims == label]
            if len(sel):
                ax.plot(sel["normalised_entropy"], sel["compression_ratio"], marker, ls="none",
                        ms=5, label=label)
        goal = g["target_minus_J_steps"].iloc[0] if len(g) else value
        name = (f"-J ≤ {value:.2f}" if kind == "minus_J"
                else f"-J ≤ uncompressed + {value:.2f} = {goal:.2f}")
        ax.set_title(f"{name} ({len(g)} blockings)", fontsize=9)
        ax.set_xlabel("normalised entropy (Eq. 4.4)")
        ax.set_ylabel("compression ratio L_VQ / L")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    N = int(table["N"].iloc[0])
    fig.suptitle(f"Entropy of a blocking and the compression it reached, N = "
                 f"{int(round(np.sqrt(N)))}$^2$ (Fig. 4.11)")
    return save_figure(fig, path)


def wall_share(n, cell, successor, cells, shares, path):
    """Fig. A.1: App. A.2's rule for one successor beyond the wall. ``cell`` and ``successor``
    are (iy, ix); ``cells`` and ``shares`` the wall cells s'_1, s'_2 and their shares of P."""
    w = 1.0 / n
    (iy, ix), (ty, tx) = cell, successor
    c = np.array([(ix + 0.5) * w, (iy + 0.5) * w])
    t = np.array([(tx + 0.5) * w, (ty + 0.5) * w])
    fig, ax = plt.subplots(figsize=(6.4, 6.4), layout="constrained")
    lo = np.floor(np.minimum(c, t) / w).astype(int) - 1
    hi = np.ceil(np.maximum(c, t) / w).astype(int) + 1
    for k in range(lo[0], hi[0] + 1):
        ax.axvline(k * w, color="0.85", lw=0.6)
    for k in range(lo[1], hi[1] + 1):
        ax.axhline(k * w, color="0.85", lw=0.6)
    outside = [(t[0] > 1, ax.axvspan, (1.0, hi[0] * w)), (t[1] > 1, ax.axhspan, (1.0, hi[1] * w)),
               (t[0] < 0, ax.axvspan, (lo[0] * w, 0.0)), (t[1] < 0, ax.axhspan, (lo[1] * w, 0.0))]
    for beyond, span, limits in outside:      # outside the world: grey
        if beyond:
            span(*limits, color="0.9")
    for (cy, cx), share, colour in zip(cells, shares, ("C0", "C1")):
        ax.add_patch(Rectangle((cx * w, cy * w), w, w, color=colour, alpha=0.35))
        ax.annotate(f"share {share:.2f}", ((cx + 0.5) * w, (cy + 0.5) * w), ha="center",
                    va="center", fontsize=9)
    ax.plot(*zip(c, t), "k--", lw=1)
    ax.plot(*c, "ko")
    ax.annotate("s", c, xytext=(6, -12), textcoords="offset points")
    ax.plot(*t, "kx")
    ax.annotate("s' (outside)", t, xytext=(6, 4), textcoords="offset points")
    vertical = t[0] > 1 or t[0] < 0       # which wall the line crosses first
    wall = 1.0 if (t[0] > 1 if vertical else t[1] > 1) else 0.0
    k = 0 if vertical else 1
    s_cross = (wall - c[k]) / (t[k] - c[k])
    p0 = c + s_cross * (t - c)
    along = np.array([0.0, 1.0]) if vertical else np.array([1.0, 0.0])
    p1, p2 = p0 - along * w / 2, p0 + along * w / 2
    ax.plot(*zip(p1, p2), "r-", lw=3)
    for name, p in (("p0", p0), ("p1", p1), ("p2", p2)):
        ax.plot(*p, "r.", ms=8)
        ax.annotate(name, p, xytext=(5, 3), textcoords="offset points", color="r")
    if len(cells) == 2:       # q12: where the wall cells s'_1 and s'_2 meet
        edge = max(cells[0][0], cells[1][0]) if vertical else max(cells[0][1], cells[1][1])
        q = np.array([wall, edge * w]) if vertical else np.array([edge * w, wall])
        ax.plot(*q, "bs", ms=5)
        ax.annotate("q12", q, xytext=(-28, 4), textcoords="offset points", color="b")
    ax.set_xlim(lo[0] * w, hi[0] * w)
    ax.set_ylim(lo[1] * w, hi[1] * w)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(f"Probability share at the wall, N = {n}$^2$ (Fig. A.1, Eq. A.5-A.6)",
                 fontsize=10)
    return save_figure(fig, path)
