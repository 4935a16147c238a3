"""The MDPs of bench_dp: the puddle world (separable and materialised), the synthetic CSR MDP
(successors over all states, or within a window around each state), the discounted problem
as an undiscounted one, and what each model holds in bytes."""
from __future__ import annotations

import time

import numpy as np

from vqmdp.mdp import SparseMDP
from vqmdp.tasks import puddle


def puddle_mdps(n):
    """The n x n puddle world as (SparseMDP, SeparableGridMDP): the separable model and
    every row of it materialised."""
    t0 = time.perf_counter()
    separable = puddle.build_model(n)
    sparse = separable.to_sparse()
    print(f"puddle {n}x{n}: built and materialised in {time.perf_counter() - t0:.1f} s",
          flush=True)
    return sparse, separable


def synthetic_mdp(n_states, n_actions, n_successors, terminal_fraction, seed,
                  window=None) -> SparseMDP:
    """A random CSR MDP: a ``terminal_fraction`` of absorbing states (value 0); every other
    (s, a) row has ``n_successors`` distinct successors, one drawn uniformly from each of
    ``n_successors`` equal strata of the state range (so sorted and distinct), with
    Dirichlet(1) probabilities; rewards -1 - U(0, 1). With ``window``, the strata cut the
    ``window`` states around s instead (clipped to the state range), as in a grid MDP whose
    moves reach nearby cells; everything else is drawn the same way."""
    rng = np.random.default_rng(seed)
    terminal = np.zeros(n_states, dtype=bool)
    terminal[rng.choice(n_states, int(round(terminal_fraction * n_states)), replace=False)] = True
    live = np.flatnonzero(~terminal)
    n_rows = live.size * n_actions
    span = n_states if window is None else window
    if not n_successors <= span <= n_states:
        raise ValueError(f"window must be in {n_successors}..{n_states}, got {window}")
    stratum = span // n_successors
    first = np.zeros(n_rows, dtype=np.int64)
    if window is not None:  # the window's first state, per row
        first = np.repeat(np.clip(live - span // 2, 0, n_states - span), n_actions)
    succ = first[:, None] + (np.arange(n_successors) * stratum)[None, :] + rng.integers(
        0, stratum, size=(n_rows, n_successors))
    prob = rng.exponential(size=(n_rows, n_successors))
    prob /= prob.sum(axis=1, keepdims=True)
    counts = np.zeros((n_states, n_actions), dtype=np.int64)
    counts[live] = n_successors
    indptr = np.concatenate([[0], np.cumsum(counts.ravel())])
    reward = -1.0 - rng.random((n_states, n_actions))
    return SparseMDP(n_states, n_actions, indptr, succ.ravel().astype(np.int32), prob.ravel(),
                     reward, terminal, 0.0)


def discounted_as_terminal(mdp: SparseMDP, beta: float) -> SparseMDP:
    """The beta-discounted problem as an undiscounted one: every live row sends 1 - beta of
    its mass to an extra absorbing state of value 0 (state N), the rest scaled by beta."""
    N, M = mdp.n_states, mdp.n_actions
    counts = np.diff(mdp.indptr)
    live_row = np.repeat(~mdp.terminal, M)
    new_counts = counts + live_row
    new_indptr = np.concatenate([[0], np.cumsum(new_counts)])
    row_of = np.repeat(np.arange(N * M), counts)
    at = np.arange(mdp.nnz) - mdp.indptr[row_of] + new_indptr[row_of]
    sink_at = new_indptr[1:][live_row] - 1  # last in its row: N is the largest index
    succ = np.empty(new_indptr[-1], dtype=np.int32)
    prob = np.empty(new_indptr[-1])
    succ[at], prob[at] = mdp.succ, beta * mdp.prob
    succ[sink_at], prob[sink_at] = N, 1.0 - beta
    indptr = np.concatenate([new_indptr, np.full(M, new_indptr[-1])])  # the sink's rows: empty
    reward = np.vstack([mdp.reward, np.zeros((1, M))])
    terminal = np.append(mdp.terminal, True)
    values = np.append(np.broadcast_to(mdp.terminal_value, (N,)), 0.0)
    return SparseMDP(N + 1, M, indptr, succ, prob, reward, terminal, values)


def cases(args):
    """The MDPs of one run as (label, build) pairs, build() -> (SparseMDP, the separable
    model or None): the puddle world at each of --sizes, then the synthetic MDP (unless
    --synthetic-states is 0), over all states and within --synthetic-window (unless 0)."""
    def synthetic(window=None):
        return synthetic_mdp(args.synthetic_states, args.synthetic_actions,
                             args.synthetic_successors, args.synthetic_terminal_fraction,
                             args.seed, window), None

    out = [(f"puddle_{n}x{n}", lambda n=n: puddle_mdps(n)) for n in args.sizes]
    if args.synthetic_states:
        out.append((f"synthetic_{args.synthetic_states}", synthetic))
        if args.synthetic_window:
            out.append((f"synthetic_{args.synthetic_states}_window{args.synthetic_window}",
                        lambda: synthetic(args.synthetic_window)))
    return out


def sparse_mdp_bytes(mdp: SparseMDP) -> int:
    """Bytes of the CSR arrays, rewards and final-state flags of a SparseMDP."""
    return (mdp.indptr.nbytes + mdp.succ.nbytes + mdp.prob.nbytes + mdp.reward.nbytes
            + mdp.terminal.nbytes)


def separable_mdp_bytes(mdp) -> int:
    """Bytes of the arrays a SeparableGridMDP sweeps: kernels, boundary rows, rewards, flags."""
    return sum(getattr(mdp, a).nbytes for a in (
        "kx_offsets", "kx_weights", "ky_offsets", "ky_weights", "boundary_indptr",
        "boundary_succ", "boundary_prob", "reward", "terminal"))
