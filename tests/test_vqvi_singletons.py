"""VQ value iteration (Fig. 4.4, 4.5) in the cases the thesis pins down.

- Every cluster a single state (1 x 1 blocks, N_c = N): Fig. 4.4 "is not different with the
  value iteration algorithm in Fig. 2.5", so wherever it starts it must end at V* with a
  greedy-optimal codebook.
- Fig. 4.5 (``monotone``) never lowers a value below the VQ map's own values; since each
  accepted change keeps V <= T_pi V, V stays a lower bound of the returned map's values.
- The separable backups (an x-convolution H updated in place) and the CSR backups compute the
  same sweeps.
"""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp import dp
from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.pnn import pnn
from vqmdp.vq.vqmap import VQMap
from vqmdp.vq.vqvi import element_groups, vq_value_iteration

KINDS = ["separable", "sparse"]


def _mdp(model, kind):
    return model if kind == "separable" else model.to_sparse()


@pytest.fixture(scope="module", params=[10, 20])
def case(request, model10, model20, vi10, vi20):
    n = request.param
    model, vi = (model10, vi10[0]) if n == 10 else (model20, vi20[0])
    return n, model, vi


def singleton_map(n, codebook=None):
    """omega = arange: every 1 x 1 block its own codeword; action 0 everywhere by default."""
    N = n * n
    codebook = np.zeros((N, 1), int) if codebook is None else np.asarray(codebook).reshape(N, 1)
    return VQMap(np.arange(N), codebook, Blocking((n, n), (1, 1)), 4)


def q_gap(model, V_star, policy):
    Q = dp.q_values(model, V_star)
    gap = Q.max(axis=1) - Q[np.arange(Q.shape[0]), policy]
    return gap[~model.terminal]


def test_singleton_groups_are_single_states(case):
    n, model, _ = case
    vm = singleton_map(n)
    ptr, states = element_groups(vm, model.terminal)
    assert ptr.size == n * n + 1
    sizes = np.diff(ptr)
    assert_array_equal(sizes, (~model.terminal).astype(int))     # finals have empty groups
    assert_array_equal(states, np.flatnonzero(~model.terminal))


# ----------------------------------------------------------------------------- Fig. 4.4, N_c = N
@pytest.mark.parametrize("kind", KINDS)
def test_free_singletons_from_zero_is_value_iteration(case, kind):
    n, model, vi = case
    mdp = _mdp(model, kind)
    res = vq_value_iteration(mdp, singleton_map(n), V0=np.zeros(n * n), method="free",
                             theta=1e-10, max_sweeps=5000)
    assert res.converged
    assert_allclose(res.V, vi.V, atol=1e-5)
    assert np.all(q_gap(model, vi.V, res.vqmap.to_policy()) < 1e-6)


@pytest.mark.parametrize("kind", KINDS)
def test_free_singletons_from_below_is_value_iteration(case, kind):
    """From V* - 5 the values rise every sweep, so the last sweep is also the best one."""
    n, model, vi = case
    mdp = _mdp(model, kind)
    V0 = np.where(model.terminal, model.terminal_value, vi.V - 5.0)
    res = vq_value_iteration(mdp, singleton_map(n), V0=V0, method="free", theta=1e-10,
                             max_sweeps=5000)
    assert res.converged and res.sweeps > 10
    assert np.all(np.diff(res.value_sums) >= 0)
    assert_allclose(res.V, vi.V, atol=1e-5)
    assert np.all(q_gap(model, vi.V, res.vqmap.to_policy()) < 1e-6)
    assert_array_equal(res.V[model.terminal], model.terminal_value[model.terminal])
    # the same sweeps as plain value iteration from V0 (cells in index order, as Fig. 2.5)
    plain = dp.value_iteration(model.to_sparse(), theta=1e-10, V0=V0)
    assert res.sweeps == plain.sweeps
    assert_allclose(res.V, plain.V, atol=1e-9)


