"""vqmdp.mdp and vqmdp.dp: value iteration (Fig. 2.5), policy evaluation (Fig. 2.4), Q, greedy."""
from __future__ import annotations

import numba
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from conftest import dense_row, exact_policy_values
from vqmdp import dp
from vqmdp.mdp import SeparableGridMDP, SparseMDP
from vqmdp.tasks import puddle


# ----------------------------------------------------------------------------- hand-made MDPs
def chain_mdp():
    """States 0, 1 and a final state 2 worth 10.

    a0 "walk": to s + 1 w.p. 1/2, stay w.p. 1/2, reward -1.  a1 "jump": to 2, reward -3.
    V(1) = max(-1 + V(1)/2 + 10/2, -3 + 10) -> walk: V(1) = 8 (> 7)
    V(0) = max(-1 + V(0)/2 + 8/2, 7)        -> walk would give 6, so jump: V(0) = 7
    """
    # rows r = s * 2 + a
    indptr = [0, 2, 3, 5, 6, 6, 6]
    succ = [0, 1, 2, 1, 2, 2]
    prob = [0.5, 0.5, 1.0, 0.5, 0.5, 1.0]
    reward = [[-1.0, -3.0], [-1.0, -3.0], [0.0, 0.0]]
    return SparseMDP(3, 2, indptr, succ, prob, reward, [False, False, True], [0.0, 0.0, 10.0])


def line_mdp():
    """0 -> 1 -> 2 (final, value 0) deterministically, one action, reward -1: V = (-2, -1, 0)."""
    return SparseMDP(3, 1, [0, 1, 2, 2], [1, 2], [1.0, 1.0], [[-1.0], [-1.0], [0.0]],
                     [False, False, True])


def test_chain_closed_form():
    mdp = chain_mdp()
    mdp.check_stochastic()
    res = dp.value_iteration(mdp, theta=1e-13)
    assert res.converged
    assert_allclose(res.V, [7.0, 8.0, 10.0], atol=1e-11)
    assert_array_equal(res.policy, [1, 0, 0])
    walk = dp.policy_evaluation(mdp, [0, 0, 0], method="direct")
    assert_allclose(walk.V, [6.0, 8.0, 10.0], atol=1e-12)
    walk_it = dp.policy_evaluation(mdp, [0, 0, 0], theta=1e-13)
    assert_allclose(walk_it.V, [6.0, 8.0, 10.0], atol=1e-11)
    jump = dp.policy_evaluation(mdp, [1, 1, 0], method="direct")
    assert_allclose(jump.V, [7.0, 7.0, 10.0], atol=1e-12)
    Q = dp.q_values(mdp, res.V)
    assert_allclose(Q, [[-1 + 3.5 + 4, 7], [-1 + 4 + 5, 7], [10, 10]], atol=1e-11)


@pytest.mark.parametrize("order, residuals", [("descending", [2.0, 0.0]),
                                              ("ascending", [1.0, 1.0, 0.0])])
def test_sweeps_are_in_place(order, residuals):
    """Fig. 2.5 updates V(s) in place: descending order solves the line in one sweep."""
    res = dp.value_iteration(line_mdp(), theta=0.5, order=order)
    assert_allclose(res.V, [-2.0, -1.0, 0.0])
    assert_allclose(res.residuals, residuals)
    assert res.sweeps == len(residuals)


def test_terminal_values_fixed_and_v0_used():
    mdp = chain_mdp()
    res = dp.value_iteration(mdp, theta=1e-12, V0=[100.0, -50.0, 123.0])
    assert res.V[2] == 10.0       # a final state's value is fixed, whatever V0 says
    assert_allclose(res.V, [7.0, 8.0, 10.0], atol=1e-10)
    # starting from the solution: one sweep, nothing changes
    again = dp.value_iteration(mdp, theta=1e-9, V0=res.V)
    assert again.sweeps == 1 and again.residuals[0] < 1e-9


def test_not_converged_within_max_sweeps():
    res = dp.value_iteration(line_mdp(), theta=1e-9, max_sweeps=1)
    assert not res.converged and res.sweeps == 1


