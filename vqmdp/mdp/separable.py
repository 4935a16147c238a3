"""MDPs on a uniform 2-D grid whose noise is separable and the same in every cell (the
puddle world, Eq. 2.13): one 1-D kernel per axis and action, plus explicit rows for the
probability mass that the task's wall rule moves (App. A.2). The interior rows, which at
N = 400^2 would hold hundreds of successors each, are never materialised.

A sweep is Gauss-Seidel over grid rows and Jacobi within a row: every cell of a row is backed
up from the values as they stand when the row starts, then the row is written. It reaches the
same fixed point as the cell-by-cell sweep of Fig. 2.5 and lets each row reuse the
x-convolution of the rows around it. Sweeps run serially: per row the work is too small for
threads to pay (and oversubscribed threads stall at every row).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from .base import check_rewards_and_finals
from .sparse import SparseMDP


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
        check_rewards_and_finals(self, N, M)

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


def x_convolved(mdp: SeparableGridMDP, V: np.ndarray) -> np.ndarray:
    """H[a, iy, ix]: V convolved along x with action a's kernel, the first half of a backup."""
    return _separable_H_kernel(V.reshape(mdp.shape), mdp.kx_offsets, mdp.kx_weights)


def sweeper(mdp: SeparableGridMDP, V: np.ndarray, fixed: np.ndarray, descending: bool):
    """A function doing one in-place sweep of V (rows Gauss-Seidel, cells of a row Jacobi;
    ``fixed[s] >= 0`` evaluates that action only) and returning the largest change."""
    H = x_convolved(mdp, V)
    row_buf = np.empty(mdp.shape[1])
    no_q = np.empty((0, 0))
    return lambda: _separable_sweep_kernel(H, V, mdp.kx_offsets, mdp.kx_weights, mdp.ky_offsets,
                                           mdp.ky_weights, mdp.boundary_indptr,
                                           mdp.boundary_succ, mdp.boundary_prob, mdp.reward,
                                           mdp.terminal, fixed, descending, row_buf, no_q)


def q_values(mdp: SeparableGridMDP, V: np.ndarray, states: np.ndarray) -> np.ndarray:
    """Q of the given states (len(states), M), one row backup per grid row they touch; final
    states carry their value. Unchecked: ``vqmdp.dp.q_values`` checks V and the states."""
    ny, nx = mdp.shape
    H = x_convolved(mdp, V)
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
