"""vqmdp.dp.policy_evaluation(method='direct', traps=...): maps that strand states.

Undiscounted, a state from which the policy may never reach a final state has an infinite
(negative) value: a self-loop, a closed cycle, or any state that reaches one with positive
probability, even if it reaches the goal with the rest. ``traps='inf'`` must give -inf exactly
there and the ordinary values everywhere else; ``traps='raise'`` must refuse the map.
"""
from __future__ import annotations

import re

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from conftest import exact_policy_values
from vqmdp import dp
from vqmdp.mdp import SparseMDP


def sparse_from_rows(n_states, n_actions, rows, reward, terminal, terminal_value):
    """rows[(s, a)] = {successor: probability}; rows of final states are left empty."""
    indptr, succ, prob = [0], [], []
    for s in range(n_states):
        for a in range(n_actions):
            for t, p in sorted(rows.get((s, a), {}).items()):
                succ.append(t)
                prob.append(p)
            indptr.append(len(succ))
    return SparseMDP(n_states, n_actions, indptr, succ, prob, reward, terminal, terminal_value)


# ----------------------------------------------------------------------------- the hand-made map
# Two actions. Action 1 of every non-final state jumps to the goal 0 (reward -1), so the MDP
# itself is fine; the policy below (action 0 everywhere) strands some states.
#
#   0   final, worth 10
#   1   a0: stays in 1                                (self-loop)            -> -inf
#   2   a0: to 3;   3  a0: to 2                       (closed pair)          -> -inf
#   4   a0: 1/2 to the goal 0, 1/2 to 1               (half goal, half trap) -> -inf
#   5   a0: 1/2 stays, 1/2 to 6, reward -1            (self-loop with an exit)
#   6   a0: to 0, reward -1                           V6 = 9
#       V5 = -1 + V5 / 2 + 9 / 2                      V5 = 7
#   7   a0: to 4                                      (upstream of 4)        -> -inf
#   8   final, worth -5
#   9   a0: 1/4 to 8, 3/4 to 5, reward -2             V9 = -2 - 5/4 + 21/4 = 2
#   10  a0: 1/2 to 9, 1/2 to 6, reward -1/2           V10 = -1/2 + 1 + 9/2 = 5
#   11  a0: 1/3 to 2, 1/3 to 6, 1/3 to 0              (reaches the pair)     -> -inf
N_STATES = 12
FINAL = {0: 10.0, 8: -5.0}
STRANDED = [1, 2, 3, 4, 7, 11]
FINITE = {0: 10.0, 5: 7.0, 6: 9.0, 8: -5.0, 9: 2.0, 10: 5.0}


def trap_mdp():
    rows = {
        (1, 0): {1: 1.0},
        (2, 0): {3: 1.0}, (3, 0): {2: 1.0},
        (4, 0): {0: 0.5, 1: 0.5},
        (5, 0): {5: 0.5, 6: 0.5},
        (6, 0): {0: 1.0},
        (7, 0): {4: 1.0},
        (9, 0): {8: 0.25, 5: 0.75},
        (10, 0): {9: 0.5, 6: 0.5},
        (11, 0): {2: 1 / 3, 6: 1 / 3, 0: 1 / 3},
    }
    reward = np.full((N_STATES, 2), -1.0)
    reward[9, 0], reward[10, 0] = -2.0, -0.5
    terminal = np.zeros(N_STATES, bool)
    value = np.zeros(N_STATES)
    for s, v in FINAL.items():
        terminal[s], value[s] = True, v
        reward[s] = 0.0
    for s in range(N_STATES):
        if not terminal[s]:
            rows[(s, 1)] = {0: 1.0}
    return sparse_from_rows(N_STATES, 2, rows, reward, terminal, value)


