"""Figures of the Acrobot height task (thesis Fig. 5.2-5.5, 5.7-5.12, 5.14-5.16)."""
from __future__ import annotations

import numpy as np

from ..sim import acrobot as sim
from ..tasks.acrobot import AcrobotParams
from .base import plt, save_figure

# black +1, grey 0, white -1 N m, as the thesis draws its maps
TORQUE_GREYS = {0: 1.0, 1: 0.5, 2: 0.0}


def torque_image(actions):
    return np.vectorize(TORQUE_GREYS.get)(np.asarray(actions)).astype(float)


def velocity_slice(grid, array, i1, i2):
    k = (i1 * grid.n_theta2 + i2) * grid.slice_size
    return np.asarray(array[k:k + grid.slice_size]).reshape(grid.n_dtheta1, grid.n_dtheta2)


def velocity_extent(grid):
    v1, v2 = np.rad2deg(grid.velocity_limits)
    return (-v2, v2, -v1, v1)


def slices(grid, policy, V, title, path, theta1_deg, theta2_deg):
    """Fig. 5.2 / 5.3: map (torque grey levels) and V (white 0 s, black <= -60 s) of slices
    ([theta1], [theta2]) over the (theta1_dot, theta2_dot) plane."""
    w = 360 / grid.n_theta1
    i1 = int(theta1_deg // w)
    cells = [int(t // (360 / grid.n_theta2)) for t in theta2_deg]
    fig, axes = plt.subplots(len(cells), 2, figsize=(6.0, 1.9 * len(cells)), squeeze=False,
                             layout="constrained")
    for row, i2 in zip(axes, cells):
        ext = velocity_extent(grid)
        row[0].imshow(torque_image(velocity_slice(grid, policy, i1, i2)), cmap="gray", vmin=0, vmax=1,
                      origin="lower", extent=ext, aspect="auto", interpolation="nearest")
        row[1].imshow(np.clip(velocity_slice(grid, V, i1, i2), -60, 0), cmap="gray", vmin=-60, vmax=0,
                      origin="lower", extent=ext, aspect="auto", interpolation="nearest")
        lo = i2 * 360 / grid.n_theta2
        row[0].set_ylabel(f"θ2 ∈ [{lo:.0f}, {lo + 360 / grid.n_theta2:.0f})\nθ̇1 [deg/s]",
                          fontsize=7)
        for ax in row:
            ax.tick_params(labelsize=6)
    axes[0, 0].set_title("map (black +1, grey 0, white −1 N m)", fontsize=8)
    axes[0, 1].set_title("V (white 0 s, black ≤ −60 s)", fontsize=8)
    axes[-1, 0].set_xlabel("θ̇2 [deg/s]", fontsize=7)
    axes[-1, 1].set_xlabel("θ̇2 [deg/s]", fontsize=7)
    fig.suptitle(f"Slices at θ1 ∈ [{i1 * w:.0f}, {(i1 + 1) * w:.0f}) deg: {title}", fontsize=9)
    return save_figure(fig, path)


def _poses(ax, state, params, colour, alpha):
    t1, t2 = state[0], state[1]
    x1, y1 = params.l1 * np.sin(t1), -params.l1 * np.cos(t1)
    x2, y2 = x1 + params.l2 * np.sin(t1 + t2), y1 - params.l2 * np.cos(t1 + t2)
    ax.plot([0, x1, x2], [0, y1, y2], "-", color=colour, alpha=alpha, lw=0.8)


def motion(grid, policy, start_deg, title, path, params=None):
    """Fig. 5.4 / 5.5: poses every 0.2 s in panels of equal time, and the height record."""
    params = params or AcrobotParams()
    start = np.deg2rad(np.asarray(start_deg, dtype=float))
    tr = sim.trajectory(grid, policy, start, max_time=120.0, params=params)
    t, x = tr["t_s"], tr["state"]
    every = 10                                             # one pose per decision (0.2 s)
    panels = max(1, int(np.ceil(t[-1] / 4.0)))
    fig = plt.figure(figsize=(12, 2.4 + 1.9 * int(np.ceil(panels / 6))), layout="constrained")
    grid_spec = fig.add_gridspec(int(np.ceil(panels / 6)) + 1, 6)
    for p in range(panels):
        ax = fig.add_subplot(grid_spec[p // 6, p % 6])
        sel = np.flatnonzero((t >= 4.0 * p) & (t < 4.0 * (p + 1)))[::every]
        for k, i in enumerate(sel):
            _poses(ax, x[i], params, "k", min(1.0, 0.2 + 0.8 * k / max(1, len(sel) - 1)))
        ax.axhline(1.9, color="C3", lw=0.6, ls="--")
        ax.set_xlim(-2.1, 2.1)
        ax.set_ylim(-2.1, 2.1)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f"{4 * p:.0f}–{min(4 * (p + 1), t[-1]):.1f} s", fontsize=7)
    ax = fig.add_subplot(grid_spec[-1, :])
    ax.plot(t, tr["y2"], "k-", lw=0.8)
    ax.axhline(1.9, color="C3", lw=0.6, ls="--", label="h = 1.9 m")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("y2 [m]")
    ax.legend(fontsize=7)
    reached = tr["y2"][-1] >= sim.HEIGHT
    fig.suptitle(f"{title}: " + (f"reaches h at {t[-1]:.2f} s" if reached
                                 else f"does not reach h in {t[-1]:.0f} s"), fontsize=10)
    return save_figure(fig, path, dpi=120)


def records(grid, policies: dict, starts_deg, path, params=None):
    """Fig. 5.14: torque and height records of each (map, start) pair."""
    params = params or AcrobotParams()
    pairs = [(name, pol, s) for name, pol in policies.items() for s in starts_deg]
    fig, axes = plt.subplots(len(pairs), 1, figsize=(10, 1.9 * len(pairs)), squeeze=False,
                             layout="constrained")
    for ax, (name, pol, s) in zip(axes[:, 0], pairs):
        tr = sim.trajectory(grid, pol, np.deg2rad(np.asarray(s, float)), max_time=120.0,
                            params=params)
        ax.plot(tr["t_s"], tr["y2"], "k-", lw=0.8, label="y2 [m]")
        ax.step(tr["t_s"], tr["torque"], "C0-", lw=0.6, where="post", label="τ [N m]")
        ax.axhline(1.9, color="C3", lw=0.6, ls="--")
        ax.set_ylim(-2.2, 2.2)
        ax.set_title(f"{name} map from {tuple(s)} deg: {tr['t_s'][-1]:.2f} s", fontsize=8)
        ax.legend(fontsize=6, loc="lower left")
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle("Torque and height records (Fig. 5.14)")
    return save_figure(fig, path, dpi=120)


def vq_map(grid, vqmap, path, title):
    """Fig. 5.7-5.12, 5.16: quantisation table over (theta1, theta2) and the codewords as
    (theta1_dot, theta2_dot) images."""
    Nc = vqmap.n_codewords
    cols = min(8, Nc)
    rows = int(np.ceil(Nc / cols))
    fig = plt.figure(figsize=(2.0 * cols + 3.5, 1.7 * rows + 0.6), layout="constrained")
    spec = fig.add_gridspec(rows, cols + 2)
    ax = fig.add_subplot(spec[:, :2])
    table = vqmap.omega.reshape(grid.n_theta1 // 2, grid.n_theta2)
    im = ax.imshow(table.T, origin="lower", extent=(0, 180, 0, 360), aspect="auto",
                   cmap="tab20" if Nc <= 20 else "viridis", interpolation="nearest")
    ax.set_xlabel("θ1 [deg]")
    ax.set_ylabel("θ2 [deg]")
    ax.set_title("(a) quantisation table", fontsize=8)
    if Nc > 1:
        fig.colorbar(im, ax=ax, shrink=0.7, label="codeword")
    for c in range(Nc):
        a = fig.add_subplot(spec[c // cols, 2 + c % cols])
        a.imshow(torque_image(vqmap.codebook[c].reshape(grid.n_dtheta1, grid.n_dtheta2)),
                 cmap="gray", vmin=0, vmax=1, origin="lower", extent=velocity_extent(grid),
                 aspect="auto", interpolation="nearest")
        a.set_xticks([])
        a.set_yticks([])
        a.set_title(f"{c}", fontsize=6)
    fig.suptitle(f"{title}: (b) representative vectors over (θ̇2, θ̇1) "
                 f"(black +1, grey 0, white −1 N m), {vqmap.size_bits:,} bit", fontsize=9)
    return save_figure(fig, path, dpi=110)


def vq_vs_maps(vq_table, maps_table, path):
    """Fig. 5.15: average time against size, VQ maps beside the maps of Table 5.4."""
    fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
    m = maps_table[maps_table["successes"] > 0]
    ax.plot(m["size_bits"], m["avg_time_s"], "kD", label="maps (Table 5.4)")
    for _, r in m.iterrows():
        ax.annotate(r["map"], (r["size_bits"], r["avg_time_s"]), fontsize=7,
                    textcoords="offset points", xytext=(4, 3))
    v = vq_table.sort_values("size_bits")
    ax.plot(v["size_bits"], v["avg_time_s"], "o-", color="C0", ms=4, label="VQ maps")
    for _, r in v.iterrows():
        ax.annotate(f"{int(r['n_codewords'])}", (r["size_bits"], r["avg_time_s"]), fontsize=6,
                    textcoords="offset points", xytext=(2, -9))
    ax.plot(v["thesis_size_bits"], v["thesis_avg_time_s"], "s--", color="C1", mfc="none", ms=4,
            label="thesis VQ maps (Table 5.6)")
    ax.set_xscale("log")
    ax.set_xlabel("size [bit]")
    ax.set_ylabel("average time to h [s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("VQ maps against uncompressed maps (Fig. 5.15)", fontsize=10)
    return save_figure(fig, path)


def measure_codewords(grid, codewords: dict, path):
    """Fig. 7.3: the N_c = 1 representative vector under each distortion measure."""
    fig, axes = plt.subplots(1, len(codewords), figsize=(3.6 * len(codewords), 3.4),
                             squeeze=False, layout="constrained")
    for ax, (label, vector) in zip(axes[0], codewords.items()):
        ax.imshow(torque_image(np.asarray(vector).reshape(grid.n_dtheta1, grid.n_dtheta2)),
                  cmap="gray", vmin=0, vmax=1, origin="lower", extent=velocity_extent(grid),
                  aspect="auto", interpolation="nearest")
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("θ̇2 [deg/s]", fontsize=8)
        ax.set_ylabel("θ̇1 [deg/s]", fontsize=8)
    fig.suptitle("N_c = 1 maps by three distortion measures (Fig. 7.3; black +1, grey 0, "
                 "white −1 N m)", fontsize=9)
    return save_figure(fig, path)


def measure_times(table, path):
    """Fig. 7.4: average time of the VQ maps of each measure against N_c."""
    fig, ax = plt.subplots(figsize=(6.5, 4.2), layout="constrained")
    for k, m in enumerate(("state_value", "difference_count", "control_input")):
        col = f"{m}_avg_time_s"
        if col in table:
            ax.plot(table["n_codewords"], table[col], "o-", color=f"C{k}", ms=4,
                    label=m.replace("_", " "))
            ax.plot(table["n_codewords"], table[f"thesis_{m}_avg_time_s"], "s--", color=f"C{k}",
                    mfc="none", ms=4, lw=0.7, label=f"thesis, {m.replace('_', ' ')}")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("N_c")
    ax.set_ylabel("average time to h [s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("VQ maps by three distortion measures (Fig. 7.4)", fontsize=10)
    return save_figure(fig, path)


def typical_motions(examples: dict, path, params=None):
    """Fig. 5.6: one panel per kind of motion (kind -> (trial, first, last, start_deg)), the
    poses of that half cycle every decision, darker later."""
    params = params or AcrobotParams()
    fig, axes = plt.subplots(1, len(examples), figsize=(3.0 * len(examples), 3.4), squeeze=False,
                             layout="constrained")
    for ax, (kind, (trial, first, last, start)) in zip(axes[0], examples.items()):
        picks = np.arange(first, last + 1, 10)                 # one pose per decision (0.2 s)
        for k, i in enumerate(picks):
            _poses(ax, trial["state"][i], params, "k", min(1.0, 0.2 + 0.8 * k / max(1, len(picks) - 1)))
        ax.axhline(sim.HEIGHT, color="C3", lw=0.6, ls="--")
        ax.set_xlim(-2.1, 2.1)
        ax.set_ylim(-2.1, 2.1)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        t = trial["t_s"]
        ax.set_title(f"{kind}\nfrom ({', '.join(f'{v:g}' for v in start[:2])}, 0, 0) deg, "
                     f"{t[first]:.1f}-{t[last]:.1f} s", fontsize=7)
    fig.suptitle("Typical motions with the state-action map (Fig. 5.6)", fontsize=10)
    return save_figure(fig, path, dpi=120)
