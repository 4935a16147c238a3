"""MDPs as CSR rows, one per (s, a) (row r = s * M + a), and their sweeps.

A sweep reads the rows from ``SparseMDP.sweep_rows()``, a compact lossless copy of the CSR
(16-bit successor offsets and 16-bit codes into the table of distinct probabilities where they
fit, per-state pointers and 16-bit row lengths, unsigned indices); each row is still summed in
entry order, so V is bit for bit that of the plain CSR loop, with fewer bytes and instructions
per entry (benchmarks/bench_dp.py). ``blocks > 1`` swaps Fig. 2.5 for block Gauss-Seidel on
numba's threads (``vqmdp.dp.value_iteration``). Under GNU OpenMP (numba's default layer where
it is installed) idle threads spin, which costs many ms per sweep on a machine that is busy
with other work; set OMP_WAIT_POLICY=passive there (or NUMBA_THREADING_LAYER=workqueue, slower
to start a parallel region: about 160 us against 75 us, measured on the 2-core machine).

Undiscounted, with absorbing final states whose values are fixed (Eq. 2.9).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numba
import numpy as np
from numba import types
from numba.extending import overload

from .base import check_rewards_and_finals


@dataclass
class SparseMDP:
    """N states, M actions; successors of (s, a) are succ[indptr[r]:indptr[r+1]], r = s*M + a.

    ``reward[s, a]`` is the expected reward of a step (Eq. 2.18 averages it over the cell);
    ``dropped[s, a]`` is the probability mass that the cut-off removed before renormalising.
    Rows of final states may be empty: they are never backed up.

    The arrays are taken as fixed once the MDP is built: ``sweep_rows()`` caches a compact
    copy of the rows (``SweepRows``) for value iteration on first use.
    """

    n_states: int
    n_actions: int
    indptr: np.ndarray
    succ: np.ndarray
    prob: np.ndarray
    reward: np.ndarray
    terminal: np.ndarray
    terminal_value: np.ndarray = 0.0
    dropped: np.ndarray | None = None
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        N, M = int(self.n_states), int(self.n_actions)
        if N < 1 or M < 1:
            raise ValueError("n_states and n_actions must be positive")
        self.n_states, self.n_actions = N, M
        self.indptr = np.ascontiguousarray(self.indptr, dtype=np.int64)
        self.succ = np.ascontiguousarray(self.succ, dtype=np.int32)
        self.prob = np.ascontiguousarray(self.prob, dtype=np.float64)
        if self.indptr.shape != (N * M + 1,):
            raise ValueError(f"indptr must have length N*M+1 = {N * M + 1}, got {self.indptr.size}")
        if self.indptr[0] != 0 or np.any(np.diff(self.indptr) < 0):
            raise ValueError("indptr must start at 0 and never decrease")
        nnz = int(self.indptr[-1])
        if self.succ.shape != (nnz,) or self.prob.shape != (nnz,):
            raise ValueError(f"succ and prob must have length indptr[-1] = {nnz}")
        if nnz and (self.succ.min() < 0 or self.succ.max() >= N):
            bad = int(np.flatnonzero((self.succ < 0) | (self.succ >= N))[0])
            raise ValueError(f"succ[{bad}] = {self.succ[bad]} is not a state index 0..{N - 1}")
        if np.any(~np.isfinite(self.prob)) or np.any(self.prob < 0):
            bad = int(np.flatnonzero(~(self.prob >= 0) | ~np.isfinite(self.prob))[0])
            raise ValueError(f"prob[{bad}] = {self.prob[bad]} is not a probability")
        check_rewards_and_finals(self, N, M)
        self._check_row_sums()

    def _check_row_sums(self, atol: float = 1e-9) -> None:
        """Non-final rows sum to 1, or to 1 - dropped where the cut-off mass was not put back."""
        sums = self.row_sums()
        ok = np.abs(sums - 1.0) <= atol
        if self.dropped is not None:
            ok |= np.abs(sums - (1.0 - self.dropped)) <= atol
        bad = np.argwhere(~ok & ~self.terminal[:, None])
        if bad.size:
            s, a = map(int, bad[0])
            raise ValueError(f"row (s={s}, a={a}) sums to {float(sums[s, a])!r}, not 1"
                             + ("" if self.dropped is None else
                                f" nor 1 - dropped = {float(1.0 - self.dropped[s, a])!r}"))

    @property
    def nnz(self) -> int:
        return int(self.indptr[-1])

    def row_sums(self) -> np.ndarray:
        """Sum of probabilities of every (s, a) row, shape (N, M)."""
        rows = np.repeat(np.arange(self.n_states * self.n_actions), np.diff(self.indptr))
        sums = np.bincount(rows, weights=self.prob, minlength=self.n_states * self.n_actions)
        return sums.reshape(self.n_states, self.n_actions)

    def check_stochastic(self, atol: float = 1e-9) -> None:
        """Raise ValueError naming the first non-final row whose probabilities do not sum to 1."""
        sums = self.row_sums()
        bad = np.argwhere((np.abs(sums - 1.0) > atol) & ~self.terminal[:, None])
        if bad.size:
            s, a = map(int, bad[0])
            raise ValueError(f"row (s={s}, a={a}) sums to {float(sums[s, a])!r}, not 1")

    def sweep_rows(self) -> "SweepRows":
        """The rows in the compact, lossless layout the value-iteration sweep reads (built on
        first use, then cached)."""
        if "sweep_rows" not in self._cache:
            self._cache["sweep_rows"] = SweepRows.build(self)
        return self._cache["sweep_rows"]


_PROB_TABLE_MAX = 1 << 16   # distinct probabilities a uint16 code can name


@dataclass(frozen=True)
class SweepRows:
    """The (s, a) rows of a SparseMDP re-encoded, losslessly, for fewer bytes per sweep.

    The entries of state s are ``state_ptr[s]:state_ptr[s + 1]``, its actions' rows one after
    the other in action order, ``count[s, a]`` entries each (uint16, uint32 where a row is
    longer): the per-(s, a) int64 row pointers are not needed. Entry j is successor
    ``s + succ[j] - 2^15`` when ``relative`` (uint16 offsets, biased by 2^15, used when every
    -2^15 <= t - s < 2^15), else ``succ[j]`` (the int32 state indices, as uint32); its
    probability is ``table[prob[j]]`` when ``table`` is not empty (uint16 codes into the
    distinct probabilities, bit for bit, used when there are at most 2^16 of them and at
    most a quarter as many as entries), else ``prob[j]`` (float64). Entries keep their order,
    so a sweep over this layout adds exactly the same float64 products in the same order as
    one over the CSR. Every index is unsigned, so numba's kernels need no negative-index wrap
    in the inner loop. ``seconds``: the time the build took.
    """

    state_ptr: np.ndarray
    count: np.ndarray
    succ: np.ndarray
    relative: bool
    prob: np.ndarray
    table: np.ndarray
    seconds: float

    @classmethod
    def build(cls, mdp: SparseMDP) -> "SweepRows":
        t0 = time.perf_counter()
        N, M = mdp.n_states, mdp.n_actions
        state_ptr = np.ascontiguousarray(mdp.indptr[::M]).view(np.uint64)
        lengths = np.diff(mdp.indptr).reshape(N, M)
        count = lengths.astype(np.uint16 if lengths.max(initial=0) < (1 << 16) else np.uint32)
        lo, hi = _offset_range(mdp.indptr, mdp.succ, M)
        relative = lo >= -(1 << 15) and hi < (1 << 15)
        if relative:
            succ = np.empty(mdp.nnz, dtype=np.uint16)
            _fill_offsets(mdp.indptr, mdp.succ, M, 1 << 15, succ)
        else:
            succ = mdp.succ.view(np.uint32)
        # codes only where table and codes take at most half the bytes of the float64 values
        limit = min(_PROB_TABLE_MAX, mdp.nnz // 4)
        bits, code, ok = _probability_codes(mdp.prob.view(np.uint64), limit)
        if ok:
            prob, table = code, bits.view(np.float64)
        else:
            prob, table = mdp.prob, np.zeros(0)
        return cls(state_ptr, count, succ, bool(relative), prob, table, time.perf_counter() - t0)

    @property
    def nbytes(self) -> int:
        """Bytes of the arrays of this layout that are not the MDP's own."""
        return sum(a.nbytes for a in (self.state_ptr, self.count, self.succ, self.prob,
                                      self.table))

    def sweep_bytes(self, n_states: int, n_actions: int) -> int:
        """Bytes one sweep over this layout reads at least once: per entry its successor and
        probability code, the probability table once, the state pointers and row counts,
        rewards and final-state flags, V read and written once."""
        nnz = self.succ.size
        return (nnz * (self.succ.itemsize + self.prob.itemsize) + self.table.nbytes
                + self.state_ptr.nbytes + self.count.nbytes + n_states * n_actions * 8
                + n_states + 2 * n_states * 8)


