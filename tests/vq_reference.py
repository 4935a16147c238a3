"""Independent references for the VQ tests (thesis ch. 3), written from the equations and
figures, not from vqmdp.vq: blocking by numpy's own (un)ravel, the cluster cost of Eq. 3.25,
Fig. 3.8 in plain Python, Eq. 3.24 / 3.28 and an exhaustive search over assignments.
"""
from __future__ import annotations

import itertools

import numpy as np


# ----------------------------------------------------------------------------- blocking
def ref_nu_eps(shape, widths, i):
    """(nu(i), epsilon(i)) for rectangular blocks: block and in-block multi-indices, each
    raveled last axis fastest (the N-D form of Eq. 3.30)."""
    multi = np.unravel_index(np.asarray(i), shape)
    blocks = tuple(s // w for s, w in zip(shape, widths))
    nu = np.ravel_multi_index(tuple(m // w for m, w in zip(multi, widths)), blocks)
    eps = np.ravel_multi_index(tuple(m % w for m, w in zip(multi, widths)), widths)
    return nu, eps


def eq_3_30(n_x, w_x, w_y, i):
    """Eq. 3.30 on a grid of n_x cells per row, i = i_y n_x + i_x (Eq. 2.16)."""
    i = np.asarray(i)
    i_y, i_x = i // n_x, i % n_x
    return i_x // w_x + (n_x // w_x) * (i_y // w_y), i_x % w_x + w_x * (i_y % w_y)


def ref_state_table(shape, widths):
    """mu(i_nu, i_eps) for every pair, by inverting (nu, eps) over all states."""
    N = int(np.prod(shape))
    nu, eps = ref_nu_eps(shape, widths, np.arange(N))
    table = np.full((N // int(np.prod(widths)), int(np.prod(widths))), -1, dtype=np.int64)
    table[nu, eps] = np.arange(N)
    return table


# ----------------------------------------------------------------------------- distortions
def cluster_cost(dist, members):
    """Eq. 3.25: min over c of sum_{v in K} D_vector(v, c) = sum_e min_a sum_v d(v, e, a)."""
    if len(members) == 0:
        return 0.0
    return float(dist[list(members)].sum(axis=0).min(axis=1).sum())


def representative(dist, members):
    """Eq. 3.26 (ties to the lowest action index)."""
    return np.argmin(dist[list(members)].sum(axis=0), axis=1)


def vector_cost(dist, v, codeword):
    """Eq. 3.24: D_vector(v, c) = sum_e d(v, e, c_e)."""
    return float(sum(dist[v, e, int(codeword[e])] for e in range(dist.shape[1])))


def map_distortion(d_per_state, policy):
    """Eq. 3.28: sum_i d(i, pi'(i))."""
    return float(np.asarray(d_per_state)[np.arange(len(policy)), np.asarray(policy)].sum())


# ----------------------------------------------------------------------------- PNN (Fig. 3.8)
def ref_pnn(dist):
    """Fig. 3.8 line by line, run down to one cluster.

    Returns {N_c: (assignment, codebook, total)} for every N_c = N_nu .. 1; clusters are
    numbered in the order of their surviving index i, the pair of least delta (Eq. 3.34) is
    merged, ties to the lexicographically smallest (i, j), and K_i keeps the union.
    """
    Nv = dist.shape[0]
    K = [[i] for i in range(Nv)]
    D = [cluster_cost(dist, k) for k in K]

    def snapshot():
        alive = [i for i in range(Nv) if K[i]]
        assignment = np.empty(Nv, dtype=np.int64)
        for c, i in enumerate(alive):
            assignment[K[i]] = c
        codebook = np.array([representative(dist, K[i]) for i in alive], dtype=np.int64)
        return assignment, codebook, sum(D[i] for i in alive)

    out = {Nv: snapshot()}
    n = Nv
    while n > 1:
        best, bi, bj = np.inf, -1, -1
        for i in range(Nv - 1):
            for j in range(i + 1, Nv):
                if K[i] and K[j]:
                    delta = cluster_cost(dist, K[i] + K[j]) - D[i] - D[j]
                    if delta < best:
                        best, bi, bj = delta, i, j
        K[bi] = K[bi] + K[bj]
        D[bi] = cluster_cost(dist, K[bi])
        K[bj], D[bj] = [], 0.0
        n -= 1
        out[n] = snapshot()
    return out


# ----------------------------------------------------------------------------- exhaustive search
def exhaustive_optimum(dist, n_codewords):
    """min over every assignment of N_nu vectors to N_c clusters of sum_K D_cluster(K)."""
    Nv = dist.shape[0]
    best, arg = np.inf, None
    for labels in itertools.product(range(n_codewords), repeat=Nv):
        labels = np.array(labels)
        total = sum(cluster_cost(dist, np.flatnonzero(labels == c)) for c in range(n_codewords))
        if total < best:
            best, arg = total, labels
    return best, arg


def random_tables(rng, max_vectors=9, max_elements=3, max_actions=4, kind="ties"):
    """A random distortion table (N_nu, N_eps, M). ``ties``: integers 0..2, so many merge
    costs are equal; ``dyadic``: multiples of 1/64 below 4, exact in floating point."""
    Nv = int(rng.integers(1, max_vectors + 1))
    Ne = int(rng.integers(1, max_elements + 1))
    M = int(rng.integers(1, max_actions + 1))
    if kind == "ties":
        return rng.integers(0, 3, size=(Nv, Ne, M)).astype(np.float64)
    return rng.integers(0, 256, size=(Nv, Ne, M)) / 64.0
