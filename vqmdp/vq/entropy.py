"""Choosing a blocking (Sec. 4.2): the compression-ratio limit and the entropy of a blocking.

- Eq. 4.1: L_VQ / L = ceil(log2 N_c) / (N_eps ceil(log2 M)) + N_eps N_c / N.
- Eq. 4.2: H of a set of actions, -sum_a P(a) log2 P(a).
- Eq. 4.3: H-bar, the mean over elements i_eps of H(E_i_eps), E_i_eps the actions of the
  states that element i_eps of the vectors stands for.
- Eq. 4.4: script-H = H-bar / log2 N_nu, comparable across N_eps.

Final states count with whatever action the map stores there (the greedy map stores 0);
the thesis says any bits may be put there and does not say how they enter Table 4.1.
"""
from __future__ import annotations

import numpy as np

from ..samap import bits_per_action


def compression_ratio_limit(n_states: int, n_elements: int, n_codewords: int,
                            n_actions: int) -> float:
    """Eq. 4.1: the size of a VQ map over that of the map it compresses."""
    b = bits_per_action(n_actions)
    return bits_per_action(n_codewords) / (n_elements * b) + n_elements * n_codewords / n_states


def action_entropy(actions, n_actions: int) -> float:
    """Eq. 4.2 in bits; 0 log 0 = 0."""
    counts = np.bincount(np.asarray(actions, dtype=np.int64).ravel(), minlength=n_actions)
    p = counts[counts > 0] / counts.sum()
    return float(-(p * np.log2(p)).sum()) + 0.0


def element_entropies(policy, blocking, n_actions: int) -> np.ndarray:
    """H(E_i_eps) for every element of the blocking, shape (N_eps,)."""
    vectors = blocking.vectors(np.asarray(policy, dtype=np.int64))  # (N_nu, N_eps)
    counts = np.zeros((blocking.n_elements, n_actions))
    for a in range(n_actions):
        counts[:, a] = (vectors == a).sum(axis=0)
    p = counts / blocking.n_vectors
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(p > 0, -p * np.log2(p), 0.0)
    return terms.sum(axis=1)


def mean_entropy(policy, blocking, n_actions: int) -> float:
    """Eq. 4.3."""
    return float(element_entropies(policy, blocking, n_actions).mean())


def normalised_entropy(policy, blocking, n_actions: int) -> float:
    """Eq. 4.4; undefined (nan) for a single vector, where log2 N_nu = 0."""
    if blocking.n_vectors < 2:
        return float("nan")
    return mean_entropy(policy, blocking, n_actions) / np.log2(blocking.n_vectors)
