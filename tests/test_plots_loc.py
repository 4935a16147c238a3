"""Figures of localisation and of the protocol trials (vqmdp.plots.loc) on synthetic data:
each test reads back the Figure the plot function saved."""
from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

from vqmdp.plots import loc as pl


def _trace(rng, T=12, N=50):
    true = np.column_stack([np.linspace(0, 500, T), np.zeros(T), np.zeros(T)])
    err = np.column_stack([rng.uniform(1, 1000, T), rng.uniform(0, 30, T)])
    snaps = rng.uniform(-1000, 1000, (3, 3, N))
    return {"true": true, "estimate": true, "errors": err, "counts": np.zeros((T, 2)),
            "snapshots": snaps}


def test_particles_and_errors_draws_each_variant(tmp_path):
    rng = np.random.default_rng(0)
    traces = {"uniform": _trace(rng), "blend": _trace(rng)}
    lms = np.array([[-2100.0, 1450.0], [2100.0, 0.0]])
    fig = pl.particles_and_errors(traces, lms, 5, tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 0
    assert len(fig.axes) == 4
    top, bottom = fig.axes[0], fig.axes[2]
    # the three particle sets of the first variant, drawn as they were given
    dots = [l for l in top.get_lines() if l.get_marker() == "."]
    assert len(dots) == 3
    assert_allclose(dots[0].get_xdata(), traces["uniform"]["snapshots"][0][0])
    assert_allclose(bottom.get_lines()[0].get_ydata(), traces["uniform"]["errors"][:, 0])
    assert "kidnap at step 5" in bottom.get_title()


def test_fig6_18_draws_paths_dashed_when_failed(tmp_path):
    starts = np.array([[0.0, 0.0, 0.0, 1750.0, 0.0], [0.0, 500.0, 0.0, 1750.0, 200.0]])
    traj = np.full((2, 5, 3), np.nan)
    traj[0, :3] = [[0, 0, 0], [113, 0, 0], [226, 0, 0]]
    traj[1, :2] = [[0, 500, 0], [0, 600, 90]]
    panels = [(f"panel {k}", starts, traj, np.array([True, False])) for k in range(8)]
    fig = pl.fig6_18(panels, tmp_path / "f.png")
    assert (tmp_path / "f.png").stat().st_size > 0
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 8 and axes[3].get_title() == "panel 3"
    paths = [l for l in axes[0].get_lines() if l.get_linestyle() in ("-", "--")
             and len(l.get_xdata()) > 1 and l.get_label() != "goal"]
    assert [l.get_linestyle() for l in paths] == ["-", "--"]
    assert_allclose(paths[0].get_xdata(), [0, 113, 226])
