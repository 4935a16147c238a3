"""Distortion tables d(s, a): the cost of putting action a at state s in place of pi(s).

- state-value distortion, Eq. 3.22: d(s, a) = V^pi(s) - sum_s' P^a_ss' [R^a_ss' + V^pi(s')].
  V^pi(s) is taken as the one-step look-ahead Q(s, pi(s)) of the same V, which equals it at
  the fixed point and makes d(s, pi(s)) exactly 0 rather than the residual of the solver.
- difference count, Eq. 7.1: 0 where a = pi(s), else 1.
- control input, Eq. 7.3: |x_pi(s) - x_a|, the distance between the actions' control vectors.

Final states cost nothing (any action may be written there). Tables are laid out per vector,
(N_nu, N_epsilon, M), so clustering reads contiguous memory.
"""
from __future__ import annotations

import numpy as np

from .. import dp

MEASURES = ("state_value", "difference_count", "control_input")


def _check(policy, n_actions, terminal):
    policy = np.asarray(policy, dtype=np.int64)
    bad = np.flatnonzero((policy < 0) | (policy >= n_actions))
    if bad.size:
        raise ValueError(f"policy[{bad[0]}] = {policy[bad[0]]} is not in 0..{n_actions - 1}")
    terminal = np.zeros(policy.size, bool) if terminal is None else np.asarray(terminal, bool)
    if terminal.shape != policy.shape:
        raise ValueError("terminal must have one entry per state")
    return policy, terminal


def state_value_distortion(mdp, V, policy, zero_where=None, states=None) -> np.ndarray:
    """Eq. 3.22 for every state (or the given ``states``) and action, shape (N, M);
    ``zero_where`` masks states to ignore."""
    states = np.arange(mdp.n_states) if states is None else np.asarray(states, np.int64).ravel()
    Q = dp.q_values(mdp, V, states)
    return state_value_distortion_from_q(Q, policy, mdp.terminal, zero_where, states)


def state_value_distortion_from_q(Q, policy, terminal, zero_where=None, states=None) -> np.ndarray:
    """Eq. 3.22 from action values Q (len(states), M) of the given states (default: all),
    for MDP forms whose own ``q_values`` computed Q (e.g. ``fanout``)."""
    Q = np.asarray(Q, dtype=np.float64)
    policy, terminal = _check(policy, Q.shape[1], terminal)
    states = np.arange(policy.size) if states is None else np.asarray(states, np.int64).ravel()
    d = Q[np.arange(states.size), policy[states]][:, None] - Q
    d[terminal[states]] = 0.0
    if zero_where is not None:
        d[np.asarray(zero_where, bool)[states]] = 0.0
    return d


def difference_count_distortion(policy, n_actions, terminal=None) -> np.ndarray:
    """Eq. 7.1, shape (N, M)."""
    policy, terminal = _check(policy, n_actions, terminal)
    d = (np.arange(n_actions)[None, :] != policy[:, None]).astype(np.float64)
    d[terminal] = 0.0
    return d


def control_input_distortion(policy, controls, terminal=None) -> np.ndarray:
    """Eq. 7.3 with ``controls`` (M, k) the control vector of each action, shape (N, M)."""
    controls = np.asarray(controls, dtype=np.float64).reshape(len(controls), -1)
    policy, terminal = _check(policy, controls.shape[0], terminal)
    gap = np.linalg.norm(controls[:, None, :] - controls[None, :, :], axis=-1)  # (M, M)
    d = gap[policy]
    d[terminal] = 0.0
    return d


def distortion_table(measure: str, mdp, V, policy, controls=None, zero_where=None,
                     states=None) -> np.ndarray:
    """d(s, a) by name (one of MEASURES), for every state or the given ``states``."""
    if measure == "state_value":
        return state_value_distortion(mdp, V, policy, zero_where, states)
    sel = slice(None) if states is None else np.asarray(states, np.int64).ravel()
    policy = np.asarray(policy)
    if measure == "difference_count":
        d = difference_count_distortion(policy[sel], mdp.n_actions, mdp.terminal[sel])
    elif measure == "control_input":
        if controls is None:
            raise ValueError("the control-input distortion needs each action's control vector")
        d = control_input_distortion(policy[sel], controls, mdp.terminal[sel])
    else:
        raise ValueError(f"distortion measure must be one of {MEASURES}, got {measure!r}")
    if zero_where is not None:
        d[np.asarray(zero_where, bool)[sel]] = 0.0
    return d


def blocked(d, blocking) -> np.ndarray:
    """(N, M) -> (N_nu, N_epsilon, M), C-contiguous float64."""
    return np.ascontiguousarray(blocking.vectors(np.asarray(d, dtype=np.float64)))
