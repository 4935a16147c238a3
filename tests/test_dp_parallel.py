"""vqmdp.dp on SparseMDPs: the compact sweep layout (SweepRows), the serial sweep over it
(bit for bit the plain CSR loop of Fig. 2.5) and the block Gauss-Seidel sweep (blocks > 1)."""
from __future__ import annotations

import numba
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp import dp
from vqmdp.mdp import SparseMDP


def random_mdp(seed, N=60, M=4, max_succ=8, terminal_fraction=0.15, continuous=True):
    """Absorbing final states (value 0 or random); every live row sends at least 0.05 of its
    mass straight to a final state, so every policy ends and value iteration converges.
    Row lengths vary (2..max_succ + 1) so that the 4/2/1-row groups of the sweep all occur;
    ``continuous=False`` draws probabilities from few distinct values."""
    rng = np.random.default_rng(seed)
    terminal = np.zeros(N, dtype=bool)
    terminal[rng.choice(N, max(1, int(terminal_fraction * N)), replace=False)] = True
    finals = np.flatnonzero(terminal)
    indptr, succ, prob = [0], [], []
    for s in range(N):
        for a in range(M):
            if terminal[s]:
                indptr.append(indptr[-1])
                continue
            k = int(rng.integers(1, max_succ + 1))
            t = rng.choice(N, size=k, replace=False)
            p = rng.random(k) if continuous else rng.integers(1, 4, size=k).astype(float)
            p = 0.95 * p / p.sum()
            t = np.append(t, rng.choice(finals))
            p = np.append(p, 1.0 - p.sum())
            order = rng.permutation(t.size)           # successors in no particular order
            succ += list(t[order])
            prob += list(p[order])
            indptr.append(indptr[-1] + t.size)
    reward = -1.0 - rng.random((N, M))
    values = np.where(terminal, rng.normal(size=N), 0.0)
    return SparseMDP(N, M, indptr, succ, prob, reward, terminal, values)


@numba.njit
def reference_sweep(indptr, succ, prob, reward, terminal, V, fixed, descending):
    """The plain CSR loop of Fig. 2.5: rows one after the other, entries in order."""
    N, M = reward.shape
    delta = 0.0
    for k in range(N):
        s = N - 1 - k if descending else k
        if terminal[s]:
            continue
        best = -np.inf
        a0, a1 = (0, M) if fixed[s] < 0 else (fixed[s], fixed[s] + 1)
        for a in range(a0, a1):
            r = s * M + a
            q = reward[s, a]
            for j in range(indptr[r], indptr[r + 1]):
                q += prob[j] * V[succ[j]]
            if q > best:
                best = q
        d = abs(best - V[s])
        if d > delta:
            delta = d
        V[s] = best
    return delta


def reference_vi(mdp, theta, order="ascending", fixed=None, max_sweeps=100_000):
    V = np.where(mdp.terminal, mdp.terminal_value, 0.0)
    fixed = np.full(mdp.n_states, -1, np.int64) if fixed is None else fixed
    residuals = []
    while len(residuals) < max_sweeps:
        residuals.append(reference_sweep(mdp.indptr, mdp.succ, mdp.prob, mdp.reward,
                                         mdp.terminal, V, fixed, order == "descending"))
        if residuals[-1] < theta:
            break
    return V, np.array(residuals)


def decode(rows, mdp):
    """(successor, probability) of every entry, read back from the layout."""
    N = mdp.n_states
    s_of = np.repeat(np.arange(N), np.diff(rows.state_ptr.astype(np.int64)))
    succ = rows.succ.astype(np.int64) + (s_of - (1 << 15) if rows.relative else 0)
    prob = rows.table[rows.prob] if rows.table.size else rows.prob
    return succ, prob