@numba.njit(cache=True)
def _offset_range(indptr, succ, M):
    """(min, max) of succ[j] - s over all entries j of state s."""
    lo, hi = 0, 0
    N = (indptr.size - 1) // M
    for s in range(N):
        for j in range(indptr[s * M], indptr[(s + 1) * M]):
            d = np.int64(succ[j]) - s
            lo = min(lo, d)
            hi = max(hi, d)
    return lo, hi


@numba.njit(cache=True)
def _fill_offsets(indptr, succ, M, bias, out):
    N = (indptr.size - 1) // M
    for s in range(N):
        for j in range(indptr[s * M], indptr[(s + 1) * M]):
            out[j] = np.int64(succ[j]) - s + bias


@numba.njit(cache=True)
def _probability_codes(bits, limit):
    """(distinct bit patterns in first-seen order, uint16 code of every entry, True), or
    (empty, empty, False) once there are more than ``limit`` of them; an open-addressing hash
    on the float64 bit patterns, so equal means bit for bit equal."""
    if limit < 1 or bits.size == 0:
        return np.zeros(0, dtype=np.uint64), np.zeros(0, dtype=np.uint16), False
    size, log_size = 16, 4          # a power of two, at least twice the table
    while size < 2 * limit:
        size, log_size = 2 * size, log_size + 1
    shift = np.uint64(64 - log_size)
    mask = size - 1
    keys = np.zeros(size, dtype=np.uint64)
    used = np.zeros(size, dtype=np.bool_)
    slot_code = np.zeros(size, dtype=np.int64)
    table = np.empty(limit, dtype=np.uint64)
    code = np.empty(bits.size, dtype=np.uint16)
    n = 0
    for j in range(bits.size):
        k = bits[j]
        h = np.int64((k * np.uint64(0x9E3779B97F4A7C15)) >> shift)
        while used[h] and keys[h] != k:
            h = (h + 1) & mask
        if not used[h]:
            if n == limit:
                return table[:0], code[:0], False
            used[h] = True
            keys[h] = k
            slot_code[h] = n
            table[n] = k
            n += 1
        code[j] = slot_code[h]
    return table[:n].copy(), code, True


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


