"""Figures of any task (vqmdp.experiments.task_vq): size against return."""
from __future__ import annotations

import numpy as np

from .base import panel_grid, save_figure


def size_return(vq, plain, random, score, threshold, path, title):
    """Map size [bit] (log) against mean return (or model value): one curve per blocking,
    the uncompressed map, the random policy and the solved threshold."""
    fig, (ax,) = panel_grid(1, width=5.5, height=4.0)
    label = "mean return" if score == "mean_return" else "mean value on the model"
    for name, rows in vq.groupby("blocking") if len(vq) else []:
        r = rows.sort_values("size_bits")
        ax.plot(r["size_bits"], r[score], marker="o", ms=3, label=f"VQ {name}")
        if "dlvq_size_bits" in r:
            ax.plot(r["dlvq_size_bits"], r[score], ls=":", marker=".", ms=3, alpha=0.6,
                    label=f"DLVQ {name}")
    ax.plot([plain["size_bits"]], [plain[score]], "kD", label="uncompressed")
    if random is not None and score in random and np.isfinite(random[score]):
        ax.axhline(random[score], color="grey", ls="--", lw=1, label="random policy")
    if threshold is not None:
        ax.axhline(threshold, color="tab:red", ls="-.", lw=1, label="solved threshold")
    ax.set_xscale("log")
    ax.set_xlabel("L [bit]")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title, fontsize=10)
    return save_figure(fig, path)

