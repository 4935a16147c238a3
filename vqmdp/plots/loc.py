"""Figures of localisation (App. B) and of the going-to-ball trials under the protocol mode
(Fig. 6.18)."""
from __future__ import annotations

import numpy as np

from .ball import BALL_COLOUR, field_frame
from .base import panel_grid, plt, save_figure


def particles_and_errors(traces: dict, landmarks, kidnap_step: int, path):
    """Top: the particles of each variant just before a kidnap, right after it and five steps
    later, on the field with the landmarks and the true pose; bottom: position error over time."""
    variants = list(traces)
    fig, axes = plt.subplots(2, len(variants), figsize=(3.6 * len(variants), 6.2),
                             layout="constrained", squeeze=False)
    labels = ("before the kidnap", "just after", "5 steps later")
    for j, v in enumerate(variants):
        out = traces[v]
        ax = axes[0, j]
        field_frame(ax, goal=False)
        ax.plot(landmarks[:, 0], landmarks[:, 1], "^", color="k", ms=6, ls="none")
        for s, (colour, lab) in enumerate(zip(("C0", "C3", "C2"), labels)):
            p = out["snapshots"][s]
            ax.plot(p[0], p[1], ".", color=colour, ms=1.5, alpha=0.5, label=lab)
            t = kidnap_step - 1 + (s > 0) + 5 * (s == 2)
            tx, ty, tt = out["true"][t]
            ax.quiver([tx], [ty], [np.cos(np.radians(tt))], [np.sin(np.radians(tt))],
                      color=colour, scale_units="inches", scale=3.0, width=0.008)
        ax.set_title(f"{v}: particles (black triangles: landmarks)", fontsize=8)
        if j == 0:
            ax.legend(fontsize=6, loc="lower left", markerscale=5)
        ax2 = axes[1, j]
        ax2.semilogy(np.maximum(out["errors"][:, 0], 1.0), lw=1.0)
        ax2.axvline(kidnap_step, color="k", ls=":", lw=0.8)
        ax2.set_xlabel("step")
        ax2.set_ylabel("position error [mm]")
        ax2.set_title(f"{v}: error, kidnap at step {kidnap_step}", fontsize=9)
    return save_figure(fig, path, dpi=110)


def fig6_18(panels, path, arrows: int = 4):
    """Fig. 6.18: per (map, condition) panel, the paths of a few trials (robot start as a
    square, ball as an orange dot, arrows for the heading; a dashed path failed)."""
    fig, axes = panel_grid(len(panels), width=4.6, height=3.4)
    if len(panels) == 8:  # two maps by four conditions: one map a row
        plt.close(fig)
        fig, grid = plt.subplots(2, 4, figsize=(18.4, 6.8), layout="constrained")
        axes = grid.ravel()
    for ax, (title, starts, traj, success) in zip(axes, panels):
        field_frame(ax)
        for k, tr in enumerate(traj):
            tr = tr[np.isfinite(tr).all(axis=1)]
            if tr.shape[0] == 0:
                continue
            colour = f"C{k % 10}" if k % 10 != 1 else "C9"
            ax.plot(tr[:, 0], tr[:, 1], "-" if success[k] else "--", color=colour, lw=1.0)
            ax.plot(tr[0, 0], tr[0, 1], "s", color=colour, ms=4)
            at = np.unique(np.linspace(0, tr.shape[0] - 1, min(arrows, tr.shape[0])).astype(int))
            t = np.radians(tr[at, 2])
            ax.quiver(tr[at, 0], tr[at, 1], np.cos(t), np.sin(t), color=colour, angles="xy",
                      scale_units="inches", scale=4.0, width=0.005)
        ax.plot(starts[:, 3], starts[:, 4], "o", color=BALL_COLOUR, mec="k", ms=6, ls="none")
        ax.set_title(title, fontsize=9)
    fig.suptitle("Trajectories, protocol mode, exact sensing (Fig. 6.18; dashed: failed)",
                 fontsize=10)
    return save_figure(fig, path, dpi=110)
