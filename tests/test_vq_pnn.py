"""vqmdp.vq.pnn: pairwise nearest neighbour clustering (Fig. 3.8, Eq. 3.24-3.29, 3.34)."""
from __future__ import annotations

import numba
import numpy as np
import pytest
from numpy.testing import assert_array_equal

from vq_reference import cluster_cost, map_distortion, random_tables, ref_nu_eps, ref_pnn
from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.pnn import _run as pnn_run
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


# ----------------------------------------------------------------------------- bounded pair costs
# The kernel of pnn before pair costs were bounded, abandoned early and resumed: plain
# nearest-neighbour bookkeeping, every pair costed in full (O(tau N_nu^2 N_eps M)). Kept here,
# self-contained, as the reference that the faster kernel must match bit for bit.
@numba.njit(cache=True)
def _prev_cost(T, k):
    acc = 0.0
    for e in range(T.shape[1]):
        m = T[k, e, 0]
        for a in range(1, T.shape[2]):
            if T[k, e, a] < m:
                m = T[k, e, a]
        acc += m
    return acc


@numba.njit(cache=True)
def _prev_merge_cost(T, D, i, j):
    acc = 0.0
    for e in range(T.shape[1]):
        m = T[i, e, 0] + T[j, e, 0]
        for a in range(1, T.shape[2]):
            x = T[i, e, a] + T[j, e, a]
            if x < m:
                m = x
        acc += m
    return acc - (D[i] + D[j])


@numba.njit(cache=True)
def _prev_rescan(T, D, active, k, nn, nnd):
    best, arg = np.inf, -1
    for j in range(T.shape[0]):
        if j != k and active[j]:
            c = _prev_merge_cost(T, D, k, j)
            if c < best:
                best, arg = c, j
    nn[k], nnd[k] = arg, best


@numba.njit(cache=True)
def _prev_record(stops, stop, n, labels, labels_out):
    while stop < stops.size and stops[stop] >= n:
        labels_out[stop] = labels
        stop += 1
    return stop


@numba.njit(cache=True)
def _prev_pnn_kernel(dist, stops, labels_out):
    Nv = dist.shape[0]
    T = dist.copy()
    D = np.empty(Nv)
    for k in range(Nv):
        D[k] = _prev_cost(T, k)
    active, labels = np.ones(Nv, dtype=np.bool_), np.arange(Nv)
    nn = np.full(Nv, -1, dtype=np.int64)
    nnd = np.full(Nv, np.inf)
    stale = np.zeros(Nv, dtype=np.bool_)
    for i in range(Nv):
        for j in range(i + 1, Nv):
            c = _prev_merge_cost(T, D, i, j)
            if c < nnd[i]:
                nnd[i], nn[i] = c, j
            if c < nnd[j]:
                nnd[j], nn[j] = c, i
    n = Nv
    stop = _prev_record(stops, 0, n, labels, labels_out)
    while n > 1 and stop < stops.size:
        bi, bj, bc = -1, -1, np.inf
        for k in range(Nv):
            if not active[k]:
                continue
            lo, hi = min(k, nn[k]), max(k, nn[k])
            if nnd[k] < bc or (nnd[k] == bc and (lo < bi or (lo == bi and hi < bj))):
                bc, bi, bj = nnd[k], lo, hi
        i, j = bi, bj
        T[i] += T[j]
        D[i] = _prev_cost(T, i)
        active[j] = False
        for v in range(Nv):
            if labels[v] == j:
                labels[v] = i
        n -= 1
        for k in range(Nv):
            stale[k] = active[k] and k != i and (nn[k] == i or nn[k] == j)
        best, arg = np.inf, -1
        for k in range(Nv):
            if k == i or not active[k]:
                continue
            c = _prev_merge_cost(T, D, i, k)
            if c < best:
                best, arg = c, k
            if not stale[k] and (c < nnd[k] or (c == nnd[k] and i < nn[k])):
                nn[k], nnd[k] = i, c
        nn[i], nnd[i] = arg, best
        for k in range(Nv):
            if stale[k]:
                _prev_rescan(T, D, active, k, nn, nnd)
        stop = _prev_record(stops, stop, n, labels, labels_out)
    _prev_record(stops, stop, 0, labels, labels_out)


