"""vqmdp.vq.lloyd: the Lloyd iteration of Fig. 3.9 on distortion tables."""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from vq_reference import cluster_cost, exhaustive_optimum, map_distortion, vector_cost
from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.lloyd import lloyd
from vqmdp.vq.pnn import pnn
from vqmdp.vq.vqmap import VQMap


def costs(dist, codebook):
    """D_vector(v, c_k) (Eq. 3.24) for every vector and codeword."""
    return np.array([[vector_cost(dist, v, cw) for cw in codebook] for v in range(dist.shape[0])])


def nearest_total(dist, codebook):
    """The total after composing clusters around ``codebook`` (Fig. 3.9 lines 1-7)."""
    return float(costs(dist, codebook).min(axis=1).sum())


def check_result(dist, start, result, exact, fixed_point=True):
    """History never rises, the totals are those of the returned clustering, and it is a
    fixed point of both half-steps (the composition check only where ``fixed_point``: with
    tied distortions lloyd() can stop one step short, see test_stops_at_a_fixed_point_with_ties)."""
    cl = result.clustering
    Nc = np.asarray(start).shape[0]
    assert cl.codebook.shape == (Nc, dist.shape[1])
    assert cl.assignment.shape == (dist.shape[0],)
    assert cl.assignment.min() >= 0 and cl.assignment.max() < Nc
    assert cl.codebook.min() >= 0 and cl.codebook.max() < dist.shape[2]
    h = result.history
    assert h.shape == (result.iterations, 2)
    tol = 0.0 if exact else 1e-12 * (1.0 + np.abs(h).max())
    seq = np.concatenate([[nearest_total(dist, start)], h.ravel()])
    assert np.all(np.diff(seq) <= tol), seq                   # each half-step <= the previous
    # the reported total is sum_v D_vector(v, c_omega(v)) of the returned clustering
    own = costs(dist, cl.codebook)[np.arange(dist.shape[0]), cl.assignment]
    assert abs(own.sum() - cl.total) <= tol
    assert np.any(h[:, 1] == cl.total) and cl.total <= h[:, 1].min() + tol
    # fixed point: no vector is closer to another codeword (with this codebook) ...
    if fixed_point:
        assert np.all(own <= costs(dist, cl.codebook).min(axis=1) + tol)
    # ... and no codeword of a non-empty cluster can be improved (Eq. 3.26)
    for k in np.unique(cl.assignment):
        members = np.flatnonzero(cl.assignment == k)
        mine = sum(vector_cost(dist, v, cl.codebook[k]) for v in members)
        assert mine <= cluster_cost(dist, members) + tol


@pytest.mark.parametrize("kind", ["ties", "float"])
@pytest.mark.parametrize("seed", range(6))
def test_history_monotone_and_fixed_point(kind, seed):
    rng = np.random.default_rng([seed, kind == "ties"])
    for _ in range(20):
        Nv, Ne, M = int(rng.integers(2, 30)), int(rng.integers(1, 5)), int(rng.integers(2, 5))
        Nc = int(rng.integers(1, min(Nv, 8) + 1))
        dist = (rng.integers(0, 4, size=(Nv, Ne, M)).astype(float) if kind == "ties"
                else rng.random((Nv, Ne, M)))
        start = rng.integers(0, M, size=(Nc, Ne))
        keep = start.copy()
        res = lloyd(dist, start)
        assert_array_equal(start, keep)                       # the caller's codebook is untouched
        check_result(dist, start, res, exact=kind == "ties", fixed_point=kind == "float")


@pytest.mark.parametrize("seed", range(4))
def test_from_pnn_codebook_no_worse_than_pnn(seed):
    rng = np.random.default_rng(seed)
    dist = rng.random((40, 4, 4)) ** 3
    grid = [1, 2, 3, 5, 8, 13, 40]
    start = pnn(dist, grid)
    for c in grid:
        res = lloyd(dist, start[c].codebook)
        assert res.clustering.total <= start[c].total + 1e-12
        assert res.history[0, 0] <= start[c].total + 1e-12
        check_result(dist, start[c].codebook, res, exact=False)