# ----------------------------------------------------------------------------- layout
@pytest.mark.parametrize("case", ["puddle", "random", "few_probabilities"])
def test_sweep_rows_are_lossless(case, model10):
    mdp = {"puddle": lambda: model10.to_sparse(), "random": lambda: random_mdp(1),
           "few_probabilities": lambda: random_mdp(2, continuous=False)}[case]()
    rows = mdp.sweep_rows()
    assert rows is mdp.sweep_rows()                       # built once
    succ, prob = decode(rows, mdp)
    assert_array_equal(succ, mdp.succ)
    assert_array_equal(prob.view(np.uint64), mdp.prob.view(np.uint64))   # bit for bit
    assert_array_equal(rows.count.astype(np.int64).ravel(), np.diff(mdp.indptr))
    assert_array_equal(rows.state_ptr.astype(np.int64), mdp.indptr[::mdp.n_actions])
    assert rows.relative and rows.succ.dtype == np.uint16
    if case == "random":     # every probability different: codes would not save bytes
        assert rows.prob.dtype == np.float64 and rows.table.size == 0
    else:
        assert rows.prob.dtype == np.uint16 and rows.table.size == np.unique(mdp.prob).size
    assert rows.sweep_bytes(mdp.n_states, mdp.n_actions) < (
        mdp.nnz * 12 + (mdp.n_states * mdp.n_actions + 1) * 8)


def test_sweep_rows_fall_back_to_wide_entries():
    """Successors 2^15 or more states away: int32 indices; more than 2^16 distinct
    probabilities: float64; a row longer than 2^16 - 1 entries: uint32 counts."""
    N = 70_000
    rng = np.random.default_rng(3)
    p = rng.random(N - 1)
    p /= p.sum()
    # state 0: one row to every other state; state 1..: final
    mdp = SparseMDP(N, 1, np.r_[0, np.full(N, N - 1)], np.arange(1, N), p,
                    np.zeros((N, 1)), np.r_[False, np.ones(N - 1, bool)],
                    np.r_[0.0, rng.normal(size=N - 1)])
    rows = mdp.sweep_rows()
    assert not rows.relative and rows.succ.dtype == np.uint32
    assert rows.table.size == 0 and rows.prob.dtype == np.float64
    assert rows.count.dtype == np.uint32
    succ, prob = decode(rows, mdp)
    assert_array_equal(succ, mdp.succ)
    assert_array_equal(prob, mdp.prob)
    res = dp.value_iteration(mdp, theta=1e-12)
    V, _ = reference_vi(mdp, 1e-12)
    assert_array_equal(res.V, V)


# ----------------------------------------------------------------------------- serial sweep
@pytest.mark.parametrize("M", [1, 2, 3, 4, 5, 7])
@pytest.mark.parametrize("order", ["ascending", "descending"])
def test_serial_sweep_is_the_plain_csr_loop_bit_for_bit(M, order):
    for seed in range(3):
        mdp = random_mdp(seed, M=M, continuous=seed != 1)
        res = dp.value_iteration(mdp, theta=1e-12, order=order)
        V, residuals = reference_vi(mdp, 1e-12, order)
        assert_array_equal(res.V, V)
        assert_array_equal(res.residuals, residuals)
        policy = np.random.default_rng(seed).integers(0, M, mdp.n_states)
        pe = dp.policy_evaluation(mdp, policy, theta=1e-12, order=order)
        V, residuals = reference_vi(mdp, 1e-12, order, fixed=np.where(mdp.terminal, 0, policy))
        assert_array_equal(pe.V, V)
        assert_array_equal(pe.residuals, residuals)


def test_serial_sweep_on_the_puddle_is_the_plain_csr_loop(model20):
    sparse = model20.to_sparse()
    res = dp.value_iteration(sparse, theta=1e-9)
    V, residuals = reference_vi(sparse, 1e-9)
    assert_array_equal(res.V, V)
    assert_array_equal(res.residuals, residuals)


# ----------------------------------------------------------------------------- block sweep
def test_block_bounds():
    mdp = random_mdp(4, N=50)
    for B in (1, 2, 3, 50):
        b = dp.block_bounds(mdp, B)
        assert b[0] == 0 and b[-1] == 50 and b.size == B + 1 and np.all(np.diff(b) >= 1)
    # about equal work: entries plus one per state
    work = np.diff(mdp.indptr[::mdp.n_actions]) + 1
    b = dp.block_bounds(mdp, 2)
    halves = work[:b[1]].sum(), work[b[1]:].sum()
    assert abs(halves[0] - halves[1]) <= 2 * work.max()
    for bad in (0, 51, 1.5):
        with pytest.raises(ValueError, match="blocks"):
            dp.block_bounds(mdp, bad)