def sweeper(mdp: SparseMDP, V: np.ndarray, fixed: np.ndarray, descending: bool,
            blocks: int = 1):
    """A function doing one in-place sweep of V (Eq. 2.11; ``fixed[s] >= 0`` evaluates that
    action only) and returning the largest change: Fig. 2.5's order, or block Gauss-Seidel
    over ``blocks`` contiguous blocks swept in parallel."""
    rows = mdp.sweep_rows()
    args = (rows.state_ptr, rows.count, rows.succ, rows.relative, rows.prob, rows.table,
            mdp.reward, mdp.terminal)
    if blocks == 1:
        return lambda: _sparse_sweep(*args, V, fixed, descending)
    bounds = block_bounds(mdp, blocks)
    W = np.empty((blocks, V.size))
    W[:] = V
    return lambda: _block_sweep(bounds, *args, V, W, fixed, descending)


def q_values(mdp: SparseMDP, V: np.ndarray, states: np.ndarray) -> np.ndarray:
    """Q of the given states (len(states), M); final states carry their value. Unchecked:
    ``vqmdp.dp.q_values`` checks V and the states."""
    return _sparse_q(mdp.indptr, mdp.succ, mdp.prob, mdp.reward, mdp.terminal,
                     mdp.terminal_value, V, states)
