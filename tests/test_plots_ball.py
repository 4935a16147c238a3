"""Figures of the going-to-ball task (vqmdp.plots_ball) on the coarse grid and synthetic data."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from vqmdp import plots_ball as pb
from vqmdp.tasks.ball import ACTION_NAMES, GRIDS

GRID = GRIDS["coarse"]
BALL = (0.0, -1200.0)


def _png(path):
    assert path.exists() and path.stat().st_size > 0


def test_field_slice_values_and_nan():
    per_state = np.arange(GRID.n_states, dtype=float)
    xs, ys, v = pb.field_slice(GRID, per_state, BALL, 0.0)
    assert xs.shape == (GRID.n_x,) and ys.shape == (GRID.n_y,)
    assert v.shape == (GRID.n_y, GRID.n_x)
    assert np.isfinite(v).any()
    r = np.hypot(xs[None, :] - BALL[0], ys[:, None] - BALL[1])
    near = r < GRID.r_edges[0]
    assert near.any()  # the cell centre (0, -1080) is 120 mm from the ball
    assert np.isnan(v[near]).all()
    assert np.isnan(v[r >= GRID.r_edges[-1]]).all()
    # finite values are state indices whose (x, y) cell is the drawn one
    _, ny, nt, nr, nph = GRID.shape
    j, i = np.nonzero(np.isfinite(v))
    idx = v[j, i].astype(int)
    assert (idx // (ny * nt * nr * nph) == i).all()
    assert ((idx // (nt * nr * nph)) % ny == j).all()


def test_field_slice_rejects_wrong_length():
    with pytest.raises(ValueError):
        pb.field_slice(GRID, np.zeros(5))


def test_fig6_10(tmp_path):
    deltas = np.concatenate([300.0 * 0.7 ** np.arange(30), [0.0, 0.0]])
    pb.fig6_10(deltas, tmp_path / "f10.png")
    _png(tmp_path / "f10.png")


def test_fig6_11(tmp_path):
    rng = np.random.default_rng(0)
    costs = rng.uniform(0, 40, GRID.n_states)
    costs[::7] = 655.35  # saturated
    pb.fig6_11(GRID, costs, tmp_path / "f11.png", ball_xy=BALL)
    _png(tmp_path / "f11.png")


@pytest.mark.parametrize("title", ["Uncompressed map", "VQ map (Fig. 6.17)"])
def test_fig6_12(tmp_path, title):
    policy = np.random.default_rng(1).integers(0, len(ACTION_NAMES), GRID.n_states)
    pb.fig6_12(GRID, policy, tmp_path / "f12.png", ball_xy=BALL, title=title)
    _png(tmp_path / "f12.png")


def test_action_colours_distinct():
    assert len(set(pb.ACTION_COLOURS)) == len(ACTION_NAMES) == 38


def test_fig6_13(tmp_path):
    T = 12
    traj = np.full((3, T, 3), np.nan)
    for k in range(3):
        n = 5 + 2 * k
        traj[k, :n, 0] = np.linspace(-1500 + 200 * k, 500, n)
        traj[k, :n, 1] = np.linspace(-800, 400 * k - 400, n)
        traj[k, :n, 2] = np.linspace(0, 60 * k, n)
    starts = np.column_stack([traj[:, 0, 0], traj[:, 0, 1], traj[:, 0, 2],
                              [600, 700, 800], [-400, 0, 400]])
    pb.fig6_13(traj, starts, tmp_path / "f13.png")
    _png(tmp_path / "f13.png")


def _grid_df():
    rows = []
    rng = np.random.default_rng(2)
    for b in range(4):
        widths = (1, 1, 3 * (b + 1), 3, 5)
        for nc in (1, 2, 5, 10, 20):
            size = 1000 * nc + 50 * b
            rows.append({"blocking": "w" + "-".join(map(str, widths)),
                         **{f"w_{a}": w for a, w in zip(("x", "y", "theta", "r", "phi"),
                                                        widths)},
                         "n_elements": int(np.prod(widths)), "n_codewords": nc,
                         "size_bits": size, "compression_ratio": size / 100000.0,
                         "entropy": 0.5 + 0.3 * b,
                         "failure_rate_percent": rng.uniform(0, 10),
                         "step_loss": rng.uniform(0, 3)})
    return pd.DataFrame(rows)


def test_fig6_14(tmp_path):
    pb.fig6_14(_grid_df(), [0.1, 0.02], tmp_path / "f14.png")
    _png(tmp_path / "f14.png")


def test_fig6_15(tmp_path):
    df = _grid_df()
    sets = df[df["blocking"].isin(df["blocking"].unique()[:3])].copy()
    sets["set"] = sets["blocking"].map(dict(zip(sets["blocking"].unique(), "ABC")))
    pb.fig6_15(sets, tmp_path / "f15.png")
    _png(tmp_path / "f15.png")


def test_fig6_16(tmp_path):
    rng = np.random.default_rng(3)
    n_x, n_y = 21, 15
    labels = {nc: rng.integers(0, nc, n_x * n_y) for nc in (2, 8, 40, 100)}
    pb.fig6_16(labels, (n_x, n_y), tmp_path / "f16.png")
    _png(tmp_path / "f16.png")
    with pytest.raises(ValueError):
        pb.fig6_16({3: np.zeros(10, int)}, (n_x, n_y), tmp_path / "bad.png")