def pnn_previous(dist, n_codewords):
    return pnn_run(_prev_pnn_kernel, dist, n_codewords)


def prototype_tables(rng, Nv, Ne, M, n_protos=5, flip=0.15, ties=False):
    """Vectors drawn from a few prototypes, each element 0 at one action and positive
    elsewhere, with some elements' best action moved: clusters exist, as in state-value
    distortions. ``ties``: small integers, so that many merge costs are equal."""
    best = rng.integers(0, M, size=(n_protos, Ne))
    proto = rng.integers(0, n_protos, size=Nv)
    b = best[proto]
    moved = rng.random((Nv, Ne)) < flip
    b[moved] = rng.integers(0, M, size=int(moved.sum()))
    if ties:
        d = rng.integers(1, 4, size=(Nv, Ne, M)).astype(np.float64)
    else:
        scale = rng.gamma(2.0, 1.0, size=(n_protos, Ne, M))
        d = scale[proto] * rng.lognormal(0.0, 0.3, size=(Nv, Ne, M))
    d[np.arange(Nv)[:, None], np.arange(Ne)[None, :], b] = 0.0
    return d


def assert_all_same(dist, grid, *, brute=True):
    fast, prev = pnn(dist, grid), pnn_previous(dist, grid)
    ref = pnn_bruteforce(dist, grid) if brute else prev
    for c in grid:
        assert_same(fast[c], prev[c])
        assert_same(fast[c], ref[c])


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("kind", ["ties", "zeros", "one-zero", "float"])
def test_bounded_kernel_equals_bruteforce_and_previous(kind, seed):
    """More actions than the short tests above (so the least merged sum is often at neither
    best action), integer tables where most costs tie, tables that are mostly 0, and tables
    with exactly one 0 per element; every N_c from N_nu down to 1."""
    rng = np.random.default_rng([seed, ["ties", "zeros", "one-zero", "float"].index(kind)])
    for _ in range(4):
        Nv, Ne, M = int(rng.integers(2, 40)), int(rng.integers(1, 12)), int(rng.choice([2, 5, 9, 38]))
        if kind == "ties":
            dist = rng.integers(0, 3, size=(Nv, Ne, M)).astype(np.float64)
        elif kind == "zeros":
            dist = rng.integers(1, 4, size=(Nv, Ne, M)) * (rng.random((Nv, Ne, M)) < 0.2)
            dist = dist.astype(np.float64)
        elif kind == "one-zero":
            dist = prototype_tables(rng, Nv, Ne, M, n_protos=int(rng.integers(1, 5)),
                                    ties=bool(seed % 2))
        else:
            dist = rng.random((Nv, Ne, M))
        assert_all_same(dist, list(range(1, Nv + 1)))


@pytest.mark.parametrize("seed", range(3))
def test_bounded_kernel_on_clustered_tables(seed):
    """Larger structured tables (38 actions) with all N_c: identical to the previous kernel
    and, on the smaller one, to Fig. 3.8."""
    rng = np.random.default_rng(200 + seed)
    dist = prototype_tables(rng, 70, 12, 38, ties=seed == 2)
    assert_all_same(dist, list(range(1, 71)))
    dist = prototype_tables(rng, 260, 25, 38, n_protos=12, ties=seed == 2)
    assert_all_same(dist, [1, 2, 3, 5, 10, 20, 50, 100, 200, 259, 260], brute=False)


@pytest.mark.parametrize("scale", [2.0 ** -140, 2.0 ** -100, 1e-9, 1.0, 2.0 ** 100, 2.0 ** 120])
def test_bounded_kernel_at_extreme_magnitudes(scale):
    """The kept partial bounds are float32: below its normal range and near its top they must
    still never rule out a pair that matters. Powers of 2 keep integer ties exact."""
    rng = np.random.default_rng(7)
    for ties in (True, False):
        dist = prototype_tables(rng, 30, 6, 9, n_protos=3, ties=ties) * scale
        assert_all_same(dist, list(range(1, 31)))