def dense_values_on(mdp, policy, states):
    """Solve V = R + P V on ``states`` only (every successor of them is in ``states`` or final),
    from dense matrices built row by row: an independent check of the linear solve."""
    states = list(states)
    pos = {s: k for k, s in enumerate(states)}
    A = np.eye(len(states))
    b = np.empty(len(states))
    M = mdp.n_actions
    for k, s in enumerate(states):
        r = s * M + int(policy[s])
        b[k] = mdp.reward[s, policy[s]]
        for t, p in zip(mdp.succ[mdp.indptr[r]:mdp.indptr[r + 1]],
                        mdp.prob[mdp.indptr[r]:mdp.indptr[r + 1]]):
            if mdp.terminal[t]:
                b[k] += p * mdp.terminal_value[t]
            else:
                assert t in pos, f"state {s} leads to {t}, outside the solved set"
                A[k, pos[t]] -= p
    return dict(zip(states, np.linalg.solve(A, b)))


def test_hand_made_map_is_well_formed():
    mdp = trap_mdp()
    mdp.check_stochastic()
    # jumping everywhere is fine: every non-final state is worth 10 - 1 = 9
    res = dp.policy_evaluation(mdp, np.ones(N_STATES, int), method="direct")
    assert_allclose(res.V[~mdp.terminal], 9.0, atol=1e-12)


def test_inf_marks_exactly_the_stranded_states():
    mdp = trap_mdp()
    policy = np.zeros(N_STATES, int)
    res = dp.policy_evaluation(mdp, policy, method="direct", traps="inf")
    V = res.V
    assert V.shape == (N_STATES,)
    assert_array_equal(np.flatnonzero(np.isneginf(V)), STRANDED)
    assert not np.any(np.isposinf(V)) and not np.any(np.isnan(V))
    for s, v in FINITE.items():
        assert V[s] == pytest.approx(v, abs=1e-12), s
    # the same numbers from an independent dense solve on the finite part
    free = [s for s in FINITE if s not in FINAL]
    for s, v in dense_values_on(mdp, policy, free).items():
        assert V[s] == pytest.approx(v, abs=1e-12)
    # final states keep their fixed values, whatever the policy says there
    assert V[0] == 10.0 and V[8] == -5.0


def test_raise_names_a_stranded_state():
    mdp = trap_mdp()
    with pytest.raises(ValueError, match=r"state \d+") as err:
        dp.policy_evaluation(mdp, np.zeros(N_STATES, int), method="direct", traps="raise")
    named = int(re.search(r"from state (\d+)", str(err.value)).group(1))
    assert named in STRANDED
    # 'raise' is the default
    with pytest.raises(ValueError, match="state"):
        dp.policy_evaluation(mdp, np.zeros(N_STATES, int), method="direct")


@pytest.mark.parametrize("stranded, policy_changes", [
    ([1], {2: 1, 3: 1, 4: 1, 7: 1, 11: 1}),        # only the self-loop left
    ([2, 3, 11], {1: 1, 4: 1, 7: 1}),              # only the closed pair (and 11, which enters it)
    ([1, 4, 7], {2: 1, 3: 1, 11: 1}),              # the half-goal state and its upstream 7
])
def test_each_kind_of_trap_alone(stranded, policy_changes):
    mdp = trap_mdp()
    policy = np.zeros(N_STATES, int)
    for s, a in policy_changes.items():
        policy[s] = a
    V = dp.policy_evaluation(mdp, policy, method="direct", traps="inf").V
    assert_array_equal(np.flatnonzero(np.isneginf(V)), stranded)
    rest = [s for s in range(N_STATES) if s not in stranded and not mdp.terminal[s]]
    for s, v in dense_values_on(mdp, policy, rest).items():
        assert V[s] == pytest.approx(v, abs=1e-12), s
    for s in rest:
        if policy[s] == 1:
            assert V[s] == pytest.approx(9.0, abs=1e-12)
    with pytest.raises(ValueError, match=r"from state (%s)\b" % "|".join(map(str, stranded))):
        dp.policy_evaluation(mdp, policy, method="direct")


