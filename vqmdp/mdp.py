"""Finite MDPs as plain data.

``SparseMDP`` holds every (s, a) row in CSR form (row r = s * M + a). ``SeparableGridMDP``
holds a task on a uniform 2-D grid whose noise is separable and the same in every cell
(the puddle world, Eq. 2.13): one 1-D kernel per axis and action, plus explicit rows for
the probability mass that the task's wall rule moves (App. A.2). It never materialises
the interior rows, which at N = 400^2 would hold hundreds of successors each.

Both are undiscounted with absorbing final states whose values are fixed (Eq. 2.9).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numba
import numpy as np


def _check_rewards_and_finals(mdp, N, M):
    """Shared by both MDP kinds: reward (N, M), terminal mask, terminal values, dropped mass."""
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
        _check_rewards_and_finals(self, N, M)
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


@dataclass
class SeparableGridMDP:
    """A 2-D uniform-grid MDP with translation-invariant, separable noise.

    For action a, the in-grid successors of cell (iy, ix) are (iy + dy, ix + dx) with
    probability ky[a][dy] * kx[a][dx], for the offsets of the kernels that land inside the
    grid. The mass of offsets that land outside has been moved by the task's wall rule into
    ``boundary_*``, a CSR over rows r = s * M + a (empty for most rows).

    ``kx_offsets[a]`` is the offset of ``kx_weights[a, 0]``; kernels are zero-padded to a
    common length ``kx_len[a]``.
    """

    shape: tuple[int, int]
    kx_offsets: np.ndarray
    kx_weights: np.ndarray
    ky_offsets: np.ndarray
    ky_weights: np.ndarray
    boundary_indptr: np.ndarray
    boundary_succ: np.ndarray
    boundary_prob: np.ndarray
    reward: np.ndarray
    terminal: np.ndarray
    terminal_value: np.ndarray = 0.0
    dropped: np.ndarray | None = None
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        ny, nx = map(int, self.shape)
        self.shape = (ny, nx)
        N = ny * nx
        self.kx_offsets = np.ascontiguousarray(self.kx_offsets, dtype=np.int64)
        self.ky_offsets = np.ascontiguousarray(self.ky_offsets, dtype=np.int64)
        self.kx_weights = np.ascontiguousarray(self.kx_weights, dtype=np.float64)
        self.ky_weights = np.ascontiguousarray(self.ky_weights, dtype=np.float64)
        M = self.kx_offsets.size
        for nm in ("ky_offsets", "kx_weights", "ky_weights"):
            if getattr(self, nm).shape[0] != M:
                raise ValueError(f"{nm} must have one entry per action ({M})")
        self.boundary_indptr = np.ascontiguousarray(self.boundary_indptr, dtype=np.int64)
        self.boundary_succ = np.ascontiguousarray(self.boundary_succ, dtype=np.int32)
        self.boundary_prob = np.ascontiguousarray(self.boundary_prob, dtype=np.float64)
        if self.boundary_indptr.shape != (N * M + 1,):
            raise ValueError(f"boundary_indptr must have length N*M+1 = {N * M + 1}")
        _check_rewards_and_finals(self, N, M)

    @property
    def n_states(self) -> int:
        return self.shape[0] * self.shape[1]

    @property
    def n_actions(self) -> int:
        return int(self.kx_offsets.size)

    def to_sparse(self) -> SparseMDP:
        """Materialise every row (in-grid kernel products merged with boundary mass)."""
        if "sparse" not in self._cache:
            indptr, succ, prob = _materialise(
                self.shape[0], self.shape[1], self.kx_offsets, self.kx_weights,
                self.ky_offsets, self.ky_weights, self.boundary_indptr, self.boundary_succ,
                self.boundary_prob, self.terminal)
            self._cache["sparse"] = SparseMDP(
                self.n_states, self.n_actions, indptr, succ, prob, self.reward,
                self.terminal, self.terminal_value, self.dropped)
        return self._cache["sparse"]


@numba.njit(cache=True)
def _materialise_pass(ny, nx, kxo, kxw, kyo, kyw, bptr, bsucc, bprob, terminal, fill,
                      counts, indptr, succ, prob):
    """Count (fill=False) or write (fill=True) every row's distinct successors."""
    N, M = ny * nx, kxo.size
    scratch = np.zeros(N, dtype=np.float64)
    mark = np.full(N, -1, dtype=np.int64)
    for s in range(N):
        if terminal[s]:
            continue
        iy, ix = s // nx, s % nx
        for a in range(M):
            r = s * M + a
            c = 0
            for jy in range(kyw.shape[1]):
                ty = iy + kyo[a] + jy
                if ty < 0 or ty >= ny or kyw[a, jy] == 0.0:
                    continue
                for jx in range(kxw.shape[1]):
                    tx = ix + kxo[a] + jx
                    if tx < 0 or tx >= nx or kxw[a, jx] == 0.0:
                        continue
                    t = ty * nx + tx
                    if mark[t] != r:
                        mark[t] = r
                        if fill:
                            succ[indptr[r] + c] = t
                            scratch[t] = 0.0
                        c += 1
                    if fill:
                        scratch[t] += kyw[a, jy] * kxw[a, jx]
            for k in range(bptr[r], bptr[r + 1]):
                t = bsucc[k]
                if mark[t] != r:
                    mark[t] = r
                    if fill:
                        succ[indptr[r] + c] = t
                        scratch[t] = 0.0
                    c += 1
                if fill:
                    scratch[t] += bprob[k]
            if fill:
                for k in range(indptr[r], indptr[r] + c):
                    prob[k] = scratch[succ[k]]
            else:
                counts[r] = c


def _materialise(ny, nx, kxo, kxw, kyo, kyw, bptr, bsucc, bprob, terminal):
    counts = np.zeros(ny * nx * kxo.size, dtype=np.int64)
    args = (ny, nx, kxo, kxw, kyo, kyw, bptr, bsucc, bprob, terminal)
    _materialise_pass(*args, False, counts, np.zeros(1, np.int64), np.zeros(1, np.int32), np.zeros(1))
    indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    succ = np.empty(indptr[-1], dtype=np.int32)
    prob = np.empty(indptr[-1])
    _materialise_pass(*args, True, counts, indptr, succ, prob)
    return indptr, succ, prob
