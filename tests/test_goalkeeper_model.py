"""The goalkeeper (thesis App. C): counts, final states, the actions' readings, terminal values
and penalties on hand-built transitions, and the factored operator against a materialised one
on the coarse goalkeeper grid."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from vqmdp.mdp import factored as fm
from vqmdp.tasks import goalkeeper as tg
from vqmdp.tasks.ball import ACTIONS as BALL_ACTIONS

THESIS = tg.GRIDS["thesis"]
COARSE = tg.GRIDS["coarse"]


def test_thesis_state_counts():
    assert THESIS.shape == (14, 27, 18, 19, 23)
    assert THESIS.n_visible == 2_973_348
    assert THESIS.n_invisible == 6_804
    assert THESIS.n_states == 2_980_152  # the thesis's total


def _pose_iii_count():
    """Pose cells facing the field (|theta| > 135) or with the goal behind (|phi_G| > 135),
    counted cell by cell from the centres."""
    n = 0
    for x in 1050.0 + 100.0 * np.arange(14):
        for y in -1300.0 + 100.0 * np.arange(27):
            for th in -170.0 + 20.0 * np.arange(18):
                g = (np.degrees(np.arctan2(-y, 2100.0 - x)) - th + 180.0) % 360.0 - 180.0
                n += abs(th) > 135.0 or abs(g) > 135.0
    return n


def test_thesis_final_state_counts():
    kinds = tg.final_kinds(THESIS)
    counts = np.bincount(kinds, minlength=4)
    # (i): x centres 2150, 2250; y centre 0; theta centres +-170
    assert counts[1] == 4 and np.all(kinds[THESIS.n_visible:][kinds[THESIS.n_visible:] > 0] == 1)
    # (ii): x centre 2150, theta +-170, all 19 r; 341 (y, phi) pairs meet the phi-y condition:
    # 3 phi centres |phi| < 12 for all 27 y, 10 more negative phi for the 13 y > 50, 10 positive
    # for the 13 y < -50; less the 370 cells (r centre 170, |phi| < 45) that are also (iii)
    assert 2 * 19 * 341 == 12_958 and counts[2] == 12_958 - 370 == 12_588
    # (iii): r centre 170, 11 phi centres within 45 deg, per pose cell of the condition
    assert counts[3] == 11 * _pose_iii_count() == 29_392
    assert not np.any(kinds[:THESIS.n_visible] == 1)


def test_terminal_values_as_fixed_point_costs():
    kinds = np.array([0, 1, 2, 3], dtype=np.int8)
    assert tg.terminal_costs(kinds).tolist() == [0, 1500, 1000, 0]


def test_action_readings():
    distinct, repeats = tg.action_table("distinct"), tg.action_table("with_repeats")
    assert distinct.n_actions == 40 and repeats.n_actions == 44
    assert distinct.names[:38] == tuple(r[0] for r in BALL_ACTIONS)
    assert distinct.names[38:] == ("Backward", "ShortBackward")
    for name in ("RightForwardTurnLeft", "LeftForwardTurnRight", "RightForwardTurnRight",
                 "LeftForwardTurnLeft"):
        a, b = repeats.index(name), repeats.index(name + tg.REPEAT_SUFFIX)
        assert 34 <= a <= 37 and b >= 40
        np.testing.assert_array_equal(repeats.displacements[a], repeats.displacements[b])
    with pytest.raises(ValueError, match="action_set"):
        tg.action_table("fourty")


def test_continuous_state_index():
    ex, ey, et, er, ep = THESIS.edges()
    nv = THESIS.n_visible
    # visible: x 1050 (i 0), y -1300 (j 0), theta -170 (k 0), r 170 (h 0), phi 4 (l 12)
    assert tg.state_index(ex, ey, et, er, ep, 1050.0, -1300.0, -170.0, 170.0, 4.0) == 12
    # the ball behind: the pose's invisible state; no ball: the same
    assert tg.state_index(ex, ey, et, er, ep, 1050.0, -1300.0, -170.0, 500.0, 120.0) == nv
    assert tg.state_index(ex, ey, et, er, ep, 1050.0, -1300.0, -170.0, np.nan, 0.0) == nv
    # touching the ball, or seeing it beyond 2020 mm, or the pose off the area: outside S
    assert tg.state_index(ex, ey, et, er, ep, 1050.0, -1300.0, -170.0, 100.0, 120.0) == -1
    assert tg.state_index(ex, ey, et, er, ep, 1050.0, -1300.0, -170.0, 2100.0, 0.0) == -1
    assert tg.state_index(ex, ey, et, er, ep, 950.0, -1300.0, -170.0, 500.0, 0.0) == -1


# ----------------------------------------------------------------------------- hand-built
def _hand_op(out_cost=25000):
    """Three x cells, one of everything else; action 0 moves +1 in x, the ball staying in its
    cell (0.6), lost from view (0.3) or out (0.1); action 1 moves -1, the ball staying."""
    tables = fm.FactorTables(
        (3, 1, 1, 1, 1),
        np.array([0, 1, 2]), np.array([1, -1], dtype=np.int32), np.zeros(2, np.int32),
        np.zeros(2, np.int32), np.array([1.0, 1.0]),
        np.array([0, 3, 4]), np.array([0, fm.LOST, fm.OUT, 0], dtype=np.int32),
        np.array([0, fm.LOST, fm.OUT, 0], dtype=np.int32), np.array([0.6, 0.3, 0.1, 1.0]))
    terminal = np.array([False, False, True, False, False, True])  # visible x2, invisible x2
    cost = np.array([0, 0, 1000, 0, 0, 1500])
    return fm.FactoredMDP(tables, terminal, terminal_cost=cost, out_cost=out_cost,
                          invisible=True, lost_cost=500, invisible_cost=np.array([0, 500, 0]))


def test_terminal_values_and_penalties_on_hand_built_transitions():
    op = _hand_op()
    assert op.n_states == 6
    res = fm.value_iteration(op, "zero")
    # invisible: x1 -> x2 (final, 15): 1 + 15; x0 -> x1 (the own-goal penalty 5): 1 + 5 + 16
    # visible x1, action 0: 1 + 0.6 * 10 + 0.1 * 250 + 0.3 * (5 + 0 + 15) = 38
    # visible x0, action 0: 1 + 0.6 * 38 + 0.1 * 250 + 0.3 * (5 + 5 + 16) = 56.6
    assert res.costs.tolist() == [5660, 3800, 1000, 2200, 1600, 1500]
    Q = fm.q_costs(op, res.costs)
    np.testing.assert_allclose(Q[:, 0], [56.6, 38.0, 0.0, 22.0, 16.0, 0.0], rtol=1e-6)
    # action 1 from x0 leaves S: the step and 250; from x1 it goes back to x0
    np.testing.assert_allclose(Q[:, 1], [251.0, 57.6, 0.0, 251.0, 23.0, 0.0], rtol=1e-6)
    # without an out cost, an action that may leave S is not allowed (going to ball's rule)
    Q = fm.q_costs(_hand_op(out_cost=-1), res.costs)
    assert np.isinf(Q[:2, 0]).all() and np.isinf(Q[0, 1]) and np.isinf(Q[3, 1])
    np.testing.assert_allclose(Q[3, 0], 22.0, rtol=1e-6)


# ----------------------------------------------------------------------------- materialised
@pytest.fixture(scope="module")
def coarse():
    tables = tg.factor_tables(COARSE, 4000, 2000)
    kinds = tg.final_kinds(COARSE)
    return tables, kinds, tg.operator(COARSE, tables, kinds)


def _materialise(grid, tables, kinds):
    """Dense-row reference built state by state from the factor tables and Table C.1's
    rules: P[a] (N, N) sparse, the expected step cost R (N, M) [steps] (the leaving S
    successors cost 251 and end), and the final states' costs."""
    nx, ny, nt, nr, nph = grid.shape
    nv, N, M = grid.n_visible, grid.n_states, tables.n_actions
    own_goal = tg.own_goal_cells(grid)
    rows = [[] for _ in range(M)]
    R = np.zeros((N, M))
    for s in range(N):
        if kinds[s]:
            continue
        visible = s < nv
        pose, ball = divmod(s, nr * nph) if visible else (s - nv, 0)
        i, rest = divmod(pose, ny * nt)
        j, k = divmod(rest, nt)
        h, l = divmod(ball, nph)
        for a in range(M):
            rk = a * nt + k
            bk = (a * nr + h) * nph + l
            ball_rows = [(tables.ball_h[b], tables.ball_l[b], tables.ball_p[b])
                         for b in range(tables.ball_ptr[bk], tables.ball_ptr[bk + 1])] \
                if visible else [(fm.LOST, fm.LOST, 1.0)]
            for r in range(tables.robot_ptr[rk], tables.robot_ptr[rk + 1]):
                i2, j2 = i + tables.robot_di[r], j + tables.robot_dj[r]
                k2, pr = tables.robot_k[r], tables.robot_p[r]
                for h2, l2, pb in ball_rows:
                    p = pr * pb
                    if not (0 <= i2 < nx and 0 <= j2 < ny) or h2 == fm.OUT:
                        R[s, a] += p * 251.0
                        continue
                    pose2 = (i2 * ny + j2) * nt + k2
                    if h2 == fm.LOST:
                        R[s, a] += p * (1.0 + 5.0 * visible + 5.0 * own_goal[pose2])
                        rows[a].append((s, nv + pose2, p))
                    else:
                        R[s, a] += p
                        rows[a].append((s, pose2 * nr * nph + h2 * nph + l2, p))
    P = []
    for a in range(M):
        r = np.array(rows[a]).reshape(-1, 3)
        P.append(sp.csr_matrix((r[:, 2], (r[:, 0].astype(int), r[:, 1].astype(int))),
                               shape=(N, N)))
    return P, R, tg.terminal_costs(kinds) * fm.COST_UNIT