def test_argument_errors():
    mdp = chain_mdp()
    with pytest.raises(ValueError, match=r"policy\[1\] = 2"):
        dp.policy_evaluation(mdp, [0, 2, 0])
    with pytest.raises(ValueError, match=r"policy\[0\] = -1"):
        dp.policy_evaluation(mdp, [-1, 0, 0], method="direct")
    # an out-of-range action at a final state is ignored: nothing is backed up there
    dp.policy_evaluation(mdp, [0, 0, 7], method="direct")
    with pytest.raises(ValueError, match="shape"):
        dp.policy_evaluation(mdp, [0, 0])
    with pytest.raises(ValueError, match="state 1"):
        dp.value_iteration(mdp, V0=[0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="state 0"):
        dp.value_iteration(mdp, V0=[np.inf, 0.0, 0.0])
    with pytest.raises(ValueError, match="shape"):
        dp.value_iteration(mdp, V0=[0.0, 0.0])
    with pytest.raises(ValueError, match="order"):
        dp.value_iteration(mdp, order="random")
    with pytest.raises(ValueError, match="theta"):
        dp.value_iteration(mdp, theta=0.0)
    with pytest.raises(ValueError, match="method"):
        dp.policy_evaluation(mdp, [0, 0, 0], method="magic")
    with pytest.raises(ValueError, match="not finite"):
        dp.q_values(mdp, [0.0, np.nan, 0.0])


@pytest.mark.filterwarnings("ignore::scipy.sparse.linalg.MatrixRankWarning")
def test_direct_evaluation_of_a_policy_that_never_ends():
    # a0 of state 1 loops forever: (I - P) is singular
    mdp = SparseMDP(2, 1, [0, 1, 1], [0], [1.0], [[-1.0], [0.0]], [False, True])
    with pytest.raises(ValueError, match="final state"):
        dp.policy_evaluation(mdp, [0, 0], method="direct")


def test_sparse_mdp_validation():
    good = dict(n_states=2, n_actions=1, indptr=[0, 1, 1], succ=[1], prob=[1.0],
                reward=[[-1.0], [0.0]], terminal=[False, True])
    SparseMDP(**good)
    with pytest.raises(ValueError, match="indptr"):
        SparseMDP(**{**good, "indptr": [0, 1]})
    with pytest.raises(ValueError, match=r"succ\[0\] = 2"):
        SparseMDP(**{**good, "succ": [2]})
    with pytest.raises(ValueError, match=r"prob\[0\]"):
        SparseMDP(**{**good, "prob": [-0.5]})
    with pytest.raises(ValueError, match="reward"):
        SparseMDP(**{**good, "reward": [-1.0, 0.0]})
    with pytest.raises(ValueError, match="terminal_value"):
        SparseMDP(**good, terminal_value=[0.0, np.nan])
    # a row that does not sum to 1 is refused at construction, naming the row ...
    with pytest.raises(ValueError, match=r"row \(s=0, a=0\) sums to 0.9"):
        SparseMDP(**{**good, "prob": [0.9]})
    # ... unless the missing mass is recorded as cut off
    cut = SparseMDP(**{**good, "prob": [0.9]}, dropped=[[0.1], [0.0]])
    with pytest.raises(ValueError, match=r"row \(s=0, a=0\)"):
        cut.check_stochastic()
    with pytest.raises(ValueError, match=r"nor 1 - dropped"):
        SparseMDP(**{**good, "prob": [0.8]}, dropped=[[0.1], [0.0]])


# ----------------------------------------------------------------------------- residuals
@pytest.mark.parametrize("kind", ["separable", "sparse"])
def test_residuals_are_the_largest_change_of_each_sweep(model10, kind):
    mdp = model10 if kind == "separable" else model10.to_sparse()
    theta = 1e-7
    snapshots = []
    res = dp.value_iteration(mdp, theta=theta,
                             callback=lambda k, V, r: snapshots.append((k, V.copy(), len(r))))
    assert res.converged
    assert res.sweeps == len(res.residuals) == len(snapshots)
    assert [k for k, _, _ in snapshots] == list(range(1, res.sweeps + 1))
    assert [m for _, _, m in snapshots] == list(range(1, res.sweeps + 1))
    V_prev = np.where(mdp.terminal, mdp.terminal_value, 0.0)
    changes = []
    for _, V, _ in snapshots:
        changes.append(np.max(np.abs(V - V_prev)))
        V_prev = V
    assert_allclose(res.residuals, changes, rtol=1e-12, atol=0)
    assert res.residuals[-1] < theta
    assert np.all(res.residuals[:-1] >= theta)   # it stops at the first sweep below theta
    assert_array_equal(snapshots[-1][1], res.V)


# ----------------------------------------------------------------------------- puddle world
@pytest.mark.parametrize("fixture", ["vi10", "vi20"])
def test_value_iteration_equals_exact_policy_evaluation(fixture, request):
    sep, sparse = request.getfixturevalue(fixture)
    n = 10 if fixture == "vi10" else 20
    mdp = puddle.build_mdp(n)
    assert sep.converged and sparse.converged
    for res in (sep, sparse):
        V_exact = exact_policy_values(mdp, res.policy)
        assert_allclose(res.V, V_exact, rtol=0, atol=1e-6)
    # and the Bellman optimality equation holds: no action improves on V
    Q = dp.q_values(mdp, sparse.V)
    free = ~mdp.terminal
    assert_allclose(Q.max(axis=1)[free], sparse.V[free], atol=1e-8)
    # the values are plausible numbers of steps: between -(a few hundred) and -1
    assert np.all(sparse.V[free] < -1.0) and np.all(sparse.V[free] > -300)


@pytest.mark.parametrize("fixture", ["vi10", "vi20"])
def test_separable_and_sparse_agree(fixture, request):
    sep, sparse = request.getfixturevalue(fixture)
    assert_allclose(sep.V, sparse.V, rtol=0, atol=1e-8)
    n = 10 if fixture == "vi10" else 20
    Q = dp.q_values(puddle.build_mdp(n), sparse.V)
    top2 = np.sort(Q, axis=1)[:, -2:]
    clear = (top2[:, 1] - top2[:, 0]) > 1e-6
    assert clear.sum() > 0.8 * n * n
    assert_array_equal(sep.policy[clear], sparse.policy[clear])


def test_q_values_separable_equals_sparse_and_dense(model20):
    sparse = model20.to_sparse()
    rng = np.random.default_rng(5)
    V = rng.normal(size=sparse.n_states) * 10
    V[sparse.terminal] = sparse.terminal_value[sparse.terminal]
    Qs = dp.q_values(model20, V)
    Qc = dp.q_values(sparse, V)
    assert_allclose(Qs, Qc, rtol=1e-12, atol=1e-12)
    # a brute-force dense Q for a few rows, final states carrying their fixed value
    for s in rng.integers(0, sparse.n_states, size=40):
        for a in range(4):
            expected = (sparse.terminal_value[s] if sparse.terminal[s]
                        else sparse.reward[s, a] + dense_row(sparse, s, a) @ V)
            assert Qc[s, a] == pytest.approx(expected, abs=1e-10)


def test_q_values_at_final_states_agree_between_kinds(model10):
    V = np.full(100, -5.0)   # not the final states' fixed value 0
    assert_allclose(dp.q_values(model10, V)[99], dp.q_values(model10.to_sparse(), V)[99])


def test_to_sparse_matches_kernel_products(model10):
    """Interior rows of the materialised MDP are outer products of the 1-D kernels."""
    sparse = model10.to_sparse()
    n = 10
    assert sparse is model10.to_sparse()  # cached
    s, a = 5 * n + 4, 3
    ky = model10.ky_weights[a]
    kx = model10.kx_weights[a]
    expected = np.zeros(n * n)
    for jy, py in enumerate(ky):
        for jx, px in enumerate(kx):
            if py * px:
                expected[(5 + model10.ky_offsets[a] + jy) * n + 4 + model10.kx_offsets[a] + jx] += py * px
    assert_allclose(dense_row(sparse, s, a), expected, atol=1e-15)


def _proper_policy(n):
    """Right until the goal's columns, then up: reaches the goal from everywhere."""
    iy, ix = np.divmod(np.arange(n * n), n)
    first = -(-9 * n // 10)
    return np.where(ix >= first, 3, 1)


@pytest.mark.parametrize("n", [10, 20])
def test_policy_evaluation_direct_iterative_exact_agree(n):
    model = puddle.build_model(n)
    sparse = model.to_sparse()
    pol = _proper_policy(n)
    direct = dp.policy_evaluation(model, pol, method="direct")
    it_sep = dp.policy_evaluation(model, pol, theta=1e-11)
    it_sparse = dp.policy_evaluation(sparse, pol, theta=1e-11, order="descending")
    exact = exact_policy_values(sparse, pol)
    assert_allclose(direct.V, exact, rtol=0, atol=1e-9)
    assert_allclose(it_sep.V, exact, rtol=0, atol=1e-7)
    assert_allclose(it_sparse.V, exact, rtol=0, atol=1e-7)
    assert it_sep.converged and it_sep.residuals[-1] < 1e-11
    assert_array_equal(direct.policy[~sparse.terminal], pol[~sparse.terminal])
    # this policy is worse than the optimal one everywhere, and strictly somewhere
    opt = dp.value_iteration(sparse, theta=1e-10).V
    assert np.all(exact <= opt + 1e-7) and np.any(exact < opt - 1.0)


def test_improper_policy_rejected_by_direct_solve(model10):
    always_left = np.zeros(100, dtype=int)
    with pytest.raises(ValueError, match="final state"):
        V = dp.policy_evaluation(model10, always_left, method="direct").V
        # (what it returns instead: huge positive values for a task with negative rewards)
        assert np.all(V <= 0)


def test_improper_policy_does_not_converge_iteratively(model10):
    res = dp.policy_evaluation(model10, np.zeros(100, dtype=int), max_sweeps=50)
    assert not res.converged and res.sweeps == 50
    # the values of column 0 fall by about one step per sweep: they never reach the goal
    V = res.V.reshape(10, 10)
    assert np.all(V[:, 0] < -45)


def test_policy_with_bad_action_names_the_state(model10):
    pol = np.zeros(100, dtype=int)
    pol[37] = 4
    with pytest.raises(ValueError, match=r"policy\[37\] = 4 is not an action index 0\.\.3"):
        dp.policy_evaluation(model10, pol)


def test_nan_v0_rejected_on_grid(model10):
    V0 = np.zeros(100)
    V0[12] = np.nan
    with pytest.raises(ValueError, match="state 12"):
        dp.value_iteration(model10, V0=V0)


def test_descending_order_same_fixed_point(model10, vi10):
    res = dp.value_iteration(model10, theta=1e-10, order="descending")
    assert_allclose(res.V, vi10[0].V, atol=1e-8)


def test_separable_model_validation(model10):
    m = model10
    fields = dict(shape=m.shape, kx_offsets=m.kx_offsets, kx_weights=m.kx_weights,
                  ky_offsets=m.ky_offsets, ky_weights=m.ky_weights,
                  boundary_indptr=m.boundary_indptr, boundary_succ=m.boundary_succ,
                  boundary_prob=m.boundary_prob, reward=m.reward, terminal=m.terminal)
    assert SeparableGridMDP(**fields).n_states == 100
    with pytest.raises(ValueError, match="boundary_indptr"):
        SeparableGridMDP(**{**fields, "boundary_indptr": m.boundary_indptr[:-1]})
    with pytest.raises(ValueError, match="ky_offsets"):
        SeparableGridMDP(**{**fields, "ky_offsets": m.ky_offsets[:2]})
    with pytest.raises(ValueError, match="reward"):
        SeparableGridMDP(**{**fields, "reward": m.reward[:, :2]})


def test_greedy_ties_go_to_the_lowest_action():
    # two identical actions everywhere, and a third that is worse
    mdp = SparseMDP(2, 3, [0, 1, 2, 3, 3, 3, 3], [1, 1, 1], [1.0, 1.0, 1.0],
                    [[-1.0, -1.0, -2.0], [0.0, 0.0, 0.0]], [False, True])
    res = dp.value_iteration(mdp, theta=1e-9)
    assert_array_equal(res.policy, [0, 0])
    assert_allclose(res.V, [-1.0, 0.0])
    assert_array_equal(dp.greedy(mdp, np.array([0.0, 0.0])), [0, 0])


def test_value_iteration_independent_of_thread_count(model10):
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has a single thread here")
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = dp.value_iteration(model10, theta=1e-8)
        numba.set_num_threads(2)
        two = dp.value_iteration(model10, theta=1e-8)
    finally:
        numba.set_num_threads(before)
    assert_array_equal(one.V, two.V)
    assert_array_equal(one.residuals, two.residuals)


def _ssp_system(n, seed=0):
    """I - P of a random banded substochastic P (rows sum to 0.9: each state ends at rate 0.1);
    banded, as a grid's, so that its LU stays cheap."""
    import scipy.sparse as sp
    rng = np.random.default_rng(seed)
    k = 8
    cols = (np.arange(n)[:, None] + rng.integers(-30, 31, size=(n, k))) % n
    vals = rng.random((n, k))
    vals *= 0.9 / vals.sum(axis=1, keepdims=True)
    P = sp.csr_matrix((vals.ravel(), cols.ravel(), np.arange(0, n * k + 1, k)), shape=(n, n))
    return (sp.identity(n, format="csc") - P.tocsc()).tocsc(), -1.0 - 400 * rng.random(n)


def test_linear_solve_krylov_path_matches_lu_and_falls_back(monkeypatch):
    import scipy.sparse.linalg as spla
    A, b = _ssp_system(dp.KRYLOV_MIN_STATES + 500)
    lu = spla.spsolve(A, b)
    x = dp._linear_solve(A, b)
    assert not np.array_equal(x, lu)                       # the iterative answer was kept
    assert np.abs(A @ x - b).max() <= dp.KRYLOV_RESIDUAL * np.abs(b).max()
    assert_allclose(x, lu, rtol=1e-11)
    # an iteration that does not converge, or breaks down, leaves the LU solve's answer
    monkeypatch.setattr(spla, "bicgstab", lambda A, b, **kw: (np.zeros_like(b), 7))
    assert_array_equal(dp._linear_solve(A, b), lu)

    def breaks(A, b, **kw):
        raise FloatingPointError("divide by zero")
    monkeypatch.setattr(spla, "bicgstab", breaks)
    assert_array_equal(dp._linear_solve(A, b), lu)
    # a small system is solved by LU at once
    small_A, small_b = _ssp_system(50)
    assert_array_equal(dp._linear_solve(small_A, small_b), spla.spsolve(small_A, small_b))
