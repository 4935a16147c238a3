"""Our value iteration as bench_dp times it: ``vqmdp.dp.value_iteration`` (any MDP it takes,
serial or block Gauss-Seidel) and the plain CSR kernel it ran before the compact layout,
each giving a Run, the record every method's solve gives (peers too)."""
from __future__ import annotations

import time
from dataclasses import dataclass

import numba
import numpy as np

from common import timed_sweeps

from vqmdp import dp
from vqmdp.mdp import SparseMDP


@dataclass
class Run:
    """One solve: final V, sweeps to the tolerance (or those run), per-sweep times."""

    V: np.ndarray
    sweeps: int
    sweep_seconds: list
    seconds: float
    setup_seconds: float = 0.0
    work_sweeps: int | None = None  # sweeps of work done when it differs from ``sweeps``


def run_ours(mdp, theta, max_sweeps, blocks=1):
    """``dp.value_iteration`` on ``mdp`` (a SparseMDP or SeparableGridMDP), its sweeps timed
    between the callbacks it makes after each."""
    stamps = []
    t0 = time.perf_counter()
    res = dp.value_iteration(mdp, theta=theta, max_sweeps=max_sweeps, blocks=blocks,
                             callback=lambda k, V, r: stamps.append(time.perf_counter()))
    seconds = time.perf_counter() - t0
    # sweep k runs between callbacks k-1 and k; the first also sets up, so it is left out
    return Run(res.V, res.sweeps, list(np.diff(stamps)), seconds)


@numba.njit(cache=True)
def _previous_csr_sweep(indptr, succ, prob, reward, terminal, V):
    """The sweep vqmdp.dp ran before the compact layout: one (s, a) row after the other over
    the plain CSR (int64 row pointers, int32 successors, float64 probabilities, unsigned
    views). The new serial sweep gives bit for bit the same V."""
    N, M = reward.shape
    delta = 0.0
    for s in range(N):
        if terminal[s]:
            continue
        best = -np.inf
        for a in range(M):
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



def run_previous_csr(mdp: SparseMDP, theta, max_sweeps):
    """value_iteration's loop around the previous kernel (same start, test and policy)."""
    indptr, succ = mdp.indptr.view(np.uint64), mdp.succ.view(np.uint32)
    t0 = time.perf_counter()
    V = np.where(mdp.terminal, mdp.terminal_value, 0.0)
    times = timed_sweeps(
        lambda: _previous_csr_sweep(indptr, succ, mdp.prob, mdp.reward, mdp.terminal, V),
        theta, max_sweeps)
    dp.greedy(mdp, V)
    return Run(V, len(times), times[1:], time.perf_counter() - t0)