def _dense_q(P, R, V):
    return np.column_stack([R[:, a] + P[a] @ V for a in range(len(P))])


def test_coarse_grid_has_every_final_kind_and_penalty(coarse):
    tables, kinds, _ = coarse
    assert np.bincount(kinds, minlength=4).tolist() == [1001, 4, 24, 51]
    assert (tables.ball_h == fm.LOST).any() and (tables.ball_h == fm.OUT).any()
    assert tg.own_goal_cells(COARSE).any() and not tg.own_goal_cells(COARSE).all()


def test_factored_operator_equals_the_materialised_one(coarse):
    tables, kinds, op = coarse
    P, R, final_cost = _materialise(COARSE, tables, kinds)
    rng = np.random.default_rng(0)
    C = rng.integers(0, 20_000, op.n_states).astype(np.uint16)
    C[op.terminal] = op.terminal_cost[op.terminal]
    Q = fm.q_costs(op, C).astype(np.float64)
    Q_ref = _dense_q(P, R, C * fm.COST_UNIT)
    Q_ref[op.terminal] = 0.0
    np.testing.assert_allclose(Q, Q_ref, rtol=2e-6, atol=1e-4)

    # value iteration: the fixed point of the rounded operator is one of the dense backup,
    # and within rounding of the float optimum (dense value iteration) and of the linear solve
    # of its own greedy policy
    res = fm.value_iteration(op, "zero")
    assert res.converged
    V = res.costs * fm.COST_UNIT
    backup = np.rint(_dense_q(P, R, V).min(axis=1) / fm.COST_UNIT)
    live = ~op.terminal
    assert np.abs(backup[live] - res.costs[live]).max() <= 1
    assert (backup[live] == res.costs[live]).mean() > 0.999
    V_opt = np.where(op.terminal, final_cost, 0.0)
    for _ in range(5000):
        new = np.where(op.terminal, final_cost, _dense_q(P, R, V_opt).min(axis=1))
        if np.abs(new - V_opt).max() < 1e-10:
            break
        V_opt = new
    policy = fm.greedy(fm.q_costs(op, res.costs), op.terminal)
    Pp = sp.vstack([P[policy[s]][s] for s in range(op.n_states)]).tocsr()
    Pp = Pp.multiply(live[:, None]).tocsr()
    rhs = np.where(live, R[np.arange(op.n_states), policy], final_cost)
    V_pi = sp.linalg.spsolve((sp.identity(op.n_states) - Pp).tocsc(), rhs)
    assert np.all(V_pi >= V_opt - 1e-6)
    assert np.abs(V - V_opt).max() < 0.1 and np.abs(V_pi - V_opt).max() < 0.1
    assert V_opt.max() < 100.0  # nothing saturates: leaving S is penalised, not forbidden


