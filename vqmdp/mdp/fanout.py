"""MDPs whose every (state, action) has K equally likely successors (Acrobot, Eq. 5.6).

The Acrobot's 30 million states have 3 actions and 4 successors each with P = 1/4: CSR rows
would need 90 M row pointers and 360 M probabilities that are all the same, so the successors
are kept as one int32 array (N, M, K) and the probability is implicit. A successor
``FAILURE`` (-1) leaves the state space: it is worth ``failure_value`` (the thesis's
S_failure, V = -1000 s) and never changes. Final states hold ``terminal_value``.

``value_iteration`` is Fig. 2.5 on this form: in-place sweeps in state order (Gauss-Seidel),
stop when the largest change of a sweep falls below theta, ties going to ``tie_order``'s
first action (the Acrobot breaks them towards tau = 0). It resumes from (V0, residuals0).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numba
import numpy as np

from .base import Result, initial_values, sweep_until

FAILURE = -1


@dataclass
class FanoutMDP:
    """succ (N, M, K) int32 successor states (FAILURE leaves the space), P = 1 / K each;
    reward (M,) per step of each action; terminal (N,) bool with terminal_value (N,)."""

    succ: np.ndarray
    reward: np.ndarray
    terminal: np.ndarray
    terminal_value: np.ndarray
    failure_value: float

    def __post_init__(self):
        self.succ = np.asarray(self.succ)
        if self.succ.dtype != np.int32 or self.succ.ndim != 3:
            raise ValueError(f"succ must be int32 (N, M, K), got {self.succ.dtype} {self.succ.shape}")
        N, M, _ = self.succ.shape
        self.reward = np.ascontiguousarray(np.broadcast_to(self.reward, (M,)), dtype=np.float64)
        self.terminal = np.ascontiguousarray(self.terminal, dtype=np.bool_)
        self.terminal_value = np.ascontiguousarray(np.broadcast_to(self.terminal_value, (N,)),
                                                   dtype=np.float64)
        self.failure_value = float(self.failure_value)
        if self.terminal.shape != (N,):
            raise ValueError(f"terminal must have shape ({N},), got {self.terminal.shape}")

    @property
    def n_states(self) -> int:
        return int(self.succ.shape[0])

    @property
    def n_actions(self) -> int:
        return int(self.succ.shape[1])

    @property
    def fanout(self) -> int:
        return int(self.succ.shape[2])


@numba.njit(cache=True, inline="always")
def _q(succ, s, a, V, failure_value):
    K = succ.shape[2]
    acc = 0.0
    for k in range(K):
        t = succ[s, a, k]
        acc += failure_value if t < 0 else V[t]
    return acc / K


@numba.njit(cache=True)
def _sweep(succ, reward, terminal, V, failure_value, order):
    delta = 0.0
    for s in range(succ.shape[0]):
        if terminal[s]:
            continue
        best = -np.inf
        for j in range(order.size):
            a = order[j]
            q = reward[a] + _q(succ, s, a, V, failure_value)
            if q > best:
                best = q
        d = abs(best - V[s])
        if d > delta:
            delta = d
        V[s] = best
    return delta


@numba.njit(parallel=True, cache=True)
def _greedy(succ, reward, terminal, V, failure_value, order, policy):
    for s in numba.prange(succ.shape[0]):
        if terminal[s]:
            policy[s] = order[0]
            continue
        best, best_a = -np.inf, order[0]
        for j in range(order.size):
            a = order[j]
            q = reward[a] + _q(succ, s, a, V, failure_value)
            if q > best:                  # strict: the earlier action of ``order`` wins ties
                best, best_a = q, a
        policy[s] = best_a


@numba.njit(parallel=True, cache=True)
def _q_all(succ, reward, terminal, terminal_value, V, failure_value, out):
    for s in numba.prange(succ.shape[0]):
        for a in range(succ.shape[1]):
            out[s, a] = terminal_value[s] if terminal[s] else reward[a] + _q(succ, s, a, V,
                                                                             failure_value)


def _order(mdp, tie_order):
    order = np.arange(mdp.n_actions) if tie_order is None else np.asarray(tie_order, np.int64)
    if sorted(order.tolist()) != list(range(mdp.n_actions)):
        raise ValueError(f"tie_order must list every action 0..{mdp.n_actions - 1} once")
    return order


def value_iteration(mdp: FanoutMDP, theta: float = 1e-5, max_sweeps: int = 100_000, V0=None,
                    residuals0=None, tie_order=None, callback=None) -> Result:
    """Fig. 2.5 until the largest change of a sweep is below ``theta``; resumable."""
    t0 = time.perf_counter()
    order = _order(mdp, tie_order)
    V = initial_values(mdp, V0, check_finite=False)
    residuals, converged = sweep_until(
        lambda: _sweep(mdp.succ, mdp.reward, mdp.terminal, V, mdp.failure_value, order),
        V, theta, max_sweeps, callback, residuals0)
    return Result(V, greedy(mdp, V, tie_order), len(residuals), residuals, converged,
                  time.perf_counter() - t0)


def greedy(mdp: FanoutMDP, V, tie_order=None) -> np.ndarray:
    """Eq. 2.12 on V; ties to the first action of ``tie_order`` (default: lowest index)."""
    policy = np.empty(mdp.n_states, dtype=np.int64)
    _greedy(mdp.succ, mdp.reward, mdp.terminal, np.ascontiguousarray(V, dtype=np.float64),
            mdp.failure_value, _order(mdp, tie_order), policy)
    return policy


def q_values(mdp: FanoutMDP, V) -> np.ndarray:
    """Q(s, a) of every state (N, M); final states carry their value."""
    out = np.empty((mdp.n_states, mdp.n_actions))
    _q_all(mdp.succ, mdp.reward, mdp.terminal, mdp.terminal_value,
           np.ascontiguousarray(V, dtype=np.float64), mdp.failure_value, out)
    return out


def to_sparse(mdp: FanoutMDP):
    """The same MDP as a ``SparseMDP`` with one extra absorbing failure state (index N), for
    checks against the general solvers on small instances."""
    from .sparse import SparseMDP

    N, M, K = mdp.succ.shape
    succ = np.where(mdp.succ < 0, N, mdp.succ).reshape(N * M, K)
    rows = [np.unique(r, return_counts=True) for r in succ]
    indptr = np.concatenate([[0], np.cumsum([len(r[0]) for r in rows])])
    idx = np.concatenate([r[0] for r in rows]).astype(np.int32)
    prob = np.concatenate([r[1] / K for r in rows])
    # the failure state: absorbing, worth failure_value
    indptr = np.concatenate([indptr, indptr[-1] + np.arange(1, M + 1)])
    idx = np.concatenate([idx, np.full(M, N, np.int32)])
    prob = np.concatenate([prob, np.ones(M)])
    reward = np.vstack([np.tile(mdp.reward, (N, 1)), np.zeros((1, M))])
    terminal = np.concatenate([mdp.terminal, [True]])
    value = np.concatenate([mdp.terminal_value, [mdp.failure_value]])
    return SparseMDP(N + 1, M, indptr.astype(np.int64), idx, prob, reward, terminal, value)
