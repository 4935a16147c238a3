"""vqmdp.baselines.tilecoding: five tilings of the puddle world, value iteration on each, the
superposed value function and its size (Sec. 2.4.2, Fig. 2.14, Eq. 2.22)."""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy import integrate
from scipy.stats import norm

from conftest import dense_row, ref_penalty
from vqmdp import dp
from vqmdp.baselines import tilecoding as tc
from vqmdp.baselines import valuefn as vfn
from vqmdp.grid import Axis, Grid
from vqmdp.sim import puddle as sim
from vqmdp.tasks import puddle


# ----------------------------------------------------------------------------- geometry, size
def test_size_eq_2_22_by_hand():
    assert tc.tile_size_bits(2, 1) == 4 + 4 * 9                 # Fig. 2.14's N_tile = 2^2
    assert tc.tile_size_bits(20, 8) == (400 + 4 * 441) * 8       # 17,312
    assert tc.tile_size_bits(200, 16) == (40_000 + 4 * 201 ** 2) * 16


def test_layer_edges_by_hand():
    assert_allclose(tc.layer_edges(2, 0.0), [0.0, 0.5, 1.0])
    assert_allclose(tc.layer_edges(2, 0.2), [0.0, 0.4, 0.9, 1.0])   # one more interval
    assert_allclose(tc.layer_edges(2, 0.8), [0.0, 0.1, 0.6, 1.0])
    for bad in (-0.1, 1.0):
        with pytest.raises(ValueError, match="shift"):
            tc.layer_edges(4, bad)


@pytest.mark.parametrize("n", [1, 2, 3, 7])
def test_five_tilings_cut_every_cell_into_25_pseudo_cells(n):
    edges = np.unique(np.round(np.concatenate(
        [tc.layer_edges(n, sx) for sx, _ in tc.THESIS_SHIFTS]), 12))
    assert_allclose(edges, np.arange(5 * n + 1) / (5 * n), atol=1e-12)
    assert [tc.layer_edges(n, s).size - 1 for s, _ in tc.THESIS_SHIFTS] == [n] + [n + 1] * 4


# ----------------------------------------------------------------------------- layer MDPs
@pytest.mark.parametrize("n", [10, 13])
def test_unshifted_layer_is_the_puddle_model(n):
    ref = puddle.build_model(n).to_sparse()
    mine = tc.build_layer_mdp(tc.layer_edges(n, 0), tc.layer_edges(n, 0), 1.0 / n)
    assert mine.n_states == ref.n_states
    assert_array_equal(mine.terminal, ref.terminal)
    assert_allclose(mine.reward, ref.reward, atol=1e-12)
    assert_allclose(mine.dropped, ref.dropped, atol=1e-12)
    worst = max(np.abs(dense_row(ref, s, a) - dense_row(mine, s, a)).max()
                for s in range(n * n) for a in range(4))
    assert worst < 1e-13


def _ref_interval_prob(a, b, c, d, u, s=puddle.SIGMA):
    """Eq. 2.17 on one axis by numerical integration over the source interval."""
    f = lambda x: norm.cdf((d - x - u) / s) - norm.cdf((c - x - u) / s)  # noqa: E731
    return integrate.quad(f, a, b, epsabs=1e-14, epsrel=1e-12, limit=200)[0] / (b - a)


def _ref_layer_row(xe, ye, w, s, a, eta=1e-7):
    """Row (s, a) of a tiling: per-axis integrals over in-world cells and out-of-world cells of
    width w beyond the walls, cut at eta and renormalised, then App. A.2 for the outside mass
    (each wall cell takes the part of a width-w segment nearest to it)."""
    mx, my = xe.size - 1, ye.size - 1
    iy, ix = divmod(s, mx)
    ux, uy = puddle.CONTROLS[a]

    def axis(e, i, u):
        ivs = [(-(k + 1) * w, -k * w, -k - 1) for k in range(8)]
        ivs += [(e[j], e[j + 1], j) for j in range(e.size - 1)]
        ivs += [(1 + k * w, 1 + (k + 1) * w, e.size - 1 + k) for k in range(8)]
        probs = {j: _ref_interval_prob(e[i], e[i + 1], lo, hi, u) for lo, hi, j in ivs}
        probs = {j: p for j, p in probs.items() if p >= eta}
        tot = sum(probs.values())
        centre = {j: 0.5 * (lo + hi) for lo, hi, j in ivs}
        return {j: p / tot for j, p in probs.items()}, centre

    px, cxs = axis(xe, ix, ux)
    py, cys = axis(ye, iy, uy)
    c = np.array([0.5 * (xe[ix] + xe[ix + 1]), 0.5 * (ye[iy] + ye[iy + 1])])
    row = np.zeros(mx * my)
    for ty, qy in py.items():
        for tx, qx in px.items():
            p = qx * qy
            if 0 <= tx < mx and 0 <= ty < my:
                row[ty * mx + tx] += p
                continue
            t = np.array([cxs[tx], cys[ty]])
            hits = []
            for k, (j, m) in enumerate(((tx, mx), (ty, my))):
                if j >= m:
                    hits.append(((1.0 - c[k]) / (t[k] - c[k]), k, m - 1))
                elif j < 0:
                    hits.append(((0.0 - c[k]) / (t[k] - c[k]), k, 0))
            tau, k, fixed = min(hits)
            mid = (c + tau * (t - c))[1 - k]
            e = ye if k == 0 else xe
            for j in range(e.size - 1):
                lo = -np.inf if j == 0 else e[j]
                hi = np.inf if j == e.size - 2 else e[j + 1]
                share = (min(mid + w / 2, hi) - max(mid - w / 2, lo)) / w
                if share > 0:
                    row[j * mx + fixed if k == 0 else fixed * mx + j] += share * p
    return row