def test_half_goal_state_is_infinite_not_averaged():
    """4 reaches the goal with probability 1/2: any finite 'average' value is wrong."""
    mdp = trap_mdp()
    policy = np.ones(N_STATES, int)
    policy[4] = 0
    policy[1] = 0
    V = dp.policy_evaluation(mdp, policy, method="direct", traps="inf").V
    assert V[4] == -np.inf and V[1] == -np.inf
    assert_array_equal(np.isfinite(V), [s not in (1, 4) for s in range(N_STATES)])
    assert_allclose(V[[2, 3, 5, 6, 7, 9, 10, 11]], 9.0, atol=1e-12)   # 7 jumps now
    # the iterative evaluation agrees on the finite states and runs away on the stranded ones
    it = dp.policy_evaluation(mdp, policy, theta=1e-12, max_sweeps=200)
    assert not it.converged
    finite = np.isfinite(V)
    assert_allclose(it.V[finite], V[finite], atol=1e-12)
    assert it.V[1] < -150 and it.V[4] < -70


def test_no_trap_gives_the_same_values_with_either_setting():
    mdp = trap_mdp()
    policy = np.ones(N_STATES, int)
    policy[[5, 6, 9, 10]] = 0
    a = dp.policy_evaluation(mdp, policy, method="direct", traps="inf").V
    b = dp.policy_evaluation(mdp, policy, method="direct", traps="raise").V
    assert_array_equal(a, b)
    assert_allclose(a, exact_policy_values(mdp, policy), atol=1e-12)
    assert_allclose(a[[5, 6, 9, 10]], [7.0, 9.0, 2.0, 5.0], atol=1e-12)


def test_every_non_final_state_stranded():
    """Nothing left to solve: -inf everywhere but the final state."""
    mdp = SparseMDP(3, 1, [0, 1, 2, 2], [1, 0], [1.0, 1.0], [[-1.0], [-1.0], [0.0]],
                    [False, False, True], [0.0, 0.0, 4.0])
    V = dp.policy_evaluation(mdp, [0, 0, 0], method="direct", traps="inf").V
    assert_array_equal(V, [-np.inf, -np.inf, 4.0])
    with pytest.raises(ValueError, match="state 0"):
        dp.policy_evaluation(mdp, [0, 0, 0], method="direct")


@pytest.mark.parametrize("method", ["direct", "iterative"])
@pytest.mark.parametrize("bad", ["ignore", "INF", None, ""])
def test_bad_traps_value(method, bad):
    with pytest.raises(ValueError, match="traps"):
        dp.policy_evaluation(trap_mdp(), np.ones(N_STATES, int), method=method, traps=bad)


# ----------------------------------------------------------------------------- puddle world
def test_facing_neighbours_on_the_puddle_map_stay_finite(model20, vi20):
    """Two neighbours pointing at each other: the noise always lets the robot out, so the
    values are finite and equal to iterative policy evaluation."""
    n = 20
    policy = vi20[0].policy.copy()
    pairs = [(5 * n + 5, 5 * n + 6), (10 * n + 3, 10 * n + 4), (15 * n + 2, 16 * n + 2)]
    for s, t in pairs[:2]:          # s right, t left
        policy[s], policy[t] = 1, 0
    s, t = pairs[2]                 # s up, t down
    policy[s], policy[t] = 3, 2
    assert not model20.terminal[np.ravel(pairs)].any()
    direct = dp.policy_evaluation(model20, policy, method="direct", traps="inf").V
    assert np.all(np.isfinite(direct))
    iterative = dp.policy_evaluation(model20, policy, theta=1e-12, max_sweeps=20_000)
    assert iterative.converged
    assert_allclose(direct, iterative.V, atol=1e-6)
    assert_array_equal(direct, dp.policy_evaluation(model20, policy, method="direct").V)
    # and the change cost value at the changed states (a real change, not a no-op)
    for s in np.ravel(pairs):
        assert direct[s] < vi20[0].V[s] - 1.0
