"""What every MDP kind shares: the result of a solve, the checks of rewards, final states,
starting values and policies, and the sweep loop of Fig. 2.5.

The kinds live beside this module, each with its own sweep, greedy policy and Q:
``sparse`` (CSR rows per (s, a)), ``separable`` (1-D noise kernels on a 2-D grid),
``fanout`` (K equally likely successors, the Acrobot) and ``factored`` (successors formed on
the fly from factor tables, RoboCup). ``vqmdp.dp`` is the front door for the first two.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ORDERS = ("ascending", "descending")


@dataclass
class Result:
    """Outcome of value iteration or iterative policy evaluation."""

    V: np.ndarray
    policy: np.ndarray
    sweeps: int
    residuals: np.ndarray
    converged: bool
    seconds: float


def check_rewards_and_finals(mdp, N, M):
    """Shared by the sparse and separable kinds: reward (N, M), terminal mask, terminal values, dropped mass."""
    mdp.reward = np.ascontiguousarray(mdp.reward, dtype=np.float64)
    if mdp.reward.shape != (N, M):
        raise ValueError(f"reward must have shape ({N}, {M}), got {mdp.reward.shape}")
    if not np.all(np.isfinite(mdp.reward)):
        s, a = map(int, np.argwhere(~np.isfinite(mdp.reward))[0])
        raise ValueError(f"reward[{s}, {a}] = {mdp.reward[s, a]} is not finite")
    mdp.terminal = np.ascontiguousarray(mdp.terminal, dtype=np.bool_)
    if mdp.terminal.shape != (N,):
        raise ValueError(f"terminal must have shape ({N},), got {mdp.terminal.shape}")
    mdp.terminal_value = np.ascontiguousarray(
        np.broadcast_to(np.asarray(mdp.terminal_value, dtype=np.float64), (N,)))
    if not np.all(np.isfinite(mdp.terminal_value[mdp.terminal])):
        raise ValueError("terminal_value must be finite at final states")
    if mdp.dropped is not None:
        mdp.dropped = np.ascontiguousarray(mdp.dropped, dtype=np.float64).reshape(N, M)



def initial_values(mdp, V0=None, check_finite: bool = True) -> np.ndarray:
    """V before the first sweep: zero or a copy of ``V0``; final states hold their value."""
    if V0 is None:
        V = np.zeros(mdp.n_states)
    else:
        V = np.array(V0, dtype=np.float64, copy=True)
        if V.shape != (mdp.n_states,):
            raise ValueError(f"V0 must have shape ({mdp.n_states},), got {V.shape}")
        if check_finite and not np.all(np.isfinite(V)):
            raise ValueError(f"V0 is not finite at state {int(np.flatnonzero(~np.isfinite(V))[0])}")
    V[mdp.terminal] = mdp.terminal_value[mdp.terminal]
    return V


def check_policy(mdp, policy) -> np.ndarray:
    """The policy as int64 action indices, 0 at final states; a ValueError names a bad entry."""
    policy = np.ascontiguousarray(policy, dtype=np.int64)
    if policy.shape != (mdp.n_states,):
        raise ValueError(f"policy must have shape ({mdp.n_states},), got {policy.shape}")
    bad = np.flatnonzero(((policy < 0) | (policy >= mdp.n_actions)) & ~mdp.terminal)
    if bad.size:
        s = int(bad[0])
        raise ValueError(f"policy[{s}] = {policy[s]} is not an action index 0..{mdp.n_actions - 1}")
    return np.where(mdp.terminal, 0, policy)


def check_order(order: str) -> bool:
    """True for a descending sweep; a ValueError for an unknown order."""
    if order not in ORDERS:
        raise ValueError(f"order must be one of {ORDERS}, got {order!r}")
    return order == "descending"


def sweep_until(sweep, V, theta: float, max_sweeps: int, callback=None, residuals0=None):
    """Fig. 2.5's loop: ``sweep()`` (in place on V, returns the largest change) until a change
    falls below ``theta`` or ``max_sweeps`` sweeps are done, counting those of ``residuals0``
    (a resumed run). ``callback(sweep, V, residuals)`` after each sweep. (residuals, converged).
    """
    if not theta > 0:
        raise ValueError(f"theta must be positive, got {theta}")
    residuals = [] if residuals0 is None else [float(r) for r in residuals0]
    converged = bool(residuals) and residuals[-1] < theta   # resumed after the last sweep
    while not converged and len(residuals) < max_sweeps:
        delta = sweep()
        if not np.isfinite(delta):
            raise FloatingPointError(f"value iteration diverged at sweep {len(residuals) + 1}")
        residuals.append(float(delta))
        converged = delta < theta
        if callback is not None:
            callback(len(residuals), V, residuals)
    return np.asarray(residuals), converged
