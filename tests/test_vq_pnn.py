"""vqmdp.vq.pnn: pairwise nearest neighbour clustering (Fig. 3.8, Eq. 3.24-3.29, 3.34)."""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from vq_reference import cluster_cost, map_distortion, random_tables, ref_nu_eps, ref_pnn
from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.pnn import clustering_from_labels, pnn, pnn_bruteforce
from vqmdp.vq.vqmap import VQMap


def assert_same(a, b):
    assert_array_equal(a.assignment, b.assignment)
    assert_array_equal(a.codebook, b.codebook)
    assert a.total == b.total


# ----------------------------------------------------------------------------- against Fig. 3.8
@pytest.mark.parametrize("kind", ["ties", "dyadic"])
@pytest.mark.parametrize("seed", range(8))
def test_pnn_equals_bruteforce_and_reference(kind, seed):
    """Exact arithmetic (integers or multiples of 1/64), so equal merge costs are really equal
    and all three must break ties the same way: lexicographically smallest (i, j)."""
    rng = np.random.default_rng([seed, kind == "ties"])
    for _ in range(25):
        dist = random_tables(rng, kind=kind)
        Nv = dist.shape[0]
        grid = list(range(1, Nv + 1))
        fast, brute, ref = pnn(dist, grid), pnn_bruteforce(dist, grid), ref_pnn(dist)
        assert sorted(fast) == sorted(brute) == grid
        for c in grid:
            assert_same(fast[c], brute[c])
            assignment, codebook, total = ref[c]
            assert_array_equal(fast[c].assignment, assignment)
            assert_array_equal(fast[c].codebook, codebook)
            assert fast[c].total == total
            assert fast[c].n_codewords == c
            assert_array_equal(np.unique(fast[c].assignment), np.arange(c))
            # Eq. 3.29: the total is the sum of the cluster costs
            assert fast[c].total == sum(cluster_cost(dist, np.flatnonzero(fast[c].assignment == k))
                                        for k in range(c))


# Tables on which the fast kernel agrees with Fig. 3.8 only if both of its tie rules hold: a
# merged cluster whose cost ties a neighbour's best takes over when its index is smaller, and
# the pair to merge is the lexicographically smallest among equal costs (either rule alone
# covers for the other). Found by breaking both rules and searching random tables.
TIE_CASES = [
    [[[0, 1, 2], [0, 2, 2]], [[2, 2, 2], [2, 2, 1]], [[2, 0, 1], [1, 0, 1]],
     [[1, 2, 0], [1, 0, 0]], [[1, 1, 2], [2, 2, 0]]],
    [[[1, 0, 1], [0, 1, 0]], [[1, 0, 1], [1, 0, 0]], [[0, 0, 0], [2, 0, 1]],
     [[2, 1, 0], [0, 1, 1]], [[0, 2, 1], [1, 2, 0]], [[0, 2, 2], [1, 0, 0]]],
    [[[0, 2], [2, 0]], [[2, 2], [1, 2]], [[1, 1], [0, 1]], [[0, 0], [1, 1]], [[2, 1], [1, 2]],
     [[2, 0], [2, 0]], [[0, 1], [0, 2]]],
]


@pytest.mark.parametrize("case", range(len(TIE_CASES)))
def test_tie_cases(case):
    dist = np.array(TIE_CASES[case], dtype=np.float64)
    grid = list(range(1, dist.shape[0] + 1))
    fast, brute, ref = pnn(dist, grid), pnn_bruteforce(dist, grid), ref_pnn(dist)
    for c in grid:
        assert_same(fast[c], brute[c])
        assert_array_equal(fast[c].assignment, ref[c][0])
        assert_array_equal(fast[c].codebook, ref[c][1])


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("kind", ["float", "ties"])
def test_pnn_equals_bruteforce_larger(seed, kind):
    rng = np.random.default_rng(100 + seed)
    Nv, Ne, M = int(rng.integers(30, 70)), int(rng.integers(2, 7)), 4
    dist = rng.random((Nv, Ne, M)) if kind == "float" else \
        rng.integers(0, 2, size=(Nv, Ne, M)).astype(float)
    grid = [1, 2, 3, 4, 5, 7, 10, 16, Nv - 1, Nv]
    fast, brute = pnn(dist, grid), pnn_bruteforce(dist, grid)
    for c in grid:
        assert_same(fast[c], brute[c])
    totals = [fast[c].total for c in grid]
    assert all(a >= b for a, b in zip(totals, totals[1:]))   # every merge costs delta >= 0


def test_pnn_on_puddle_distortions(vi10, model10):
    res = vi10[1]
    d = vqd.state_value_distortion(model10, res.V, res.policy)
    for widths in [(1, 10), (2, 5), (1, 2)]:
        b = Blocking((10, 10), widths)
        table = vqd.blocked(d, b)
        grid = list(range(1, b.n_vectors + 1))
        fast, brute = pnn(table, grid), pnn_bruteforce(table, grid)
        for c in grid:
            assert_same(fast[c], brute[c])
            vq = VQMap.from_clustering(fast[c], b, 4)
            assert abs(map_distortion(d, vq.to_policy()) - fast[c].total) <= 1e-9 * (1 + fast[c].total)
        # N_c = N_nu loses nothing: the map itself, whose distortion is 0
        assert fast[b.n_vectors].total == 0.0
        assert_array_equal(VQMap.from_clustering(fast[b.n_vectors], b, 4).to_policy()[~model10.terminal],
                           res.policy[~model10.terminal])