@pytest.mark.parametrize("kind", KINDS)
def test_monotone_singletons_from_a_proper_map_reach_the_optimum(case, kind):
    """Up everywhere, right on the top row: reaches the goal, far from optimal."""
    n, model, vi = case
    mdp = _mdp(model, kind)
    start = np.full((n, n), 3)
    start[-1, :] = 1
    vm = singleton_map(n, start)
    V_start = dp.policy_evaluation(model, vm.to_policy(), method="direct").V
    assert (vi.V - V_start).max() > 50
    res = vq_value_iteration(mdp, vm, method="monotone", theta=1e-10, max_sweeps=5000)
    assert res.converged
    assert_allclose(res.V, vi.V, atol=1e-5)
    assert np.all(q_gap(model, vi.V, res.vqmap.to_policy()) < 1e-6)


def test_free_keeps_final_values_fixed(model10, vi10):
    V0 = vi10[0].V + 1.0
    res = vq_value_iteration(model10, singleton_map(10), V0=V0, method="free", theta=1e-10,
                             max_sweeps=5000)
    assert_array_equal(res.V[model10.terminal], model10.terminal_value[model10.terminal])
    assert_allclose(res.V, vi10[0].V, atol=1e-5)


# ----------------------------------------------------------------------------- Fig. 4.5 invariants
def pnn_maps(model, V, policy, cs):
    n = model.shape[0]
    b = Blocking.horizontal((n, n))
    d = vqd.blocked(vqd.state_value_distortion(model, V, policy), b)
    found = pnn(d, list(cs))
    return {c: VQMap.from_clustering(found[c], b, 4) for c in cs}


def random_map(n, widths, c, seed):
    rng = np.random.default_rng(seed)
    b = Blocking((n, n), widths)
    return VQMap(rng.integers(0, c, b.n_vectors), rng.integers(0, 4, (c, b.n_elements)), b, 4)


@pytest.fixture(scope="module")
def maps10(model10, vi10):
    return pnn_maps(model10, vi10[0].V, vi10[0].policy, (1, 2, 3, 4, 5))


@pytest.fixture(scope="module")
def maps20(model20, vi20):
    return pnn_maps(model20, vi20[0].V, vi20[0].policy, (1, 2, 3, 4, 5, 6))


def _start_values(mdp, vqmap, theta, evaluation_sweeps=1000):
    """Fig. 4.5 line 2 as vq_value_iteration documents it: an exact solve when the map reaches
    the goal from everywhere, else policy evaluation a fixed number of sweeps from 0."""
    try:
        return dp.policy_evaluation(mdp, vqmap.to_policy(), method="direct").V, True
    except ValueError:
        return dp.policy_evaluation(mdp, vqmap.to_policy(), theta=theta,
                                    max_sweeps=evaluation_sweeps).V, False


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("n", [10, 20])
def test_monotone_never_lowers_a_value(n, kind, model10, model20, maps10, maps20):
    model, maps = (model10, maps10) if n == 10 else (model20, maps20)
    mdp = _mdp(model, kind)
    theta = 1e-9
    checked_proper = 0
    for c, vm in maps.items():
        V_start, proper = _start_values(mdp, vm, theta)
        previous = V_start
        for k in range(1, 6):
            res = vq_value_iteration(mdp, vm, method="monotone", theta=theta, max_sweeps=k)
            assert res.sweeps == k or res.converged
            assert np.all(res.V >= V_start), (c, k)        # no state below its starting value
            assert np.all(res.V >= previous), (c, k)       # nor below the sweep before
            assert np.all(np.diff(res.value_sums) >= 0)
            assert_array_equal(res.V[model.terminal], model.terminal_value[model.terminal])
            previous = res.V
            if proper:
                # every accepted change keeps V <= T_pi V: the map stays proper and V is a
                # lower bound of its true values
                true = dp.policy_evaluation(model, res.vqmap.to_policy(), method="direct").V
                assert np.all(res.V <= true + 1e-8), (c, k)
        checked_proper += proper
        # and the values do rise somewhere (the run is not a no-op)
        assert res.V.sum() > V_start.sum() or res.converged
    assert checked_proper >= 3


