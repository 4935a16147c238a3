"""Figures of the going-to-ball task (vqmdp.plots.ball) on the coarse grid and synthetic data:
each test reads back the Figure the plot function saved (axes, labels, artists, drawn data)."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp.experiments.ball_vq import at_ratio
from vqmdp.plots import ball as pb
from vqmdp.tasks.ball import ACTION_NAMES, FIELD_X, FIELD_Y, GRIDS

GRID = GRIDS["coarse"]
BALL = (0.0, -1200.0)
FIELD_LIMITS = ((FIELD_X[0] - 100, FIELD_X[1] + 100), (FIELD_Y[0] - 100, FIELD_Y[1] + 100))


def _saved(path):
    assert path.exists() and path.stat().st_size > 0


def _visible_axes(fig):
    return [ax for ax in fig.axes if ax.get_visible()]


def _legend_texts(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def _field_axes(ax):
    """The field frame: its limits, labels and equal aspect."""
    assert ax.get_xlim() == FIELD_LIMITS[0] and ax.get_ylim() == FIELD_LIMITS[1]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [mm]", "y [mm]")
    assert ax.get_aspect() == 1.0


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


def test_fig6_10_draws_the_positive_deltas_on_a_log_scale(tmp_path):
    deltas = np.concatenate([300.0 * 0.7 ** np.arange(30), [0.0, 0.0]])
    fig = pb.fig6_10(deltas, tmp_path / "f10.png")
    _saved(tmp_path / "f10.png")
    (ax,) = fig.axes
    assert ax.get_yscale() == "log"
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("sweep", "max value change [steps]")
    assert "32 sweeps" in ax.get_title()
    curve, one_step, resolution = ax.get_lines()
    # the zero deltas of the last two sweeps cannot be drawn on a log axis: left out
    assert_array_equal(curve.get_xdata(), np.arange(1, 31))
    assert_allclose(curve.get_ydata(), deltas[:30])
    assert one_step.get_ydata()[0] == 1.0 and resolution.get_ydata()[0] == 0.01
    assert _legend_texts(ax) == ["max |ΔC| per sweep", "1 step", "0.01 step (resolution)"]


@pytest.mark.parametrize("saturate", [True, False])
def test_fig6_11_draws_the_slice_and_marks_saturated_cells(tmp_path, saturate):
    rng = np.random.default_rng(0)
    costs = rng.uniform(0, 40, GRID.n_states)
    if saturate:
        costs[::7] = 655.35
    fig = pb.fig6_11(GRID, costs, tmp_path / "f11.png", ball_xy=BALL)
    _saved(tmp_path / "f11.png")
    ax, colorbar = fig.axes
    assert colorbar.get_ylabel() == "cost-to-go [steps]"
    _field_axes(ax)
    _, _, v = pb.field_slice(GRID, costs, BALL, 0.0)
    saturated = np.isfinite(v) & (v >= pb.SATURATED_STEPS)
    assert saturated.any() == saturate
    images = ax.get_images()
    assert len(images) == (2 if saturate else 1)
    shown = images[0].get_array()
    assert shown.shape == (GRID.n_y, GRID.n_x)
    assert tuple(images[0].get_extent()) == pb.FIELD_EXTENT
    # cells outside the state space and saturated cells are blank in the cost image
    assert_array_equal(np.ma.getmaskarray(shown), ~np.isfinite(v) | saturated)
    assert_allclose(shown.compressed(), v[np.isfinite(v) & ~saturated])
    if saturate:
        assert_array_equal(~np.ma.getmaskarray(images[1].get_array()), saturated)
    assert _legend_texts(ax) == ["ball", "goal (2100, 0)", "saturated (≥ 655 steps)",
                                 "outside the state space"]
    ball = [line for line in ax.get_lines() if line.get_label() == "ball"][0]
    assert (ball.get_xdata(), ball.get_ydata()) == BALL


@pytest.mark.parametrize("title", ["Uncompressed map", "VQ map (Fig. 6.17)"])
def test_fig6_12_draws_one_colour_per_action(tmp_path, title):
    policy = np.random.default_rng(1).integers(0, len(ACTION_NAMES), GRID.n_states)
    fig = pb.fig6_12(GRID, policy, tmp_path / "f12.png", ball_xy=BALL, title=title)
    _saved(tmp_path / "f12.png")
    (ax,) = fig.axes
    _field_axes(ax)
    (image,) = ax.get_images()
    _, _, v = pb.field_slice(GRID, policy.astype(float), BALL, 0.0)
    assert_array_equal(np.ma.getmaskarray(image.get_array()), np.isnan(v))
    assert_array_equal(image.get_array().compressed(), v[np.isfinite(v)])
    assert image.get_clim() == (-0.5, len(ACTION_NAMES) - 0.5)
    present = sorted({int(a) for a in v[np.isfinite(v)]})
    assert 1 < len(present) <= len(ACTION_NAMES)
    assert ax.get_title() == f"{title}: {len(present)} distinct actions, phi = 0"
    # ball and goal, then one entry per action that appears, in action order
    assert _legend_texts(ax) == ["ball", "goal (2100, 0)"] + [f"{a}: {ACTION_NAMES[a]}"
                                                               for a in present]


def test_action_colours_distinct():
    assert len(set(pb.ACTION_COLOURS)) == len(ACTION_NAMES) == 38


def test_fig6_13_draws_each_path_with_its_start_and_ball(tmp_path):
    T = 12
    traj = np.full((4, T, 3), np.nan)  # the last trial has no recorded step: not drawn
    for k in range(3):
        n = 5 + 2 * k
        traj[k, :n, 0] = np.linspace(-1500 + 200 * k, 500, n)
        traj[k, :n, 1] = np.linspace(-800, 400 * k - 400, n)
        traj[k, :n, 2] = np.linspace(0, 60 * k, n)
    starts = np.column_stack([np.r_[traj[:3, 0, 0], 0.0], np.r_[traj[:3, 0, 1], 0.0],
                              np.r_[traj[:3, 0, 2], 0.0], [600, 700, 800, 900],
                              [-400, 0, 400, 800]])
    fig = pb.fig6_13(traj, starts, tmp_path / "f13.png")
    _saved(tmp_path / "f13.png")
    (ax,) = fig.axes
    _field_axes(ax)
    assert "Paths of 4 trials" in ax.get_title()
    goal, *per_trial, balls = ax.get_lines()
    assert goal.get_label() == "goal" and balls.get_label() == "ball"
    assert len(per_trial) == 2 * 3  # a path and its start square for each drawn trial
    for k in range(3):
        path, start = per_trial[2 * k], per_trial[2 * k + 1]
        n = 5 + 2 * k
        assert_allclose(path.get_xdata(), traj[k, :n, 0])
        assert_allclose(path.get_ydata(), traj[k, :n, 1])
        assert (start.get_xdata()[0], start.get_ydata()[0]) == (traj[k, 0, 0], traj[k, 0, 1])
        assert path.get_color() == start.get_color()
    assert len(ax.collections) == 3  # one set of heading arrows per drawn trial
    assert_allclose(balls.get_xdata(), starts[:, 3])
    assert_allclose(balls.get_ydata(), starts[:, 4])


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


def test_fig6_14_one_column_per_ratio_one_point_per_blocking(tmp_path):
    grid_df = _grid_df()
    picks = {r: at_ratio(grid_df, r) for r in (0.1, 0.02)}
    fig = pb.fig6_14(picks, tmp_path / "f14.png")
    _saved(tmp_path / "f14.png")
    assert len(fig.axes) == 4
    axes = np.array(fig.axes).reshape(2, 2)  # (loss, failure) rows x ratio columns
    for col, (ratio, pick) in enumerate(picks.items()):
        assert f"ratio ≤ {ratio:g} ({len(pick)} blockings)" in axes[0, col].get_title()
        for ax, y, label in ((axes[0, col], "step_loss", "step loss [steps]"),
                             (axes[1, col], "failure_rate_percent", "failure rate [%]")):
            (points,) = ax.get_lines()
            assert_allclose(points.get_xdata(), pick["entropy"])
            assert_allclose(points.get_ydata(), pick[y])
            assert (ax.get_xlabel(), ax.get_ylabel()) == ("entropy", label)
    assert [len(pick) for pick in picks.values()] == [4, 4]  # every blocking has a map in


def test_fig6_15_one_curve_per_set_sorted_by_ratio(tmp_path):
    df = _grid_df()
    sets = df[df["blocking"].isin(df["blocking"].unique()[:3])].copy()
    sets["set"] = sets["blocking"].map(dict(zip(sets["blocking"].unique(), "ABC")))
    sets = sets.sample(frac=1.0, random_state=0)  # the figure sorts each set itself
    fig = pb.fig6_15(sets, tmp_path / "f15.png")
    _saved(tmp_path / "f15.png")
    failure, loss = fig.axes
    for ax, y, label in ((failure, "failure_rate_percent", "failure rate [%]"),
                         (loss, "step_loss", "step loss [steps]")):
        assert ax.get_xscale() == "log" and ax.get_ylabel() == label
        lines = ax.get_lines()
        assert [line.get_label() for line in lines] == [f"set {s} ({b})" for s, b in
                                                        zip("ABC", df["blocking"].unique())]
        for line, (_, rows) in zip(lines, sets.groupby("set", sort=True)):
            rows = rows.sort_values("compression_ratio")
            assert_allclose(line.get_xdata(), rows["compression_ratio"])
            assert_allclose(line.get_ydata(), rows[y])


def test_fig6_16_one_panel_per_n_c_largest_first(tmp_path):
    rng = np.random.default_rng(3)
    n_x, n_y = 21, 15
    labels = {nc: rng.integers(0, nc, n_x * n_y) for nc in (2, 8, 40, 100)}
    fig = pb.fig6_16(labels, (n_x, n_y), tmp_path / "f16.png")
    _saved(tmp_path / "f16.png")
    assert len(fig.axes) == 6  # two rows of three, the last two cells hidden
    shown = _visible_axes(fig)
    assert [ax.get_title().split(" (")[0] for ax in shown] == [f"N_c = {c}"
                                                                for c in (100, 40, 8, 2)]
    for ax, nc in zip(shown, (100, 40, 8, 2)):
        (image,) = ax.get_images()
        drawn = np.asarray(image.get_array())
        assert drawn.shape == (n_y, n_x)
        used = np.unique(labels[nc]).size
        assert ax.get_title() == f"N_c = {nc} ({used} clusters used)"
        # clusters renumbered by first appearance along the vector index (i_x * n_y + i_y)
        assert sorted(np.unique(drawn)) == list(range(used))
        assert drawn.T.ravel()[0] == 0
        assert_array_equal(drawn.T.ravel() == drawn.T.ravel()[0], labels[nc] == labels[nc][0])
        assert tuple(image.get_extent()) == pb.FIELD_EXTENT
    with pytest.raises(ValueError):
        pb.fig6_16({3: np.zeros(10, int)}, (n_x, n_y), tmp_path / "bad.png")
