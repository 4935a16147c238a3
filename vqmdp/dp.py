"""Dynamic programming on finite, undiscounted MDPs with absorbing final states: the front
door for the sparse and separable kinds of ``vqmdp.mdp``.

``value_iteration`` is Fig. 2.5 (in-place sweeps, stop when the largest change of a sweep
falls below ``theta``, then the greedy policy of Eq. 2.12); ``policy_evaluation`` is
Fig. 2.4, or an exact sparse linear solve. Both take a ``SparseMDP`` or a
``SeparableGridMDP``; each kind's sweep and Q live with it (``vqmdp.mdp.sparse``,
``vqmdp.mdp.separable``). The fan-out and factored kinds have their own solvers beside them.
"""
from __future__ import annotations

import time

import numpy as np

from .mdp import separable, sparse
from .mdp.base import Result, check_order, check_policy, initial_values, sweep_until
from .mdp.separable import SeparableGridMDP
from .mdp.sparse import SparseMDP, block_bounds

__all__ = ["Result", "block_bounds", "greedy", "policy_evaluation", "q_values",
           "value_iteration"]


def _sweep_loop(mdp, V, fixed, theta, max_sweeps, order, callback, residuals0=None,
                blocks=1):
    descending = check_order(order)
    if isinstance(mdp, SeparableGridMDP):
        if blocks != 1:
            raise ValueError("blocks applies to a SparseMDP only; the separable sweep is "
                             "serial")
        sweep = separable.sweeper(mdp, V, fixed, descending)
    elif isinstance(mdp, SparseMDP):
        sweep = sparse.sweeper(mdp, V, fixed, descending, blocks)
    else:
        raise TypeError(f"not an MDP: {type(mdp).__name__}")
    return sweep_until(sweep, V, theta, max_sweeps, callback, residuals0)


def value_iteration(mdp, theta: float = 1e-6, max_sweeps: int = 100_000, V0=None,
                    order: str = "ascending", callback=None, residuals0=None,
                    blocks: int = 1) -> Result:
    """Fig. 2.5: in-place sweeps of Eq. 2.11 until the largest change is below ``theta``.

    ``V0`` starts from given values; with ``residuals0``, the residuals of the sweeps that
    produced V0, a run resumes where it stopped and ends exactly as an uninterrupted run.
    ``callback(sweep, V, residuals)`` is called after every sweep (progress, checkpoints).
    The policy is Eq. 2.12 on the final V, ties going to the lowest action index.

    ``blocks > 1`` (SparseMDP only) sweeps by block Gauss-Seidel instead: the states are cut
    into that many contiguous blocks of about equal work, swept in parallel on numba's
    threads; inside a block in place (in ``order``), while the other blocks' values are read
    as they stood at the start of the sweep. Same fixed point, usually a few more sweeps
    than Fig. 2.5; the result depends on ``blocks``, not on the number of threads.
    """
    t0 = time.perf_counter()
    V = initial_values(mdp, V0)
    fixed = np.full(mdp.n_states, -1, dtype=np.int64)
    residuals, converged = _sweep_loop(mdp, V, fixed, theta, max_sweeps, order, callback,
                                       residuals0, blocks)
    policy = greedy(mdp, V)
    return Result(V, policy, len(residuals), residuals, converged, time.perf_counter() - t0)


def policy_evaluation(mdp, policy, theta: float = 1e-6, max_sweeps: int = 100_000, V0=None,
                      method: str = "iterative", order: str = "ascending",
                      traps: str = "raise", blocks: int = 1) -> Result:
    """V^pi of a fixed policy: Fig. 2.4 (``iterative``) or a sparse linear solve (``direct``).

    The direct solve needs the policy to reach a final state with probability 1 (a row that
    loses more than LEAK_AS_END of its mass, by a discount or runs that end beyond the grid,
    counts as reaching one with that chance); a state from
    which it may never does (it can reach a state that cannot reach the goal) has value -inf.
    ``traps='raise'`` makes such a state a ValueError, ``traps='inf'`` returns the -inf values
    (the solve then runs on the other states, whose successors are all finite).
    ``blocks``: as in ``value_iteration`` (iterative only).
    """
    t0 = time.perf_counter()
    policy = check_policy(mdp, policy)
    if traps not in ("raise", "inf"):
        raise ValueError(f"traps must be 'raise' or 'inf', got {traps!r}")
    if method == "direct":
        V = _direct_policy_values(mdp, policy, traps)
        return Result(V, policy, 0, np.zeros(0), True, time.perf_counter() - t0)
    if method != "iterative":
        raise ValueError(f"method must be 'iterative' or 'direct', got {method!r}")
    V = initial_values(mdp, V0)
    residuals, converged = _sweep_loop(mdp, V, policy, theta, max_sweeps, order, None,
                                       blocks=blocks)
    return Result(V, policy, len(residuals), residuals, converged, time.perf_counter() - t0)


# the missing mass of a row above which the row counts as ending the run (``policy_evaluation``)
LEAK_AS_END = 1e-6


