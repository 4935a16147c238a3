"""The 5-D scoring map (Sec. 6.4.9) against an independent dense value iteration, and the
scoring stores and tables of the workflow on the coarse grid."""
import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_array_equal

from conftest import scoring_coarse_tables
from vqmdp import store
from vqmdp.experiments import scoring as es
from vqmdp.mdp import factored as fm
from vqmdp.tasks import scoring as ts

COARSE = ts.GRIDS["coarse"]


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    path = scoring_coarse_tables(tmp_path_factory)      # shared: read only
    return path.parent, path


def _dense_costs(grid, t, final, teleport):
    """Costs to go [steps] by plain Jacobi value iteration on explicit transition matrices
    built row by row from the factor tables (one sparse matrix per action: the dense ones held
    the same numbers and took minutes a solve)."""
    from scipy import sparse

    nx, ny, nt, nr, nph = grid.shape5
    N, M = grid.n_states5, t.n_actions
    rows, cols, probs = [], [], []
    allowed = np.zeros((M, N), dtype=bool)
    for s in range(N):
        i, j, k, h, l = np.unravel_index(s, grid.shape5)
        for a in range(M):
            b0, b1 = t.ball_ptr[(a * nr + h) * nph + l], t.ball_ptr[(a * nr + h) * nph + l + 1]
            r0, r1 = t.robot_ptr[a * nt + k], t.robot_ptr[a * nt + k + 1]
            if b1 == b0 or np.any(t.ball_h[b0:b1] == fm.OUT):
                continue
            i2, j2 = i + t.robot_di[r0:r1], j + t.robot_dj[r0:r1]
            if not np.all((0 <= i2) & (i2 < nx) & (0 <= j2) & (j2 < ny)):
                continue
            allowed[a, s] = True
            # every (robot, ball) outcome pair, robot outcomes slowest
            u = np.ravel_multi_index(
                (np.repeat(i2, b1 - b0), np.repeat(j2, b1 - b0),
                 np.repeat(t.robot_k[r0:r1], b1 - b0), np.tile(t.ball_h[b0:b1], r1 - r0),
                 np.tile(t.ball_l[b0:b1], r1 - r0)), grid.shape5)
            rows.append(np.full(u.size, a * N + s))
            cols.append(u)
            probs.append(np.outer(t.robot_p[r0:r1], t.ball_p[b0:b1]).ravel())
    # duplicates (two outcomes reaching one state) are summed, as += did
    P = sparse.csr_matrix((np.concatenate(probs), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(M * N, N))
    h = np.unravel_index(np.arange(N), grid.shape5)[3]
    out = np.flatnonzero(teleport >= 0)
    target = out + (teleport[out] - h[out]) * nph
    V = np.zeros(N)
    cap = fm.SATURATED * fm.COST_UNIT
    for _ in range(100_000):
        Q = np.where(allowed, 1.0 + (P @ V).reshape(M, N), np.inf)
        new = np.minimum(cap, Q.min(axis=0))
        new[out] = V[target]
        new[final] = 0.0
        if np.max(np.abs(new - V)) < 1e-9:
            return new
        V = new
    raise AssertionError("the dense value iteration did not converge")


def test_5d_value_iteration_equals_a_dense_solve(tables):
    tmp, path = tables
    grid, arrays, _ = es.load_tables(path)
    op = es.operator5(grid, arrays)
    res = fm.value_iteration(op, "zero", 5000)
    assert res.converged
    V = _dense_costs(grid, op.tables, arrays["final5"], arrays["teleport"])
    got = res.costs * fm.COST_UNIT
    assert (V == 0).sum() == arrays["final5"].sum() > 0
    finite = V < fm.SATURATED * fm.COST_UNIT - 1e-6
    assert_array_equal(got >= 655.35, ~finite)
    # 0.01-step rounding at every backup accumulates along the path: within 1 % + 0.5 step
    assert np.all(np.abs(got[finite] - V[finite]) <= 0.01 * V[finite] + 0.5)
    # ball-out states hold the value of their teleport target
    out = np.flatnonzero(arrays["teleport"] >= 0)
    h = np.unravel_index(out, grid.shape5)[3]
    assert_array_equal(res.costs[out], res.costs[out + (arrays["teleport"][out] - h) * grid.shape5[4]])


def test_5d_map_codes_and_kicks(tables, tmp_path):
    tmp, path = tables
    vi = tmp_path / "vi5.zarr"
    es.value_iterate5(path, vi, "zero", 5000)
    m = store.read_array(vi, "map")
    _, arrays, _ = es.load_tables(path)
    assert_array_equal(m == ts.FINAL_CODE, arrays["final5"])
    assert_array_equal(m == ts.BALL_OUT_CODE, (arrays["teleport"] >= 0) & ~arrays["final5"])
    cells = m.reshape(COARSE.shape5)
    zone = COARSE.kick_zone()
    acts = cells[:, :, :, zone]
    assert np.all((acts >= ts.FIRST_KICK) & (acts < 13) | (acts >= ts.REVERSE_CODE))
    elsewhere = cells[:, :, :, ~zone]
    assert np.all((elsewhere < ts.FIRST_KICK) | (elsewhere >= ts.REVERSE_CODE))
    df = es.convergence_table(vi, tmp_path / "conv.csv")
    assert df["delta_steps"].iloc[-1] == 0 and df["delta_steps"].iloc[0] > 0


def test_table6_13_and_states_csv(tables):
    tmp, _ = tables
    t = pd.read_csv(tmp / "table6_13.csv")
    assert list(t["table"]) == ["P_robot", "P_ball", "P_kick", "P_rev"]
    assert list(t["thesis_rows"].iloc[[0, 1, 3]]) == [1024, 7485, 45242367]
    s = pd.read_csv(tmp / "states.csv")
    eight = s[s["map"] == "8d"].set_index("kind")
    assert eight.loc["all", "states"] == COARSE.n_states
    assert eight.loc["all", "thesis_states"] == 610_829_100
    assert eight.loc["ball_out", "thesis_states"] == 118_788_390
    parts = eight.loc[["final", "ball_out", "reverse", "ordinary"], "states_by_precedence"]
    assert parts.sum() == COARSE.n_states