@pytest.mark.parametrize("seed", range(3))
def test_bounded_kernel_with_negative_and_wide_values(seed):
    """Exactness does not rest on d >= 0 or on similar magnitudes: the gaps are >= 0 for any
    finite table, and the abandon test is relative to the clusters' own scale."""
    rng = np.random.default_rng(300 + seed)
    Nv, Ne, M = 35, 7, 6
    dist = rng.choice([-1.0, 1.0], size=(Nv, Ne, M)) * 10.0 ** rng.uniform(-6, 6, size=(Nv, Ne, M))
    assert_all_same(dist, list(range(1, Nv + 1)))
    dist = np.round(dist[:, :, :3] * 1e3) / 1e3 - 1e6     # large common offset, small gaps
    assert_all_same(dist, list(range(1, Nv + 1)))


def test_bounded_kernel_identical_vectors():
    """All costs 0 (identical vectors), and two groups of identical vectors: ties everywhere."""
    rng = np.random.default_rng(11)
    one = rng.random((1, 4, 5))
    assert_all_same(np.repeat(one, 12, axis=0), list(range(1, 13)))
    two = np.concatenate([np.repeat(one, 5, axis=0), np.repeat(rng.random((1, 4, 5)), 6, axis=0)])
    assert_all_same(two[rng.permutation(11)], list(range(1, 12)))


# Tables on which a kernel without the abandon test's slack (first) or with its partial bounds
# kept in float32 rounded to nearest (second, below float32's normal range) differs from
# Fig. 3.8. Found by breaking either and searching random tables.
ROUNDING_CASES = [
    [[[33000000.1, 33000000.2], [1000000.2, 1000000.2]], [[1000000.0, 1000000.0], [0.1, 0.1]],
     [[0.0, 0.2], [33000000.0, 33000000.3]], [[33000000.3, 33000000.3], [0.2, 0.1]],
     [[33000000.1, 33000000.0], [0.1, 0.1]], [[1000000000.2, 1000000000.0], [0.30000000000000004, 0.2]],
     [[1000000000.1, 1000000000.1], [0.2, 0.2]], [[1000000.3, 1000000.2], [33000000.0, 33000000.1]]],
    [[[2.0000000000000002e-39, 0.0, 3e-39, 0.0]], [[0.0, 1.0000000000000001e-39, 1.0000000000000001e-39,
                                                      1.0000000000000001e-39]],
     [[3e-39, 1.0000000000000001e-39, 0.0, 3e-39]],
     [[1.0000001999999999e-32, 9.999999999999999e-33, 9.999999999999999e-33, 1.0000003e-32]]],
]


@pytest.mark.parametrize("case", range(len(ROUNDING_CASES)))
def test_rounding_cases(case):
    dist = np.array(ROUNDING_CASES[case], dtype=np.float64)
    assert_all_same(dist, list(range(1, dist.shape[0] + 1)))


def test_free_vectors_set_aside_give_pnn_s_clustering():
    """All-zero vectors set aside: the other vectors are partitioned as by brute-force PNN on
    the whole table, with the same total at every N_c, and the free ones fill N_c above the
    others' count."""
    from vqmdp.vq.pnn import pnn_bruteforce, pnn_free_vectors_aside

    rng = np.random.default_rng(4)
    dist = rng.uniform(0.0, 1.0, (40, 6, 5))
    # the map's action is free, element by element (Eq. 3.22)
    dist[np.arange(40)[:, None], np.arange(6)[None], rng.integers(0, 5, (40, 6))] = 0.0
    free = np.array([1, 7, 8, 20, 33, 39])
    dist[free] = 0.0
    stops = [1, 2, 3, 5, 10, 20, 34, 36, 40]
    want = pnn_bruteforce(dist, stops)
    got = pnn_free_vectors_aside(dist, stops)
    others = np.setdiff1d(np.arange(40), free)
    for c in stops:
        assert got[c].n_codewords == c
        assert got[c].total == pytest.approx(want[c].total, abs=1e-9)
        if c <= others.size:
            a, b = got[c].assignment[others], want[c].assignment[others]
            # the same partition of the other vectors (labels may be numbered apart)
            assert len(set(zip(a, b))) == len(set(a)) == len(set(b))
    assert got[40].total == 0.0