def test_repeated_actions_change_nothing():
    grid44 = tg.grid_from("coarse", "with_repeats")
    t40, t44 = tg.factor_tables(COARSE, 4000, 2000), tg.factor_tables(grid44, 4000, 2000)
    assert t44.n_actions == 44
    op40, op44 = tg.operator(COARSE, t40), tg.operator(grid44, t44)
    r40, r44 = fm.value_iteration(op40, "zero"), fm.value_iteration(op44, "zero")
    np.testing.assert_array_equal(r40.costs, r44.costs)
    p40 = fm.greedy(fm.q_costs(op40, r40.costs), op40.terminal)
    p44 = fm.greedy(fm.q_costs(op44, r44.costs), op44.terminal)
    np.testing.assert_array_equal(p40, p44)


@pytest.mark.slow
def test_thesis_scale_value_iteration_reaches_delta_zero():
    """Table C.1 at full size: the tables, and value iteration from V = 0 to Delta = 0 with
    nothing saturated (leaving S is penalised, never forbidden)."""
    tables = tg.factor_tables(THESIS)
    assert (tables.ball_h == fm.LOST).any() and (tables.ball_h == fm.OUT).any()
    op = tg.operator(THESIS, tables)
    assert op.n_states == 2_980_152
    res = fm.value_iteration(op, "zero")
    assert res.converged and res.deltas[-1] == 0
    assert res.costs.max() < fm.SATURATED
    np.testing.assert_array_equal(res.costs[op.terminal], op.terminal_cost[op.terminal])