def test_shifted_layer_rows_against_integration():
    n = 5
    xe, ye = tc.layer_edges(n, 0.2), tc.layer_edges(n, 0.6)   # uneven cells on both axes
    mdp = tc.build_layer_mdp(xe, ye, 1.0 / n)
    mx = xe.size - 1
    assert mdp.n_states == 36
    free = ~mdp.terminal
    assert_allclose(mdp.row_sums()[free], 1.0, atol=1e-12)
    for iy, ix in [(0, 0), (0, 3), (2, 0), (2, 2), (5, 5), (4, 5), (5, 1), (3, 4)]:
        s = iy * mx + ix
        if mdp.terminal[s]:
            continue
        for a in range(4):
            assert_allclose(dense_row(mdp, s, a), _ref_layer_row(xe, ye, 1.0 / n, s, a),
                            atol=1e-9, err_msg=f"cell ({iy}, {ix}), action {a}")


def test_shifted_layer_rewards_finals_and_noise_free_moves():
    n = 10
    xe = ye = tc.layer_edges(n, 0.4)
    mdp = tc.build_layer_mdp(xe, ye, 0.1, reward_points_per_axis=4)
    mx = xe.size - 1
    # final: cells whose centre lies in X_f = (0.9, 1)^2: [0.86, 0.96) (centre 0.91) and
    # [0.96, 1) on each axis; wholly inside X_f: only [0.96, 1)^2
    assert_array_equal(np.flatnonzero(mdp.terminal), [9 * mx + 9, 9 * mx + 10, 10 * mx + 9,
                                                       10 * mx + 10])
    assert_array_equal(np.flatnonzero(tc.layer_final_states(xe, ye, "inside")), [10 * mx + 10])
    with pytest.raises(ValueError, match="final rule"):
        tc.layer_final_states(xe, ye, "majority")
    for n_ in (10, 20, 40):   # on the thesis's own grids both rules are puddle.final_states
        e = tc.layer_edges(n_, 0.0)
        for rule in tc.FINAL_RULES:
            assert_array_equal(tc.layer_final_states(e, e, rule), puddle.final_states(n_))
    # rewards: mean penalty over a 4 x 4 pattern of the cut cell (Eq. 2.18)
    s = 7 * mx + 4
    xs = xe[4] + (np.arange(4) + 0.5) / 4 * (xe[5] - xe[4])
    ys = ye[7] + (np.arange(4) + 0.5) / 4 * (ye[8] - ye[7])
    X, Y = np.meshgrid(xs, ys)
    assert mdp.reward[s, 0] == pytest.approx(-1.0 - ref_penalty(X, Y).mean(), abs=1e-12)
    # without noise a step of 0.05 from a full cell of width 0.1 lands half in the next cell
    quiet = tc.build_layer_mdp(xe, ye, 0.1, params=puddle.PuddleParams(sigma=0.0))
    row = dense_row(quiet, 4 * mx + 4, 1)                         # a_right from cell (4, 4)
    assert_allclose(row[[4 * mx + 4, 4 * mx + 5]], [0.5, 0.5], atol=1e-12)
    assert row.sum() == pytest.approx(1.0)


# ----------------------------------------------------------------------------- tile coding
@pytest.fixture(scope="module")
def plain10():
    return dp.value_iteration(puddle.build_model(10), theta=1e-9)


def test_one_layer_tile_coding_is_plain_value_iteration(plain10):
    one = tc.tile_coding(10, shifts=[(0.0, 0.0)], theta=1e-9)
    assert one.n_layers == 1 and one.converged == [True]
    assert_allclose(one.values[0], plain10.V, atol=1e-7)
    # the same rows as the materialised puddle model: the same sweeps (Fig. 2.5, state order)
    sparse = dp.value_iteration(puddle.build_model(10).to_sparse(), theta=1e-9)
    assert one.sweeps[0] == sparse.sweeps
    assert_allclose(one.values[0], sparse.V, atol=1e-11)
    pts = np.random.default_rng(0).random((300, 2))
    assert_allclose(one.value_function()(pts), vfn.table(plain10.V, 10)(pts), atol=1e-7)
    assert one.size_bits(8) == 100 * 8


