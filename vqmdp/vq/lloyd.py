"""Lloyd iteration (Fig. 3.9) on distortion tables (N_nu, N_eps, M).

Alternates the composition of clusters (each vector to the codeword of least
D_vector, Eq. 3.24; ties to the lowest codeword) and the computation of representative
vectors (Eq. 3.26), recording the total after each half-step, until the total stops
decreasing. A cluster left empty takes the vector that gains most by having its own
codeword (its current cost minus its best possible cost), which never raises the total.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from .pnn import Clustering


@dataclass
class LloydResult:
    clustering: Clustering
    history: np.ndarray  # (iterations, 2): totals after composition and after computation;
    # the returned clustering is the last one that lowered the total
    iterations: int


@numba.njit(parallel=True, cache=True)
def _vector_costs(dist, codebook):
    """cost[v, c] = sum_e dist[v, e, codebook[c, e]]."""
    Nv, Ne, _ = dist.shape
    Nc = codebook.shape[0]
    cost = np.empty((Nv, Nc))
    for v in numba.prange(Nv):
        for c in range(Nc):
            acc = 0.0
            for e in range(Ne):
                acc += dist[v, e, codebook[c, e]]
            cost[v, c] = acc
    return cost


@numba.njit(cache=True)
def _tables(dist, assignment, Nc):
    T = np.zeros((Nc, dist.shape[1], dist.shape[2]))
    for v in range(dist.shape[0]):
        T[assignment[v]] += dist[v]
    return T


def fill_empty_clusters(assignment, own, best_own, codebook, own_codeword) -> list:
    """Lloyd's empty-cluster rule, in place: each empty cluster c (ascending) takes the vector
    that gains most by its own codeword (``own`` its current cost, ``best_own`` its best
    possible cost, ``own_codeword(v)`` that codeword), from a cluster that keeps at least one
    vector; it stops when no vector gains. Returns the moves (vector, old cluster, new)."""
    counts = np.bincount(assignment, minlength=codebook.shape[0])
    moves = []
    if not np.any(counts == 0):
        return moves
    best_own = best_own() if callable(best_own) else best_own
    gain = own - best_own
    for c in np.flatnonzero(counts == 0):
        movable = counts[assignment] > 1
        if not np.any(movable & (gain > 0)):
            break
        v = int(np.argmax(np.where(movable, gain, -np.inf)))
        moves.append((v, int(assignment[v]), int(c)))
        counts[assignment[v]] -= 1
        assignment[v], counts[c] = c, 1
        codebook[c] = own_codeword(v)
        own[v] = best_own[v]
        gain[v] = 0
    return moves


def _compose(dist, codebook):
    cost = _vector_costs(dist, codebook)
    assignment = np.argmin(cost, axis=1)
    own = cost[np.arange(cost.shape[0]), assignment]
    fill_empty_clusters(assignment, own, lambda: dist.min(axis=2).sum(axis=1), codebook,
                        lambda v: np.argmin(dist[v], axis=1))
    return assignment.astype(np.int64), float(own.sum())


def lloyd(dist, codebook, max_iterations: int = 1000, tol: float = 0.0, resume: dict | None = None,
          callback=None) -> LloydResult:
    """Improve ``codebook`` (N_c, N_eps) on distortions ``dist`` (N_nu, N_eps, M).

    ``callback(state)`` is called after every iteration that lowered the total with a dict
    (codebook, history, best, kept_assignment, kept_codebook); passing that dict back as
    ``resume`` continues the run exactly where it was.
    """
    dist = np.ascontiguousarray(dist, dtype=np.float64)
    codebook = np.array(codebook, dtype=np.int64, copy=True)
    if dist.ndim != 3 or codebook.ndim != 2 or codebook.shape[1] != dist.shape[1]:
        raise ValueError(f"codebook {codebook.shape} does not fit distortions {dist.shape}")
    if codebook.min() < 0 or codebook.max() >= dist.shape[2]:
        raise ValueError(f"codebook holds an action outside 0..{dist.shape[2] - 1}")
    if max_iterations < 1:
        raise ValueError(f"max_iterations must be >= 1, got {max_iterations}")
    history, best, kept = [], np.inf, None
    if resume is not None:
        codebook = np.array(resume["codebook"], dtype=np.int64, copy=True)
        history = [tuple(map(float, h)) for h in np.asarray(resume["history"]).reshape(-1, 2)]
        best = float(resume["best"])
        kept = (np.asarray(resume["kept_assignment"], dtype=np.int64),
                np.asarray(resume["kept_codebook"], dtype=np.int64))
    while len(history) < max_iterations:
        assignment, composed = _compose(dist, codebook)
        T = _tables(dist, assignment, codebook.shape[0])
        codebook = np.argmin(T, axis=2).astype(np.int64)
        computed = float(T.min(axis=2).sum())
        history.append((composed, computed))
        if not computed < best - tol:
            break  # with ties the last pass may re-pick codewords: keep the last improvement
        best = computed
        kept = (assignment, codebook)
        if callback is not None:
            callback({"codebook": codebook, "history": np.array(history), "best": best,
                      "kept_assignment": assignment, "kept_codebook": codebook})
    assignment, codebook = kept
    return LloydResult(Clustering(assignment, codebook, best), np.array(history), len(history))
