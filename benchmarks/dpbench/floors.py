"""What the hardware allows a sweep: the streaming read bandwidth, the bytes a sweep must
move (plain CSR and our compact layout), and two floor kernels timed on an MDP's CSR arrays
(every entry read; every entry's product p V(t) formed)."""
from __future__ import annotations

import numba
import numpy as np

from common import repeat_times

from vqmdp.mdp import SparseMDP, SweepRows

GIB = 1 << 30


# ----------------------------------------------------------------------------- bandwidth
@numba.njit(parallel=True, fastmath=True, cache=True)
def _parallel_read(a):
    acc = 0.0
    for i in numba.prange(a.size):
        acc += a[i]
    return acc


@numba.njit(fastmath=True, cache=True)
def _serial_read(a):
    acc = 0.0
    for i in range(a.size):
        acc += a[i]
    return acc


# ----------------------------------------------------------------------------- floors
@numba.njit(parallel=True, fastmath=True, cache=True)
def _entries_read(succ, prob):
    """Every entry's successor index and probability read once (SIMD, all threads): the
    streaming part of a CSR sweep alone."""
    acc = 0.0
    for j in numba.prange(succ.size):
        acc += prob[j] + succ[j]
    return acc


@numba.njit(parallel=True, fastmath=True, cache=True)
def _entry_products(succ, prob, V):
    """sum_j p_j V(t_j) over every entry (SIMD gathers, reassociated, all threads): the
    products every sweep must form, without rows, rewards, the max or any write."""
    acc = 0.0
    for j in numba.prange(succ.size):
        acc += prob[j] * V[succ[j]]
    return acc


def measure_floors(mdp: SparseMDP, V, repeats, threads):
    """Medians (s) of the two floor kernels on the MDP's CSR arrays, at 1 and ``threads``
    threads: ``entries_read_<k>t_s`` and ``entry_products_<k>t_s``."""
    out = {}
    _entries_read(mdp.succ[:16], mdp.prob[:16]), _entry_products(mdp.succ[:16], mdp.prob[:16], V)
    for k in sorted({1, threads}):
        numba.set_num_threads(k)
        for name, fn in (("entries_read", lambda: _entries_read(mdp.succ, mdp.prob)),
                         ("entry_products", lambda: _entry_products(mdp.succ, mdp.prob, V))):
            times, _ = repeat_times(fn, repeats)
            out[f"{name}_{k}t_s"] = float(np.median(times))
    numba.set_num_threads(threads)
    return out


def measure_bandwidth(nbytes, repeats):
    """Streaming bandwidth in GB/s (median and best of ``repeats``) on ``nbytes`` arrays.

    Reads: numpy sum, a numba serial and a numba parallel (prange) sum, fastmath so that the
    sum vectorises and memory, not the add latency, limits it. numpy copy moves 2 x nbytes
    (read + write) and is reported for reference; the bound uses the best read.
    """
    src = np.random.default_rng(0).random(nbytes // 8)
    dst = np.zeros_like(src)  # touched now, so the copy does not time page faults
    _parallel_read(src[:16]), _serial_read(src[:16])
    tests = {"numpy_sum_read": (lambda: src.sum(), 1),
             "numba_serial_read": (lambda: _serial_read(src), 1),
             "numba_parallel_read": (lambda: _parallel_read(src), 1),
             "numpy_copy_read_write": (lambda: np.copyto(dst, src), 2)}
    out = {}
    for name, (fn, moved) in tests.items():
        times, _ = repeat_times(fn, repeats)
        out[name] = {"median_GBps": moved * src.nbytes / np.median(times) / 1e9,
                     "best_GBps": moved * src.nbytes / min(times) / 1e9,
                     "bytes": moved * src.nbytes}
    return out  # the arrays go with the frame


def csr_sweep_bytes(mdp: SparseMDP) -> int:
    """Bytes one sweep over CSR rows must move: successor indices and probabilities per
    nonzero, row pointers and rewards per (s, a) row, final-state flags, V read and written
    once."""
    rows = mdp.n_states * mdp.n_actions
    return (mdp.nnz * (mdp.succ.itemsize + mdp.prob.itemsize) + (rows + 1) * mdp.indptr.itemsize
            + rows * mdp.reward.itemsize + mdp.n_states + 2 * mdp.n_states * 8)


def layout_sweep_bytes(mdp: SparseMDP) -> int:
    """The same for the compact layout our sweep reads (SweepRows.sweep_bytes)."""
    return mdp.sweep_rows().sweep_bytes(mdp.n_states, mdp.n_actions)


def layout_build_seconds(mdp: SparseMDP) -> float:
    """Seconds to build the compact layout from the CSR (a fresh build, not the cached one)."""
    return SweepRows.build(mdp).seconds


def bound_test(bandwidth):
    """The read test of measure_bandwidth's result with the best median: the bound's."""
    reads = {k: v for k, v in bandwidth.items() if k.endswith("_read")}
    return max(reads, key=lambda k: reads[k]["median_GBps"])