@pytest.fixture(scope="module")
def tiles10(plain10):
    return tc.tile_coding(10, layer_values={0: plain10.V})


def test_layer_values_are_reused_and_checked(tiles10, plain10):
    assert tiles10.sweeps[0] == 0 and tiles10.values[0] is not None
    assert_array_equal(tiles10.values[0], plain10.V)
    assert all(s > 0 for s in tiles10.sweeps[1:]) and all(tiles10.converged)
    with pytest.raises(ValueError, match="layer_values\\[0\\]"):
        tc.tile_coding(4, layer_values={0: np.zeros(3)})
    with pytest.raises(ValueError, match="beyond"):
        tc.tile_coding(2, shifts=[(0, 0)], layer_values={3: np.zeros(4)})


def test_superposition_is_the_mean_of_the_five_cells(tiles10):
    vf = tiles10.value_function()
    assert vf.n_layers == 5 and vf.kind == "tile"
    assert vf.size_bits == tc.tile_size_bits(10, 64)
    pts = np.vstack([np.random.default_rng(1).random((400, 2)), [[1.0, 1.0], [0.0, 0.0]]])
    expect = np.zeros(len(pts))
    for xe, ye, V in zip(tiles10.x_edges, tiles10.y_edges, tiles10.values):
        grid = Grid((Axis("y", ye), Axis("x", xe)))
        expect += V[grid.index(pts[:, ::-1], clip=True)]
    assert_allclose(vf(pts), expect / 5, atol=1e-12)


def test_quantised_on_one_scale_over_the_tilings(tiles10):
    raw = np.concatenate(tiles10.values)
    for z in (8, 16):
        vf = tiles10.value_function(z)
        assert vf.size_bits == tc.tile_size_bits(10, z) == tiles10.size_bits(z)
        assert vf.quantised.low == raw.min() and vf.quantised.high == raw.max()
        step = (raw.max() - raw.min()) / (2 ** z - 1)
        assert np.abs(vf.values - raw).max() <= step / 2 + 1e-9


def test_shifted_tilings_solve_the_same_task(tiles10):
    """Each tiling's values are those of the same world: non-positive, 0 in final cells."""
    for xe, ye, V in zip(tiles10.x_edges[1:], tiles10.y_edges[1:], tiles10.values[1:]):
        assert np.all(V <= 0) and V.min() > -120
        assert_array_equal(V[tc.layer_final_states(xe, ye)], 0.0)
        assert np.all(V[~tc.layer_final_states(xe, ye)] < 0)


def test_superposition_is_closer_to_a_fine_grid_than_its_plain_layer():
    """Fig. 2.15: superposing the five tilings smooths the function; at N_tile = 20^2 it lies
    nearer the N = 100^2 values than the plain 20^2 table does (1.3 against 2.1 steps)."""
    fine = dp.value_iteration(puddle.build_model(100))
    plain = dp.value_iteration(puddle.build_model(20))
    tiles = tc.tile_coding(20, layer_values={0: plain.V})
    pts = puddle.grid(50).centers()[:, ::-1]
    truth = vfn.table(fine.V, 100)(pts)
    plain_err = np.abs(vfn.table(plain.V, 20)(pts) - truth).mean()
    tile_err = np.abs(tiles.value_function()(pts) - truth).mean()
    assert tile_err < 0.8 * plain_err
    inside = tc.tile_coding(20, layer_values={0: plain.V}, final_rule="inside")
    assert np.abs(inside.value_function()(pts) - truth).mean() > tile_err


def test_tile_agent_runs(tiles10):
    """The agent acts on the superposed function (Sec. 2.4.2: "the agent should decide its
    action with state-value functions on the five spaces")."""
    starts = sim.start_points(12)
    pol = vfn.ValueFunctionPolicy(tiles10.value_function(8), 10)
    ev = pol.evaluate(starts, seed=4, max_steps=400)
    s = ev.summary()
    assert s["n_runs"] == 144
    assert s["capped_runs"] <= 3
    assert 15.0 < s["minus_J_steps"] < 40.0
    assert pol.size_bits == tc.tile_size_bits(10, 8)


@pytest.mark.slow
def test_thesis_scale_tiles_at_40():
    """N_tile = 40^2 (Fig. 2.18): five tilings converge, and the tile agent with (l, z) = (100, 16)
    is no better than the plain table of N = 40^2 (Sec. 2.4.4)."""
    plain = dp.value_iteration(puddle.build_model(40))
    tiles = tc.tile_coding(40, layer_values={0: plain.V})
    assert all(tiles.converged)
    starts = sim.start_points(200)
    tile_j = vfn.ValueFunctionPolicy(tiles.value_function(16), 100).evaluate(starts, seed=1)
    plain_j = vfn.ValueFunctionPolicy(vfn.table(plain.V, 40, 16), 100).evaluate(starts, seed=1)
    assert tile_j.summary()["capped_runs"] == 0
    assert tile_j.summary()["minus_J_steps"] > plain_j.summary()["minus_J_steps"] - 0.1