@pytest.mark.parametrize("seed, shape, widths", [
    (0, (6, 8), (1, 8)), (1, (6, 8), (2, 2)), (2, (6, 8), (3, 1)),
    (3, (4, 9), (1, 9)), (4, (4, 9), (2, 3)), (5, (4, 9), (4, 1)),
])
def test_total_is_eq_3_28_of_the_vq_map(seed, shape, widths):
    """Random per-state d on a grid: the clustering's total equals sum_i d(i, pi'(i)) of the
    policy that the resulting VQ map stands for."""
    rng = np.random.default_rng(seed)
    n_y, n_x = shape
    M = int(rng.integers(2, 6))
    d = rng.integers(0, 5, size=(n_y * n_x, M)).astype(float)
    b = Blocking((n_y, n_x), widths)
    nu, eps = ref_nu_eps((n_y, n_x), widths, np.arange(n_y * n_x))
    table = np.empty((b.n_vectors, b.n_elements, M))
    table[nu, eps] = d
    grid = list(range(1, b.n_vectors + 1))
    for c, cl in pnn(table, grid).items():
        vq = VQMap.from_clustering(cl, b, M)
        policy = cl.codebook[cl.assignment[nu], eps]        # Fig. 3.6, by hand
        assert_array_equal(vq.to_policy(), policy)
        assert map_distortion(d, policy) == cl.total


@pytest.mark.parametrize("seed", range(5))
def test_n_c_equal_n_nu_is_lossless(seed):
    rng = np.random.default_rng(seed)
    dist = rng.random((int(rng.integers(1, 40)), 5, 4))
    Nv = dist.shape[0]
    cl = pnn(dist, [Nv])[Nv]
    assert_array_equal(cl.assignment, np.arange(Nv))
    assert_array_equal(cl.codebook, np.argmin(dist, axis=2))
    assert cl.total == pytest.approx(dist.min(axis=2).sum(), rel=1e-14)
    # and N_c = 1: one codeword, Eq. 3.26 over all vectors
    one = pnn(dist, [1])[1]
    assert_array_equal(one.assignment, np.zeros(Nv))
    assert_array_equal(one.codebook, [np.argmin(dist.sum(axis=0), axis=1)])


def test_requests_are_independent():
    """Asking for one N_c or for many, in any order and with repeats, gives the same clusters."""
    rng = np.random.default_rng(7)
    dist = rng.integers(0, 3, size=(25, 3, 4)).astype(float)
    many = pnn(dist, [25, 3, 9, 1, 9, 14])
    assert sorted(many) == [1, 3, 9, 14, 25]
    for c in many:
        assert_same(many[c], pnn(dist, [c])[c])
        assert_same(many[c], pnn_bruteforce(dist, (c,))[c])


def test_clustering_from_labels():
    dist = np.array([[[0.0, 2.0]], [[1.0, 0.0]], [[0.0, 5.0]]])  # (3 vectors, 1 element, 2 actions)
    cl = clustering_from_labels(dist, np.array([7, 2, 7]))
    assert_array_equal(cl.assignment, [1, 0, 1])                 # ids renumbered in id order
    assert_array_equal(cl.codebook, [[1], [0]])
    assert cl.total == 0.0
    cl = clustering_from_labels(dist, np.array([0, 0, 0]))
    assert_array_equal(cl.codebook, [[0]])                       # column sums (1, 7)
    assert cl.total == 1.0


# ----------------------------------------------------------------------------- errors
def test_errors():
    dist = np.zeros((5, 2, 3))
    for bad in ([0], [6], [], [1, 6], [-1, 3]):
        with pytest.raises(ValueError, match=r"N_c must lie in 1\.\.N_nu = 5"):
            pnn(dist, bad)
        with pytest.raises(ValueError, match=r"N_c must lie in 1\.\.N_nu = 5"):
            pnn_bruteforce(dist, bad)
    for value in (np.nan, np.inf, -np.inf):
        bad = dist.copy()
        bad[3, 1, 2] = value
        with pytest.raises(ValueError, match="is not finite"):
            pnn(bad, [2])
        with pytest.raises(ValueError, match="is not finite"):
            pnn_bruteforce(bad, [2])
    with pytest.raises(ValueError, match=r"\(N_nu, N_eps, M\)"):
        pnn(np.zeros((5, 3)), [2])


def test_non_finite_message_names_plain_indices():
    bad = np.zeros((5, 2, 3))
    bad[3, 1, 2] = np.nan
    with pytest.raises(ValueError, match=r"= \(3, 1, 2\) is not finite"):
        pnn(bad, [2])