@pytest.mark.parametrize("blocks", [2, 3, 8])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_block_sweep_reaches_the_fixed_point(blocks, seed):
    mdp = random_mdp(seed, N=80, M=3)
    serial = dp.value_iteration(mdp, theta=1e-13)
    block = dp.value_iteration(mdp, theta=1e-13, blocks=blocks)
    assert block.converged
    assert_allclose(block.V, serial.V, rtol=0, atol=1e-9)
    # and a linear solve of its own greedy policy gives the same values
    exact = dp.policy_evaluation(mdp, block.policy, method="direct").V
    assert_allclose(block.V, exact, rtol=0, atol=1e-9)
    assert_array_equal(block.V[mdp.terminal], mdp.terminal_value[mdp.terminal])


@pytest.mark.parametrize("order", ["ascending", "descending"])
def test_block_sweep_is_block_gauss_seidel(order):
    """Inside a block in place (in the given order), across blocks the values at the start of
    the sweep."""
    mdp = random_mdp(5, N=40, M=2)
    bounds = dp.block_bounds(mdp, 3)
    res = dp.value_iteration(mdp, theta=1e-12, max_sweeps=3, blocks=3, order=order)
    V = np.where(mdp.terminal, mdp.terminal_value, 0.0)
    fixed = np.full(mdp.n_states, -1, np.int64)
    for _ in range(3):
        new = V.copy()
        for lo, hi in zip(bounds[:-1], bounds[1:]):
            # a plain sweep over a copy of V that backs up lo..hi only (the rest held fixed)
            W = V.copy()
            outside = np.ones(mdp.n_states, bool)
            outside[lo:hi] = False
            reference_sweep(mdp.indptr, mdp.succ, mdp.prob, mdp.reward,
                            mdp.terminal | outside, W, fixed, order == "descending")
            new[lo:hi] = W[lo:hi]
        V = new
    assert_array_equal(res.V, V)


def test_one_block_is_the_serial_sweep(model10):
    sparse = model10.to_sparse()
    a = dp.value_iteration(sparse, theta=1e-9)
    b = dp.value_iteration(sparse, theta=1e-9, blocks=1)
    assert_array_equal(a.V, b.V)
    assert_array_equal(a.residuals, b.residuals)


def test_block_sweep_on_the_puddle(model20):
    sparse = model20.to_sparse()
    serial = dp.value_iteration(sparse, theta=1e-11)
    block = dp.value_iteration(sparse, theta=1e-11, blocks=2)
    assert_allclose(block.V, serial.V, rtol=0, atol=1e-9)
    assert_array_equal(block.policy, serial.policy)
    # the puddle's successors are near: cutting it in two costs few extra sweeps
    assert serial.sweeps <= block.sweeps <= serial.sweeps + 5


@pytest.mark.parametrize("blocks", [2, 3])
def test_block_sweep_independent_of_thread_count(blocks, model20):
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has a single thread here")
    mdps = [model20.to_sparse(), random_mdp(7, N=300)]
    before = numba.get_num_threads()
    try:
        for mdp in mdps:
            out = []
            for threads in (1, 2, 1, 2):
                numba.set_num_threads(threads)
                out.append(dp.value_iteration(mdp, theta=1e-10, blocks=blocks))
            for r in out[1:]:
                assert_array_equal(r.V, out[0].V)
                assert_array_equal(r.residuals, out[0].residuals)
    finally:
        numba.set_num_threads(before)


def test_block_sweep_resumes_exactly(model10):
    sparse = model10.to_sparse()
    full = dp.value_iteration(sparse, theta=1e-9, blocks=2)
    part = dp.value_iteration(sparse, theta=1e-9, blocks=2, max_sweeps=7)
    rest = dp.value_iteration(sparse, theta=1e-9, blocks=2, V0=part.V,
                              residuals0=part.residuals)
    assert_array_equal(rest.V, full.V)
    assert_array_equal(rest.residuals, full.residuals)


def test_block_policy_evaluation():
    mdp = random_mdp(8, N=70)
    policy = np.random.default_rng(0).integers(0, mdp.n_actions, mdp.n_states)
    exact = dp.policy_evaluation(mdp, policy, method="direct").V
    it = dp.policy_evaluation(mdp, policy, theta=1e-13, blocks=2)
    assert_allclose(it.V, exact, rtol=0, atol=1e-9)


def test_blocks_refused_on_the_separable_model(model10):
    with pytest.raises(ValueError, match="blocks"):
        dp.value_iteration(model10, blocks=2)
    with pytest.raises(ValueError, match="blocks"):
        dp.value_iteration(model10.to_sparse(), blocks=0)
