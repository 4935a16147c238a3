"""Pairwise nearest neighbour clustering (Fig. 3.8, Equitz 1989) with the cluster cost of
Eq. 3.25: D(K) = sum_e min_a T_K[e, a], where T_K[e, a] = sum_{v in K} d(mu(v, e), a) is
the cluster's table of summed distortions; its representative vector is argmin_a T_K
(Eq. 3.26).

``pnn`` is exact and fast: each cluster keeps its table, its nearest neighbour and the merge
cost to it, and after a merge only the merged cluster and the clusters that pointed at either
part are rescanned (Fraenti et al. 2000), O(tau N_nu^2) pair evaluations instead of the
O(N_nu^3) of ``pnn_bruteforce``, which is Fig. 3.8 line by line. Both merge the pair with the
smallest cost, ties going to the lexicographically smallest (i, j), and keep the smaller
index, so they give identical results.

Most pair evaluations are cut short. The merge cost is a sum over elements of gaps
min_a (T_i + T_k)[e, a] - min_a T_i[e, a] - min_a T_k[e, a], each >= 0, so a running lower
bound on that sum rules a pair out once it exceeds the cost below which the pair could still
matter (the best found so far, or the neighbour's current cost). The bound is 0 wherever the
two best actions agree and reads two table entries where they differ; it is kept per pair and
resumed when the pair is offered again with a higher threshold. A pair that is not ruled out is
summed in the order of ``_merge_cost``, so every cost compared is bit for bit the one of
``pnn_bruteforce``, and ties fall the same way. Memory: the tables plus 8 bytes per ordered
pair (54 MB at N_nu = 2,600).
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


# Relative slack of the abandon test. The cost is a sum of N_eps + 2 rounded terms whose
# rounding error is below (N_eps + 2) * 2^-53 * (|gaps| + |D_i| + |D_k|), about 1e-12 of them at
# N_eps = 5000: a pair is abandoned only when its gaps exceed the threshold by 1e-9 of that
# scale, so its exact cost is certainly above the threshold.
_SLACK = 1e-9


@numba.njit(cache=True)
def _minima(T, k, Tmin, Targ, Trun):
    """Per element of T[k]: minimum, first argmin and runner-up (the least value at any other
    action). Returns D = the sum of the minima, summed as _cost sums it, and the sum of their
    magnitudes (the scale of the abandon test)."""
    acc, mag = 0.0, 0.0
    for e in range(T.shape[1]):
        m, arg = T[k, e, 0], 0
        for a in range(1, T.shape[2]):
            if T[k, e, a] < m:
                m, arg = T[k, e, a], a
        r = np.inf
        for a in range(T.shape[2]):
            if a != arg and T[k, e, a] < r:
                r = T[k, e, a]
        Tmin[k, e] = m
        Targ[k, e] = arg
        Trun[k, e] = r
        acc += m
        mag += abs(m)
    return acc, mag


@numba.njit(cache=True)
def _limit(Dmag, i, k, thr):
    """Partial gap sums above this prove the cost of i and k > thr."""
    return thr + _SLACK * (abs(thr) + Dmag[i] + Dmag[k])


@numba.njit(cache=True, inline="always")
def _bounded_merge_cost(T, Tmin, Targ, Trun, D, low_at, e_at, i, k, lim):
    """(_merge_cost(T, D, i, k) bit for bit, True), or (inf, False) once that cost is
    certainly > thr, where lim = _limit(.., thr): never when it is <= thr, so comparisons with
    thr by < or == are exact. Callers first test low_at[i, k] > lim themselves: most pairs are
    ruled out by the stored bound, and that test is far cheaper than this call."""
    Ne = Tmin.shape[1]
    e0 = e_at[i, k]
    if lim < np.inf and e0 < Ne:
        # a cheap lower bound on the gaps first: where the best actions ai, ak differ, the gap
        # is the least over a of the two excesses T[., e, a] - min, which is the excess of k
        # at ai, of i at ak, or at any other action at least the sum of the runner-up excesses.
        # The same pair is offered again and again with rising thresholds (rescans), so the
        # partial sum is kept and resumed (elements below e_at summed to low_at) until i or k
        # changes
        low = np.float64(low_at[i, k])
        for e in range(e0, Ne):
            ai, ak = Targ[i, e], Targ[k, e]
            if ai != ak:
                low += min(T[k, e, ai] - Tmin[k, e], T[i, e, ak] - Tmin[i, e],
                           (Trun[i, e] - Tmin[i, e]) + (Trun[k, e] - Tmin[k, e]))
                if low > lim:
                    _keep_low(low_at, e_at, i, k, low, e + 1)
                    return np.inf, False
        _keep_low(low_at, e_at, i, k, low, Ne)
    acc, gap = 0.0, 0.0
    for e in range(Ne):
        s = Tmin[i, e] + Tmin[k, e]
        if Targ[i, e] == Targ[k, e]:
            # a common best action: min_a of the rounded sums is the rounded sum of the minima
            # (rounding is monotone), exactly what _merge_cost's loop finds
            acc += s
            continue
        # the least sum is at ai or ak unless some other action beats both: there each table
        # is at least its runner-up, so (rounding being monotone) the sum is at least theirs
        ai, ak = Targ[i, e], Targ[k, e]
        m = min(T[i, e, ai] + T[k, e, ai], T[i, e, ak] + T[k, e, ak])
        if m > Trun[i, e] + Trun[k, e]:
            m = T[i, e, 0] + T[k, e, 0]
            for a in range(1, T.shape[2]):
                x = T[i, e, a] + T[k, e, a]
                if x < m:
                    m = x
        acc += m
        gap += m - s                        # >= 0: a min of sums is >= the sum of the mins
        if gap > lim:
            return np.inf, False
    return acc - (D[i] + D[k]), True


@numba.njit(cache=True)
def _keep_low(low_at, e_at, i, k, low, e):
    """Store a partial bound (low >= 0) for both orders of the pair, rounded down to float32:
    scaled below its rounding error, and 0 where float32 would round it coarsely."""
    f = np.float32(min(low, 1e38) * (1.0 - 2.0 ** -22)) if low > 1e-30 else np.float32(0.0)
    low_at[i, k], low_at[k, i] = f, f
    e_at[i, k], e_at[k, i] = e, e


@numba.njit(cache=True)
def _forget(low_at, e_at, i):
    """Cluster i changed: its partial bounds no longer hold."""
    for k in range(low_at.shape[0]):
        low_at[i, k], low_at[k, i] = 0.0, 0.0
        e_at[i, k], e_at[k, i] = 0, 0


@numba.njit(cache=True)
def _offer(nn, nnd, k, l, c):
    """l, at exact cost c, becomes k's nearest neighbour if (c, l) is lexicographically less."""
    if c < nnd[k] or (c == nnd[k] and l < nn[k]):
        nn[k], nnd[k] = l, c