# ----------------------------------------------------------------------------- separable = sparse
@pytest.mark.parametrize("n, widths, c", [(10, (1, 10), 3), (10, (2, 5), 5), (10, (10, 1), 2),
                                          (20, (1, 20), 4), (20, (4, 5), 3), (20, (20, 1), 5)])
def test_free_separable_and_sparse_sweeps_agree(n, widths, c, model10, model20, vi10, vi20):
    """Fig. 4.4 has no acceptance test: the two backups give the same sweep, bit for bit up to
    rounding, so an error in the in-place update of H shows at once."""
    model, vi = (model10, vi10[0]) if n == 10 else (model20, vi20[0])
    vm = random_map(n, widths, c, seed=n + c)
    # random offsets break the symmetric ties (right/up beside the goal corner) that rounding
    # would otherwise decide differently in the two summation orders
    rng = np.random.default_rng(c)
    for scale in (0.1, 3.0):
        V0 = np.where(model.terminal, 0.0, vi.V - rng.uniform(0, scale, n * n))
        for k in (1, 2, 3, 5):
            a = vq_value_iteration(model, vm, V0=V0, method="free", theta=1e-12, max_sweeps=k)
            b = vq_value_iteration(model.to_sparse(), vm, V0=V0, method="free", theta=1e-12,
                                   max_sweeps=k)
            assert a.sweeps == b.sweeps == k
            assert_array_equal(a.vqmap.codebook, b.vqmap.codebook)
            assert_allclose(a.V, b.V, atol=1e-9)
            assert_allclose(a.value_sums, b.value_sums, rtol=1e-12)


def _differ_only_on_ties(model, vm, V, cb_a, cb_b, tol=1e-9):
    """Codebook entries that differ must be actions with the same summed backup under V."""
    ptr, states = element_groups(vm, model.terminal)
    Q = dp.q_values(model.to_sparse(), V)
    Ne = vm.blocking.n_elements
    for ci, e in np.argwhere(cb_a != cb_b):
        g = ci * Ne + e
        S = states[ptr[g]:ptr[g + 1]]
        sums = Q[S].sum(axis=0)
        assert abs(sums[cb_a[ci, e]] - sums[cb_b[ci, e]]) < tol, (ci, e, sums)


@pytest.mark.parametrize("n, cs", [(10, (1, 3, 4)), (20, (4, 5, 6))])
def test_monotone_separable_and_sparse_converge_alike(n, cs, model10, model20, maps10, maps20):
    model, maps = (model10, maps10) if n == 10 else (model20, maps20)
    for c in cs:
        vm = maps[c]
        a = vq_value_iteration(model, vm, method="monotone", theta=1e-9, max_sweeps=300)
        b = vq_value_iteration(model.to_sparse(), vm, method="monotone", theta=1e-9,
                               max_sweeps=300)
        assert a.converged and b.converged
        assert_allclose(a.V, b.V, atol=1e-8)
        _differ_only_on_ties(model, vm, a.V, a.vqmap.codebook, b.vqmap.codebook)


@pytest.mark.parametrize("c, sweeps", [(3, 300), (5, 1)])
def test_monotone_separable_and_sparse_agree_sweep_by_sweep(c, sweeps, model20, maps20):
    vm = maps20[c]
    a = vq_value_iteration(model20, vm, method="monotone", theta=1e-9, max_sweeps=sweeps)
    b = vq_value_iteration(model20.to_sparse(), vm, method="monotone", theta=1e-9,
                           max_sweeps=sweeps)
    assert_allclose(a.V, b.V, atol=1e-8)
    assert_array_equal(a.vqmap.codebook, b.vqmap.codebook)