def test_on_puddle_total_is_eq_3_28(vi10, model10):
    res = vi10[1]
    d = vqd.state_value_distortion(model10, res.V, res.policy)
    for widths in [(1, 10), (2, 5), (5, 2)]:
        b = Blocking((10, 10), widths)
        table = vqd.blocked(d, b)
        grid = list(range(1, b.n_vectors + 1))
        for c, start in pnn(table, grid).items():
            out = lloyd(table, start.codebook)
            assert out.clustering.total <= start.total + 1e-12
            vq = VQMap.from_clustering(out.clustering, b, 4)
            assert abs(map_distortion(d, vq.to_policy()) - out.clustering.total) <= 1e-9


# ----------------------------------------------------------------------------- empty clusters
def test_empty_clusters_closed_form():
    """Three vectors that each want their own action, started from three copies of one
    codeword: every vector composes to codeword 0 (ties to the lowest), codewords 1 and 2 are
    empty, and each takes the vector that gains most by having its own codeword."""
    dist = 1.0 - np.eye(3)[:, None, :]                        # d(v, e=0, a) = 0 iff a = v
    start = np.zeros((3, 1), dtype=np.int64)
    res = lloyd(dist, start)
    assert_array_equal(res.clustering.assignment, [0, 1, 2])
    assert_array_equal(res.clustering.codebook, [[0], [1], [2]])
    assert res.clustering.total == 0.0
    assert_array_equal(res.history[0], [0.0, 0.0])            # without reseeding it would be 2
    assert_array_equal(start, np.zeros((3, 1)))


def test_empty_cluster_with_nothing_to_gain():
    """All vectors alike: an empty cluster has no vector to take, and nothing breaks."""
    dist = np.tile(np.array([[[0.0, 1.0, 2.0], [2.0, 0.0, 1.0]]]), (5, 1, 1))
    start = np.array([[0, 1], [0, 1], [2, 2]])
    res = lloyd(dist, start)
    assert res.clustering.codebook.shape == (3, 2)
    assert res.clustering.total == 0.0
    assert np.unique(res.clustering.assignment).size == 1
    check_result(dist, start, res, exact=True)


@pytest.mark.parametrize("seed", range(5))
def test_duplicate_codewords(seed):
    rng = np.random.default_rng(50 + seed)
    for _ in range(20):
        Nv, Ne, M = int(rng.integers(3, 25)), int(rng.integers(1, 4)), int(rng.integers(2, 5))
        Nc = int(rng.integers(2, min(Nv, 6) + 1))
        dist = rng.integers(0, 5, size=(Nv, Ne, M)).astype(float)
        start = np.repeat(rng.integers(0, M, size=(1, Ne)), Nc, axis=0)   # all the same
        start[-1] = rng.integers(0, M, size=Ne)
        before = nearest_total(dist, start)
        res = lloyd(dist, start)
        assert res.clustering.n_codewords == Nc
        assert res.clustering.total <= before
        check_result(dist, start, res, exact=True, fixed_point=False)


# ----------------------------------------------------------------------------- exhaustive search
@pytest.mark.parametrize("seed", range(6))
def test_tiny_instances_against_exhaustive_search(seed):
    rng = np.random.default_rng(200 + seed)
    Nv, Ne, M, Nc = 6, 2, 3, 2 + seed % 2
    dist = rng.random((Nv, Ne, M))
    best, labels = exhaustive_optimum(dist, Nc)                # 2^6 or 3^6 assignments
    # the optimum is a fixed point of Lloyd: starting from its codebook changes nothing
    opt_codebook = np.array([np.argmin(dist[labels == k].sum(axis=0), axis=1) if np.any(labels == k)
                             else np.zeros(Ne, dtype=np.int64) for k in range(Nc)])
    at_opt = lloyd(dist, opt_codebook)
    assert at_opt.clustering.total == pytest.approx(best, rel=1e-12)
    # from PNN and from random codebooks Lloyd ends at a local optimum, never below the optimum
    starts = [pnn(dist, [Nc])[Nc].codebook] + [rng.integers(0, M, size=(Nc, Ne)) for _ in range(10)]
    for start in starts:
        res = lloyd(dist, start)
        assert res.clustering.total >= best - 1e-12
        check_result(dist, start, res, exact=False)