@numba.njit(cache=True)
def _most_alike(Targ):
    """For each vector another whose best actions differ from its own at the fewest elements
    (-1 if there is no other)."""
    Nv, Ne = Targ.shape
    fewest = np.full(Nv, Ne + 1, dtype=np.int64)
    guess = np.full(Nv, -1, dtype=np.int64)
    for i in range(Nv):
        for j in range(i + 1, Nv):
            h = 0
            for e in range(Ne):
                h += Targ[i, e] != Targ[j, e]
            if h < fewest[i]:
                fewest[i], guess[i] = h, j
            if h < fewest[j]:
                fewest[j], guess[j] = h, i
    return guess


@numba.njit(cache=True)
def _rescan(T, Tmin, Targ, Trun, D, Dmag, low_at, e_at, active, k, nn, nnd, seed, seed_cost):
    """Nearest neighbour of k: the smallest j of least cost, as a plain scan in j order finds.
    Starting from a known candidate (seed) only tightens the abandon threshold."""
    best, arg = seed_cost, seed
    for j in range(T.shape[0]):
        if j == k or j == seed or not active[j]:
            continue
        lim = _limit(Dmag, k, j, best)
        if low_at[k, j] > lim:
            continue
        c, exact = _bounded_merge_cost(T, Tmin, Targ, Trun, D, low_at, e_at, k, j, lim)
        if exact and (c < best or (c == best and j < arg)):
            best, arg = c, j
    nn[k], nnd[k] = arg, best


