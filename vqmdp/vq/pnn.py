"""Pairwise nearest neighbour clustering (Fig. 3.8, Equitz 1989) with the cluster cost of
Eq. 3.25: D(K) = sum_e min_a T_K[e, a], where T_K[e, a] = sum_{v in K} d(mu(v, e), a) is
the cluster's table of summed distortions; its representative vector is argmin_a T_K
(Eq. 3.26).

``pnn`` is exact and fast: each cluster keeps its table, its nearest neighbour and the merge
cost to it, and after a merge only the merged cluster and the clusters that pointed at either
part are rescanned (Fraenti et al. 2000), O(tau N_nu^2 N_eps M) instead of the O(N_nu^3
N_eps M) of ``pnn_bruteforce``, which is Fig. 3.8 line by line. Both merge the pair with the
smallest cost, ties going to the lexicographically smallest (i, j), and keep the smaller
index, so they give identical results.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np


@dataclass
class Clustering:
    """Vectors assigned to clusters and the codebook of representative vectors."""

    assignment: np.ndarray  # (N_nu,) codeword index of each vector
    codebook: np.ndarray    # (N_c, N_eps) action indices
    total: float            # sum of the cluster costs, = sum_i d(i, pi'(i)) (Eq. 3.28-3.29)

    @property
    def n_codewords(self) -> int:
        return int(self.codebook.shape[0])


@numba.njit(cache=True)
def _cost(T, k):
    acc = 0.0
    for e in range(T.shape[1]):
        m = T[k, e, 0]
        for a in range(1, T.shape[2]):
            if T[k, e, a] < m:
                m = T[k, e, a]
        acc += m
    return acc


@numba.njit(cache=True)
def _merge_cost(T, D, i, j):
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
def _rescan(T, D, active, k, nn, nnd):
    best, arg = np.inf, -1
    for j in range(T.shape[0]):
        if j != k and active[j]:
            c = _merge_cost(T, D, k, j)
            if c < best:
                best, arg = c, j
    nn[k], nnd[k] = arg, best


@numba.njit(cache=True)
def _start(dist):
    """Cluster tables T, costs D, active flags and labels of the N_nu singleton clusters."""
    Nv = dist.shape[0]
    T = dist.copy()
    D = np.empty(Nv)
    for k in range(Nv):
        D[k] = _cost(T, k)
    return T, D, np.ones(Nv, dtype=np.bool_), np.arange(Nv)


@numba.njit(cache=True)
def _merge(T, D, active, labels, i, j):
    """K_i <- K_i u K_j, K_j <- empty (Fig. 3.8 lines 15-18)."""
    T[i] += T[j]
    D[i] = _cost(T, i)
    active[j] = False
    for v in range(labels.size):
        if labels[v] == j:
            labels[v] = i


@numba.njit(cache=True)
def _record(stops, stop, n, labels, labels_out):
    """Store the labels for every requested N_c that the count n has reached."""
    while stop < stops.size and stops[stop] >= n:
        labels_out[stop] = labels
        stop += 1
    return stop


@numba.njit(cache=True)
def _pnn_kernel(dist, stops, labels_out):
    """Merge down to each N_c in ``stops`` (descending); writes labels per stop."""
    Nv = dist.shape[0]
    T, D, active, labels = _start(dist)
    nn = np.full(Nv, -1, dtype=np.int64)
    nnd = np.full(Nv, np.inf)
    stale = np.zeros(Nv, dtype=np.bool_)
    for i in range(Nv):  # symmetric initial scan
        for j in range(i + 1, Nv):
            c = _merge_cost(T, D, i, j)
            if c < nnd[i]:
                nnd[i], nn[i] = c, j
            if c < nnd[j]:
                nnd[j], nn[j] = c, i
    n = Nv
    stop = _record(stops, 0, n, labels, labels_out)
    while n > 1 and stop < stops.size:
        # the pair with the smallest cost, ties to the smallest (i, j)
        bi, bj, bc = -1, -1, np.inf
        for k in range(Nv):
            if not active[k]:
                continue
            lo, hi = min(k, nn[k]), max(k, nn[k])
            if nnd[k] < bc or (nnd[k] == bc and (lo < bi or (lo == bi and hi < bj))):
                bc, bi, bj = nnd[k], lo, hi
        i, j = bi, bj
        _merge(T, D, active, labels, i, j)
        n -= 1
        # clusters that pointed at either part must look again; the others only compare
        # their neighbour with the merged cluster
        for k in range(Nv):
            stale[k] = active[k] and k != i and (nn[k] == i or nn[k] == j)
        best, arg = np.inf, -1
        for k in range(Nv):
            if k == i or not active[k]:
                continue
            c = _merge_cost(T, D, i, k)
            if c < best:
                best, arg = c, k
            if not stale[k] and (c < nnd[k] or (c == nnd[k] and i < nn[k])):
                nn[k], nnd[k] = i, c
        nn[i], nnd[i] = arg, best
        for k in range(Nv):
            if stale[k]:
                _rescan(T, D, active, k, nn, nnd)
        stop = _record(stops, stop, n, labels, labels_out)
    _record(stops, stop, 0, labels, labels_out)


@numba.njit(cache=True)
def _bruteforce_kernel(dist, stops, labels_out):
    Nv = dist.shape[0]
    T, D, active, labels = _start(dist)
    n = Nv
    stop = _record(stops, 0, n, labels, labels_out)
    while n > 1 and stop < stops.size:
        bi, bj, bc = -1, -1, np.inf
        for i in range(Nv - 1):
            if not active[i]:
                continue
            for j in range(i + 1, Nv):
                if active[j]:
                    c = _merge_cost(T, D, i, j)
                    if c < bc:
                        bc, bi, bj = c, i, j
        _merge(T, D, active, labels, bi, bj)
        n -= 1
        stop = _record(stops, stop, n, labels, labels_out)
    _record(stops, stop, 0, labels, labels_out)


def clustering_from_labels(dist, labels) -> Clustering:
    """Codebook by Eq. 3.26 for a labelling (cluster ids renumbered 0..N_c-1 in id order)."""
    ids, assignment = np.unique(labels, return_inverse=True)
    tables = np.zeros((ids.size,) + dist.shape[1:])
    np.add.at(tables, assignment, dist)
    codebook = np.argmin(tables, axis=2).astype(np.int64)
    total = float(np.min(tables, axis=2).sum())
    return Clustering(assignment.astype(np.int64), codebook, total)


def _run(kernel, dist, n_codewords):
    dist = np.ascontiguousarray(dist, dtype=np.float64)
    if dist.ndim != 3:
        raise ValueError(f"distortions must be (N_nu, N_eps, M), got shape {dist.shape}")
    if not np.all(np.isfinite(dist)):
        bad = np.argwhere(~np.isfinite(dist))[0]
        raise ValueError(f"distortion at (vector, element, action) = {tuple(int(k) for k in bad)} "
                         "is not finite")
    stops = sorted({int(c) for c in n_codewords}, reverse=True)
    if not stops or stops[-1] < 1 or stops[0] > dist.shape[0]:
        raise ValueError(f"N_c must lie in 1..N_nu = {dist.shape[0]}, got {sorted(stops)}")
    labels = np.empty((len(stops), dist.shape[0]), dtype=np.int64)
    kernel(dist, np.array(stops, dtype=np.int64), labels)
    return {c: clustering_from_labels(dist, labels[k]) for k, c in enumerate(stops)}


def pnn(dist, n_codewords) -> dict[int, Clustering]:
    """Exact PNN on distortions (N_nu, N_eps, M); one Clustering per requested N_c."""
    return _run(_pnn_kernel, dist, n_codewords)


def pnn_bruteforce(dist, n_codewords) -> dict[int, Clustering]:
    """Fig. 3.8 as written: every pair examined at every merge. For tests and benchmarks."""
    return _run(_bruteforce_kernel, dist, n_codewords)