def _reaching(graph, seeds):
    """States with a path to any of ``seeds`` in ``graph`` (graph[s, t] != 0: s -> t)."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import breadth_first_order

    N = graph.shape[0]
    seeds = np.flatnonzero(seeds)
    # reversed edges plus a source node N pointing at every seed
    rev = graph.T.tocsr()
    rows = np.concatenate([rev.nonzero()[0], np.full(seeds.size, N)])
    cols = np.concatenate([rev.nonzero()[1], seeds])
    aug = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(N + 1, N + 1))
    order = breadth_first_order(aug, N, directed=True, return_predecessors=False)
    out = np.zeros(N, dtype=bool)
    out[order[order < N]] = True
    return out


def _policy_rows(mdp, policy):
    """(the MDP as rows, the policy's transition matrix P (N, N), scipy CSR)."""
    import scipy.sparse as sp

    csr = mdp.to_sparse() if isinstance(mdp, SeparableGridMDP) else mdp
    N, M = csr.n_states, csr.n_actions
    rows_all = sp.csr_matrix((csr.prob, csr.succ, csr.indptr), shape=(N * M, N))
    P = rows_all[np.arange(N) * M + policy]
    P.eliminate_zeros()
    return csr, P


def never_ending(mdp, policy) -> np.ndarray:
    """(N,) bool: the states from which ``policy`` may never reach a final state (it can
    reach a state that cannot reach one), the -inf values of ``policy_evaluation``'s direct
    solve; found on the transition graph alone, so no sweep has to diverge to show it."""
    policy = check_policy(mdp, policy)
    csr, P = _policy_rows(mdp, policy)
    return ~_finite_states(csr, P)


def _finite_states(csr, P):
    import scipy.sparse as sp

    terminal = np.asarray(csr.terminal, bool)
    edges = (sp.diags((~terminal).astype(np.float64)) @ P).tocsr()   # final states end the run
    edges.eliminate_zeros()
    # a row that misses a share of its mass (a discount, runs that end on leaving the grid:
    # the Tasks of vqmdp.tasks.task) ends the run with that chance, so such a state reaches an
    # end as a final one does; a cut-off's rounding-level loss (the puddle world's eta) does not
    leaks = ~terminal & (np.asarray(P.sum(axis=1)).ravel() < 1.0 - LEAK_AS_END)
    stuck = ~_reaching(edges, terminal | leaks)    # can never reach a final state
    return ~_reaching(edges, stuck)        # cannot even reach such a state


# Above this many unknowns BiCGSTAB is tried first; its answer is kept when its residual is
# KRYLOV_RESIDUAL against b (max norms), where it differs from the LU solve's by about 1e-12
# of the values. Smaller systems, whose LU costs milliseconds, keep the LU's answer.
KRYLOV_MIN_STATES = 5_000
KRYLOV_RESIDUAL = 1e-13


def _linear_solve(A, b):
    """x with A x = b (A = I - P on the states that reach a final state): on a large system
    BiCGSTAB, 10-25 times less CPU than SuperLU's LU on a puddle map of 10^4 states (the fill-in
    grows with the noise kernel's width), if it reaches KRYLOV_RESIDUAL; else the LU solve."""
    import scipy.sparse.linalg as spla

    if A.shape[0] < KRYLOV_MIN_STATES:
        return spla.spsolve(A, b)
    scale = max(1.0, float(np.abs(b).max()))
    try:
        x, info = spla.bicgstab(A, b, rtol=KRYLOV_RESIDUAL / 10, atol=0.0, maxiter=10 * A.shape[0])
        if info == 0 and np.abs(A @ x - b).max() <= KRYLOV_RESIDUAL * scale:
            return x
    except FloatingPointError:          # a breakdown of the iteration, not of the system
        pass
    return spla.spsolve(A, b)


def _direct_policy_values(mdp, policy, traps="raise"):
    import scipy.sparse as sp

    csr, P = _policy_rows(mdp, policy)
    N = csr.n_states
    terminal = np.asarray(csr.terminal, bool)
    finite = _finite_states(csr, P)
    if not finite.all() and traps == "raise":
        s = int(np.flatnonzero(~finite)[0])
        raise ValueError(f"policy never reaches a final state from state {s} with probability 1")
    free = np.flatnonzero(finite & ~terminal)
    fixed = np.flatnonzero(terminal)
    A = sp.identity(free.size, format="csc") - P[free][:, free].tocsc()
    b = csr.reward[free, policy[free]] + P[free][:, fixed] @ csr.terminal_value[fixed]
    with np.errstate(all="raise"):
        try:
            x = _linear_solve(A, b) if free.size else np.zeros(0)
        except (FloatingPointError, RuntimeError) as err:
            raise ValueError("policy does not reach a final state from every state") from err
    if not np.all(np.isfinite(x)):
        raise ValueError("policy does not reach a final state from every state")
    V = np.full(N, -np.inf)
    V[terminal] = csr.terminal_value[terminal]
    V[free] = x
    return V


def q_values(mdp, V, states=None) -> np.ndarray:
    """Q(s, a) = R(s, a) + sum_s' P V(s'), shape (N, M), or (len(states), M) for the given
    states; final states carry their value."""
    V = np.ascontiguousarray(V, dtype=np.float64)
    if V.shape != (mdp.n_states,):
        raise ValueError(f"V must have shape ({mdp.n_states},), got {V.shape}")
    if not np.all(np.isfinite(V)):
        raise ValueError(f"V is not finite at state {int(np.flatnonzero(~np.isfinite(V))[0])}")
    states = (np.arange(mdp.n_states) if states is None
              else np.ascontiguousarray(states, dtype=np.int64).ravel())
    if states.size and (states.min() < 0 or states.max() >= mdp.n_states):
        bad = int(states[(states < 0) | (states >= mdp.n_states)][0])
        raise ValueError(f"state {bad} is not in 0..{mdp.n_states - 1}")
    if isinstance(mdp, SparseMDP):
        return sparse.q_values(mdp, V, states)
    if not isinstance(mdp, SeparableGridMDP):
        raise TypeError(f"not an MDP: {type(mdp).__name__}")
    return separable.q_values(mdp, V, states)


def greedy(mdp, V) -> np.ndarray:
    """Eq. 2.12: argmax_a Q(s, a), the lowest action index on ties; 0 at final states."""
    policy = np.argmax(q_values(mdp, V), axis=1).astype(np.int64)
    policy[mdp.terminal] = 0
    return policy