@numba.njit(cache=True)
def _pnn_kernel(dist, stops, labels_out):
    """Merge down to each N_c in ``stops`` (descending); writes labels per stop."""
    Nv, Ne = dist.shape[0], dist.shape[1]
    T, D, active, labels = _start(dist)
    Tmin = np.empty((Nv, Ne))
    Targ = np.empty((Nv, Ne), dtype=np.int32)
    Trun = np.empty((Nv, Ne))
    Dmag = np.empty(Nv)
    for k in range(Nv):
        D[k], Dmag[k] = _minima(T, k, Tmin, Targ, Trun)
    low_at = np.zeros((Nv, Nv), dtype=np.float32)
    e_at = np.zeros((Nv, Nv), dtype=np.int32)
    nn = np.full(Nv, -1, dtype=np.int64)
    nnd = np.full(Nv, np.inf)
    stale = np.zeros(Nv, dtype=np.bool_)
    seed_cost = np.full(Nv, np.inf)
    # each vector's nearest neighbour is the least (cost, index) over the others. Offering
    # first the vector whose best actions agree with its own most often (cheap and usually
    # close) makes the symmetric scan abandon early from the start; a cost above both
    # current bests changes neither
    guess = _most_alike(Targ)
    for i in range(Nv):
        g = guess[i]
        if g < 0:
            continue
        c, _ = _bounded_merge_cost(T, Tmin, Targ, Trun, D, low_at, e_at, i, g, np.inf)
        _offer(nn, nnd, i, g, c)
        _offer(nn, nnd, g, i, c)
    for i in range(Nv):
        for j in range(i + 1, Nv):
            if guess[i] == j or guess[j] == i:
                continue
            lim = _limit(Dmag, i, j, max(nnd[i], nnd[j]))
            if low_at[i, j] > lim:
                continue
            c, exact = _bounded_merge_cost(T, Tmin, Targ, Trun, D, low_at, e_at, i, j, lim)
            if exact:
                _offer(nn, nnd, i, j, c)
                _offer(nn, nnd, j, i, c)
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
        # _merge, with the minima kept (D[i] is the value _cost gives)
        T[i] += T[j]
        D[i], Dmag[i] = _minima(T, i, Tmin, Targ, Trun)
        active[j] = False
        for v in range(Nv):
            if labels[v] == j:
                labels[v] = i
        _forget(low_at, e_at, i)
        n -= 1
        # clusters that pointed at either part must look again; the others only compare
        # their neighbour with the merged cluster
        for k in range(Nv):
            stale[k] = active[k] and k != i and (nn[k] == i or nn[k] == j)
        # i's nearest neighbour, the least (cost, index): the stale first, whose costs are
        # needed exactly anyway (they seed their rescans) and which are close to i
        best, arg = np.inf, -1
        for k in range(Nv):
            if stale[k]:
                c, _ = _bounded_merge_cost(T, Tmin, Targ, Trun, D, low_at, e_at, i, k, np.inf)
                seed_cost[k] = c
                if c < best or (c == best and k < arg):
                    best, arg = c, k
        for k in range(Nv):
            if k == i or not active[k] or stale[k]:
                continue
            lim = _limit(Dmag, i, k, max(best, nnd[k]))
            if low_at[i, k] > lim:
                continue
            c, exact = _bounded_merge_cost(T, Tmin, Targ, Trun, D, low_at, e_at, i, k, lim)
            if not exact:
                continue
            if c < best or (c == best and k < arg):
                best, arg = c, k
            _offer(nn, nnd, k, i, c)
        nn[i], nnd[i] = arg, best
        for k in range(Nv):
            if stale[k]:
                _rescan(T, Tmin, Targ, Trun, D, Dmag, low_at, e_at, active, k, nn, nnd, i,
                        seed_cost[k])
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


@numba.njit(cache=True)
def _codebook(dist, assignment, n):
    """Eq. 3.26 per cluster, and each element's minimum: the summed tables with members added in
    vector order, as np.add.at adds them, then first argmins, as np.argmin finds them (numpy's
    add.at took longer than the whole clustering when called at every requested N_c)."""
    tables = np.zeros((n,) + dist.shape[1:])
    for v in range(dist.shape[0]):
        tables[assignment[v]] += dist[v]
    codebook = np.zeros((n, dist.shape[1]), dtype=np.int64)
    mins = np.empty((n, dist.shape[1]))
    for c in range(n):
        for e in range(dist.shape[1]):
            m, arg = tables[c, e, 0], 0
            for a in range(1, dist.shape[2]):
                if tables[c, e, a] < m:
                    m, arg = tables[c, e, a], a
            codebook[c, e], mins[c, e] = arg, m
    return codebook, mins


def clustering_from_labels(dist, labels) -> Clustering:
    """Codebook by Eq. 3.26 for a labelling (cluster ids renumbered 0..N_c-1 in id order)."""
    ids, assignment = np.unique(labels, return_inverse=True)
    assignment = assignment.astype(np.int64)
    codebook, mins = _codebook(np.ascontiguousarray(dist, dtype=np.float64), assignment, ids.size)
    return Clustering(assignment, codebook, float(mins.sum()))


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


def pnn_free_vectors_aside(dist, n_codewords) -> dict[int, Clustering]:
    """``pnn`` with the free vectors set aside: a vector whose distortions are all zero (every
    state of it unvisited, like the going-to-ball states whose ball is off the field, or
    final) merges with any cluster at no cost and leaves its table unchanged, so it changes
    no merge of the others, but ties at cost 0 with every cluster make ``pnn`` rescan all of
    them at each of its merges (20 s instead of 2 s for 600 vectors of 135 elements). The
    other vectors are clustered by ``pnn``; the free ones join the cluster of the first other
    vector, or, for an N_c above the number of others, fill the codewords left over (the last
    takes the rest). Same total distortion as ``pnn`` wherever its merges have no ties."""
    dist = np.ascontiguousarray(dist, dtype=np.float64)
    stops = sorted({int(c) for c in n_codewords})
    if dist.ndim != 3 or not stops or stops[0] < 1 or stops[-1] > dist.shape[0]:
        return pnn(dist, n_codewords)  # its own checks and messages
    free = ~dist.reshape(dist.shape[0], -1).any(axis=1)
    if not free.any():
        return pnn(dist, stops)
    others, aside = np.flatnonzero(~free), np.flatnonzero(free)
    inner = pnn(dist[others], [c for c in stops if c <= others.size]) if others.size else {}
    out = {}
    for c in stops:
        labels = np.empty(dist.shape[0], dtype=np.int64)
        if c in inner:
            labels[others] = inner[c].assignment
            labels[aside] = inner[c].assignment[0]
        else:
            extra = c - others.size
            labels[others] = np.arange(others.size)
            labels[aside] = others.size + np.minimum(np.arange(aside.size), extra - 1)
        out[c] = clustering_from_labels(dist, labels)
    return out