# ----------------------------------------------------------------------------- arguments
def test_max_iterations_and_errors():
    rng = np.random.default_rng(3)
    dist = rng.random((20, 3, 4))
    start = rng.integers(0, 4, size=(4, 3))
    one = lloyd(dist, start, max_iterations=1)
    assert one.iterations == 1 and one.history.shape == (1, 2)
    full = lloyd(dist, start)
    assert_array_equal(full.history[0], one.history[0])
    assert full.iterations >= 2                                # the last one confirms the stop
    with pytest.raises(ValueError, match="does not fit"):
        lloyd(dist, start[:, :2])
    with pytest.raises(ValueError, match="does not fit"):
        lloyd(dist[0], start)
    with pytest.raises(ValueError, match=r"outside 0\.\.3"):
        lloyd(dist, np.full((2, 3), 4))
    with pytest.raises(ValueError, match=r"outside 0\.\.3"):
        lloyd(dist, np.full((2, 3), -1))


# ----------------------------------------------------------------------------- known defects
# d(v, e, a) for 4 vectors, 2 elements, 2 actions. From C0 = [[1, 0], [0, 0]] Lloyd goes
#   compose (7): A1 = [1, 0, 0, 1]   compute (6): C1 = [[1, 1], [0, 0]]
#   compose (6): A2 = [0, 0, 0, 1] (v0, v2 tie 2 = 2 and 3 = 3, to the lowest codeword)
#   compute (6): C2 = [[0, 1], [0, 0]] (element 0 of cluster 0 ties 3 = 3, to action 0)
# and stops because 6 is not below 6; but under C2 vector 2 costs 4 in cluster 0 and 3 in
# cluster 1, so the returned (A2, C2) is not a fixed point and one more pass reaches 5.
TIE_TRAP = np.array([[[1, 2], [1, 0]],
                     [[0, 0], [2, 0]],
                     [[2, 1], [1, 2]],
                     [[1, 2], [0, 2]]], dtype=np.float64)
TIE_TRAP_START = np.array([[1, 0], [0, 0]])


def test_tie_trap_trace():
    """The hand trace above, one pass at a time."""
    one = lloyd(TIE_TRAP, TIE_TRAP_START, max_iterations=1)
    assert_array_equal(one.history, [[7.0, 6.0]])
    assert_array_equal(one.clustering.assignment, [1, 0, 0, 1])
    assert_array_equal(one.clustering.codebook, [[1, 1], [0, 0]])
    two = lloyd(TIE_TRAP, one.clustering.codebook, max_iterations=1)
    assert_array_equal(two.history, [[6.0, 6.0]])
    assert_array_equal(two.clustering.assignment, [0, 0, 0, 1])
    assert_array_equal(two.clustering.codebook, [[0, 1], [0, 0]])
    assert_array_equal(costs(TIE_TRAP, two.clustering.codebook), [[1, 2], [0, 2], [4, 3], [3, 1]])
    assert_array_equal(lloyd(TIE_TRAP, TIE_TRAP_START).history, [[7.0, 6.0], [6.0, 6.0]])


def test_stops_at_a_fixed_point_with_ties():
    res = lloyd(TIE_TRAP, TIE_TRAP_START)
    cl = res.clustering
    own = costs(TIE_TRAP, cl.codebook)[np.arange(4), cl.assignment]
    assert np.all(own <= costs(TIE_TRAP, cl.codebook).min(axis=1))
    assert cl.total == res.history[:, 1].min()


def test_zero_iterations_refused_cleanly():
    dist = np.zeros((3, 1, 2))
    try:
        res = lloyd(dist, np.zeros((1, 1), dtype=np.int64), max_iterations=0)
    except ValueError:
        return
    assert res.clustering.assignment.shape == (3,)
