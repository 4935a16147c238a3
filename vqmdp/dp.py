"""Dynamic programming on finite, undiscounted MDPs with absorbing final states.

``value_iteration`` is Fig. 2.5 (in-place sweeps, stop when the largest change of a sweep
falls below ``theta``, then the greedy policy of Eq. 2.12); ``policy_evaluation`` is
Fig. 2.4, or an exact sparse linear solve. Both take a ``SparseMDP`` or a
``SeparableGridMDP``.

For ``SparseMDP`` a sweep reads the rows from ``SparseMDP.sweep_rows()``, a compact lossless
copy of the CSR (16-bit successor offsets and 16-bit codes into the table of distinct
probabilities where they fit, per-state pointers and 16-bit row lengths, unsigned indices); each
row is still summed in entry order, so V is bit for bit that of the plain CSR loop, with fewer
bytes and instructions per entry (benchmarks/bench_dp.py).
``blocks > 1`` swaps Fig. 2.5 for block Gauss-Seidel on numba's threads (see
``value_iteration``). Under GNU OpenMP (numba's default layer where it is installed) idle
threads spin, which costs many ms per sweep on a machine that is busy with other work; set
OMP_WAIT_POLICY=passive there (or NUMBA_THREADING_LAYER=workqueue, slower to start a
parallel region: about 160 us against 75 us, measured on the 2-core machine).

For ``SeparableGridMDP`` a sweep is Gauss-Seidel over grid rows and Jacobi within a row:
every cell of a row is backed up from the values as they stand when the row starts, then the
row is written. It reaches the same fixed point as the cell-by-cell sweep of Fig. 2.5 and
lets each row reuse the x-convolution of the rows around it. Sweeps run serially: per row the
work is too small for threads to pay (and oversubscribed threads stall at every row).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numba
import numpy as np
from numba import types
from numba.extending import overload

from .mdp import SeparableGridMDP, SparseMDP

_ORDERS = ("ascending", "descending")


@dataclass
class Result:
    """Outcome of value iteration or iterative policy evaluation."""

    V: np.ndarray
    policy: np.ndarray
    sweeps: int
    residuals: np.ndarray
    converged: bool
    seconds: float


# ----------------------------------------------------------------------------- kernels
def _prob(prob, table, j):
    """Probability of entry j of a SweepRows layout (float64 values, or codes into table)."""


@overload(_prob, inline="always")
def _prob_impl(prob, table, j):
    if isinstance(prob.dtype, types.Float):
        return lambda prob, table, j: prob[j]
    return lambda prob, table, j: table[prob[j]]


@numba.njit(cache=True)
def _row(succ, prob, table, base, b, e, V, q):
    """q + sum_j p_j V(t_j) over entries b..e-1, in entry order; t_j = base + succ[j]."""
    for j in range(b, e):
        q += _prob(prob, table, j) * V[base + succ[j]]
    return q


@numba.njit(cache=True)
def _sweep_states(lo, hi, state_ptr, count, succ, relative, prob, table, reward, terminal, V,
                  fixed, descending):
    """Back up states lo..hi-1 in place (Eq. 2.11), ascending or descending; the largest change.

    Each row adds its products in entry order, starting from the reward, and the best is taken
    in action order: bit for bit the plain loop over the CSR rows. (Summing a state's rows side
    by side as independent add chains was tried and measured slower on every benchmark MDP.)
    """
    M = reward.shape[1]
    delta = 0.0
    for k in range(hi - lo):
        s = hi - 1 - k if descending else lo + k
        if terminal[s]:
            continue
        # successor of entry j: base + succ[j], in uint64 arithmetic (modulo 2^64)
        base = np.uint64(s) - np.uint64(1 << 15) if relative else np.uint64(0)
        b = state_ptr[s]
        if fixed[s] >= 0:
            a = fixed[s]
            for c in range(a):
                b += count[s, c]
            best = _row(succ, prob, table, base, b, b + count[s, a], V, reward[s, a])
        else:
            best = -np.inf
            for a in range(M):
                e = b + count[s, a]
                q = _row(succ, prob, table, base, b, e, V, reward[s, a])
                b = e
                if q > best:
                    best = q
        d = abs(best - V[s])
        if d > delta:
            delta = d
        V[s] = best
    return delta


@numba.njit(cache=True)
def _sparse_sweep(state_ptr, count, succ, relative, prob, table, reward, terminal, V, fixed,
                  descending):
    """One sweep of Fig. 2.5 over every state, in place (Gauss-Seidel)."""
    return _sweep_states(0, reward.shape[0], state_ptr, count, succ, relative, prob, table,
                         reward, terminal, V, fixed, descending)


@numba.njit(cache=True, parallel=True)
def _block_sweep(bounds, state_ptr, count, succ, relative, prob, table, reward, terminal, V, W,
                 fixed, descending):
    """One block Gauss-Seidel sweep: block b (states bounds[b]..bounds[b+1]-1) is swept in
    place in its own copy W[b] of V, so it reads the other blocks as they stood when the sweep
    began; then every block's new values go to V and to every copy. The blocks run in
    parallel, and nothing a block reads depends on when the others run: the result is the
    same for any number of threads (1 included)."""
    B = bounds.size - 1
    deltas = np.zeros(B)
    # the order as a literal, so that each parallel loop gets its own compiled sweep: with the
    # flag passed through, the block sweep of the synthetic MDP in benchmarks/bench_dp.py took
    # 18.4 ms against 14.7 ms (medians of 6 alternating runs; the serial sweep is not helped)
    if descending:
        for b in numba.prange(B):
            deltas[b] = _sweep_states(bounds[b], bounds[b + 1], state_ptr, count, succ,
                                      relative, prob, table, reward, terminal, W[b], fixed, True)
    else:
        for b in numba.prange(B):
            deltas[b] = _sweep_states(bounds[b], bounds[b + 1], state_ptr, count, succ,
                                      relative, prob, table, reward, terminal, W[b], fixed, False)
    # block b's new values go to V and to the other copies: every thread writes only its own
    # block's range, which no other thread reads now (two parallel regions, not three)
    for b in numba.prange(B):
        for s in range(bounds[b], bounds[b + 1]):
            V[s] = W[b, s]
            for c in range(B):
                W[c, s] = W[b, s]
    return deltas.max()


def block_bounds(mdp: SparseMDP, blocks: int) -> np.ndarray:
    """State boundaries of ``blocks`` contiguous blocks with about equal numbers of entries
    (each block at least one state); depends on the MDP only."""
    N = mdp.n_states
    if not (isinstance(blocks, (int, np.integer)) and 1 <= blocks <= N):
        raise ValueError(f"blocks must be an integer in 1..{N}, got {blocks!r}")
    state_ptr = mdp.indptr[::mdp.n_actions]
    # work of a state: its entries, plus one for the state itself
    work = state_ptr + np.arange(N + 1)
    cuts = np.searchsorted(work, work[-1] * np.arange(1, blocks) / blocks)
    bounds = np.concatenate([[0], cuts, [N]]).astype(np.int64)
    # at least one state per block, still increasing
    for b in range(1, blocks):
        bounds[b] = max(bounds[b], bounds[b - 1] + 1)
    for b in range(blocks - 1, 0, -1):
        bounds[b] = min(bounds[b], bounds[b + 1] - 1)
    return bounds


@numba.njit(cache=True)
def _sparse_q(indptr, succ, prob, reward, terminal, terminal_value, V, states):
    M = reward.shape[1]
    Q = np.empty((states.size, M))
    for k in range(states.size):
        s = states[k]
        for a in range(M):
            if terminal[s]:
                Q[k, a] = terminal_value[s]
                continue
            r = s * M + a
            q = reward[s, a]
            for j in range(indptr[r], indptr[r + 1]):
                q += prob[j] * V[succ[j]]
            Q[k, a] = q
    return Q


@numba.njit(cache=True)
def _x_convolve_row(H, V2, row, kxo, kxw):
    """H[a, row, ix] = sum_j kxw[a, j] * V2[row, ix + kxo[a] + j], in-grid terms only."""
    M, nx = kxo.size, V2.shape[1]
    for ix in range(nx):
        for a in range(M):
            acc = 0.0
            for j in range(kxw.shape[1]):
                tx = ix + kxo[a] + j
                if 0 <= tx < nx:
                    acc += kxw[a, j] * V2[row, tx]
            H[a, row, ix] = acc


@numba.njit(cache=True)
def _separable_row_backup(H, V, iy, kyo, kyw, bptr, bsucc, bprob, reward, terminal, fixed,
                          out_value, out_q):
    """Back up every cell of grid row iy; writes the new values (or Q when out_q is given)."""
    M, ny, nx = H.shape
    for ix in range(nx):
        s = iy * nx + ix
        if terminal[s]:
            out_value[ix] = V[s]
            for a in range(out_q.shape[1]):
                out_q[ix, a] = V[s]
            continue
        best = -np.inf
        a0, a1 = (0, M) if fixed[s] < 0 else (fixed[s], fixed[s] + 1)
        for a in range(a0, a1):
            q = reward[s, a]
            for j in range(kyw.shape[1]):
                ty = iy + kyo[a] + j
                if 0 <= ty < ny:
                    q += kyw[a, j] * H[a, ty, ix]
            r = s * M + a
            for k in range(bptr[r], bptr[r + 1]):
                q += bprob[k] * V[bsucc[k]]
            if out_q.shape[1] == M:
                out_q[ix, a] = q
            if q > best:
                best = q
        out_value[ix] = best


@numba.njit(cache=True)
def _separable_H_kernel(V2, kxo, kxw):
    H = np.empty((kxo.size, V2.shape[0], V2.shape[1]))
    for row in range(V2.shape[0]):
        _x_convolve_row(H, V2, row, kxo, kxw)
    return H


@numba.njit(cache=True)
def _separable_sweep_kernel(H, V, kxo, kxw, kyo, kyw, bptr, bsucc, bprob, reward, terminal,
                            fixed, descending, row_buf, no_q):
    ny, nx = H.shape[1], H.shape[2]
    V2 = V.reshape(ny, nx)
    delta = 0.0
    for k in range(ny):
        iy = ny - 1 - k if descending else k
        _separable_row_backup(H, V, iy, kyo, kyw, bptr, bsucc, bprob, reward, terminal, fixed,
                              row_buf, no_q)
        for ix in range(nx):
            d = abs(row_buf[ix] - V2[iy, ix])
            if d > delta:
                delta = d
            V2[iy, ix] = row_buf[ix]
        _x_convolve_row(H, V2, iy, kxo, kxw)
    return delta


def _separable_H(mdp: SeparableGridMDP, V: np.ndarray) -> np.ndarray:
    return _separable_H_kernel(V.reshape(mdp.shape), mdp.kx_offsets, mdp.kx_weights)


def _separable_sweep(mdp: SeparableGridMDP, V, H, fixed, descending, row_buf, no_q):
    return _separable_sweep_kernel(H, V, mdp.kx_offsets, mdp.kx_weights, mdp.ky_offsets,
                                   mdp.ky_weights, mdp.boundary_indptr, mdp.boundary_succ,
                                   mdp.boundary_prob, mdp.reward, mdp.terminal, fixed,
                                   descending, row_buf, no_q)


# ----------------------------------------------------------------------------- public API
def _initial_values(mdp, V0):
    if V0 is None:
        V = np.zeros(mdp.n_states)
    else:
        V = np.array(V0, dtype=np.float64, copy=True)
        if V.shape != (mdp.n_states,):
            raise ValueError(f"V0 must have shape ({mdp.n_states},), got {V.shape}")
        if not np.all(np.isfinite(V)):
            raise ValueError(f"V0 is not finite at state {int(np.flatnonzero(~np.isfinite(V))[0])}")
    V[mdp.terminal] = mdp.terminal_value[mdp.terminal]
    return V


def _check_policy(mdp, policy):
    policy = np.ascontiguousarray(policy, dtype=np.int64)
    if policy.shape != (mdp.n_states,):
        raise ValueError(f"policy must have shape ({mdp.n_states},), got {policy.shape}")
    bad = np.flatnonzero(((policy < 0) | (policy >= mdp.n_actions)) & ~mdp.terminal)
    if bad.size:
        s = int(bad[0])
        raise ValueError(f"policy[{s}] = {policy[s]} is not an action index 0..{mdp.n_actions - 1}")
    return np.where(mdp.terminal, 0, policy)


def _sweep_loop(mdp, V, fixed, theta, max_sweeps, order, callback, residuals0=None,
                blocks=1):
    if order not in _ORDERS:
        raise ValueError(f"order must be one of {_ORDERS}, got {order!r}")
    if not theta > 0:
        raise ValueError(f"theta must be positive, got {theta}")
    descending = order == "descending"
    residuals = [float(r) for r in residuals0] if residuals0 is not None else []
    if residuals and residuals[-1] < theta:  # resumed after the last sweep
        return np.asarray(residuals), True
    if isinstance(mdp, SeparableGridMDP):
        if blocks != 1:
            raise ValueError("blocks applies to a SparseMDP only; the separable sweep is "
                             "serial")
        H = _separable_H(mdp, V)
        row_buf = np.empty(mdp.shape[1])
        no_q = np.empty((0, 0))
        sweep = lambda: _separable_sweep(mdp, V, H, fixed, descending, row_buf, no_q)  # noqa: E731
    elif isinstance(mdp, SparseMDP):
        rows = mdp.sweep_rows()
        args = (rows.state_ptr, rows.count, rows.succ, rows.relative, rows.prob, rows.table,
                mdp.reward, mdp.terminal)
        if blocks == 1:
            sweep = lambda: _sparse_sweep(*args, V, fixed, descending)  # noqa: E731
        else:
            bounds = block_bounds(mdp, blocks)
            W = np.empty((blocks, V.size))
            W[:] = V
            sweep = lambda: _block_sweep(bounds, *args, V, W, fixed, descending)  # noqa: E731
    else:
        raise TypeError(f"not an MDP: {type(mdp).__name__}")
    converged = False
    while len(residuals) < max_sweeps:
        delta = sweep()
        residuals.append(delta)
        if not np.isfinite(delta):
            raise FloatingPointError(f"value iteration diverged at sweep {len(residuals)}")
        if callback is not None:
            callback(len(residuals), V, residuals)
        if delta < theta:
            converged = True
            break
    return np.asarray(residuals), converged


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
    V = _initial_values(mdp, V0)
    fixed = np.full(mdp.n_states, -1, dtype=np.int64)
    residuals, converged = _sweep_loop(mdp, V, fixed, theta, max_sweeps, order, callback,
                                       residuals0, blocks)
    policy = greedy(mdp, V)
    return Result(V, policy, len(residuals), residuals, converged, time.perf_counter() - t0)


def policy_evaluation(mdp, policy, theta: float = 1e-6, max_sweeps: int = 100_000, V0=None,
                      method: str = "iterative", order: str = "ascending",
                      traps: str = "raise", blocks: int = 1) -> Result:
    """V^pi of a fixed policy: Fig. 2.4 (``iterative``) or a sparse linear solve (``direct``).

    The direct solve needs the policy to reach a final state with probability 1; a state from
    which it may never does (it can reach a state that cannot reach the goal) has value -inf.
    ``traps='raise'`` makes such a state a ValueError, ``traps='inf'`` returns the -inf values
    (the solve then runs on the other states, whose successors are all finite).
    ``blocks``: as in ``value_iteration`` (iterative only).
    """
    t0 = time.perf_counter()
    policy = _check_policy(mdp, policy)
    if traps not in ("raise", "inf"):
        raise ValueError(f"traps must be 'raise' or 'inf', got {traps!r}")
    if method == "direct":
        V = _direct_policy_values(mdp, policy, traps)
        return Result(V, policy, 0, np.zeros(0), True, time.perf_counter() - t0)
    if method != "iterative":
        raise ValueError(f"method must be 'iterative' or 'direct', got {method!r}")
    V = _initial_values(mdp, V0)
    residuals, converged = _sweep_loop(mdp, V, policy, theta, max_sweeps, order, None,
                                       blocks=blocks)
    return Result(V, policy, len(residuals), residuals, converged, time.perf_counter() - t0)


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


def _direct_policy_values(mdp, policy, traps="raise"):
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    sparse = mdp.to_sparse() if isinstance(mdp, SeparableGridMDP) else mdp
    N, M = sparse.n_states, sparse.n_actions
    rows_all = sp.csr_matrix((sparse.prob, sparse.succ, sparse.indptr), shape=(N * M, N))
    P = rows_all[np.arange(N) * M + policy]
    P.eliminate_zeros()
    terminal = np.asarray(sparse.terminal, bool)
    edges = (sp.diags((~terminal).astype(np.float64)) @ P).tocsr()   # final states end the run
    edges.eliminate_zeros()
    stuck = ~_reaching(edges, terminal)    # can never reach a final state
    finite = ~_reaching(edges, stuck)      # cannot even reach such a state
    if not finite.all() and traps == "raise":
        s = int(np.flatnonzero(~finite)[0])
        raise ValueError(f"policy never reaches a final state from state {s} with probability 1")
    free = np.flatnonzero(finite & ~terminal)
    fixed = np.flatnonzero(terminal)
    A = sp.identity(free.size, format="csc") - P[free][:, free].tocsc()
    b = sparse.reward[free, policy[free]] + P[free][:, fixed] @ sparse.terminal_value[fixed]
    with np.errstate(all="raise"):
        try:
            x = spla.spsolve(A, b) if free.size else np.zeros(0)
        except (FloatingPointError, RuntimeError) as err:
            raise ValueError("policy does not reach a final state from every state") from err
    if not np.all(np.isfinite(x)):
        raise ValueError("policy does not reach a final state from every state")
    V = np.full(N, -np.inf)
    V[terminal] = sparse.terminal_value[terminal]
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
        return _sparse_q(mdp.indptr, mdp.succ, mdp.prob, mdp.reward, mdp.terminal,
                         mdp.terminal_value, V, states)
    if not isinstance(mdp, SeparableGridMDP):
        raise TypeError(f"not an MDP: {type(mdp).__name__}")
    ny, nx = mdp.shape
    H = _separable_H(mdp, V)
    rows = np.unique(states // nx)
    Q_rows = np.empty((rows.size, nx, mdp.n_actions))
    fixed = np.full(mdp.n_states, -1, dtype=np.int64)
    row_buf = np.empty(nx)
    for k, iy in enumerate(rows):
        _separable_row_backup(H, V, int(iy), mdp.ky_offsets, mdp.ky_weights, mdp.boundary_indptr,
                              mdp.boundary_succ, mdp.boundary_prob, mdp.reward, mdp.terminal,
                              fixed, row_buf, Q_rows[k])
    Q = Q_rows[np.searchsorted(rows, states // nx), states % nx]
    final = mdp.terminal[states]
    Q[final] = mdp.terminal_value[states[final], None]
    return Q


def greedy(mdp, V) -> np.ndarray:
    """Eq. 2.12: argmax_a Q(s, a), the lowest action index on ties; 0 at final states."""
    policy = np.argmax(q_values(mdp, V), axis=1).astype(np.int64)
    policy[mdp.terminal] = 0
    return policy
