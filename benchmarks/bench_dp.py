"""Value iteration against the tools a user would pick instead, and against memory bandwidth.

Run: python benchmarks/bench_dp.py  (needs the peers: pip install -e ".[bench]")
Writes results/bench/dp.csv, results/bench/dp.md and results/bench/dp_mdptoolbox_check.csv.

MDPs: the puddle world at N = 100^2 and 200^2 (undiscounted, absorbing goal cells, reward
-1 - penalty) and a synthetic CSR MDP of fixed seed (absorbing terminal states, so value
iteration converges without discounting), twice: successors drawn over all states, and drawn
within a window of --synthetic-window states around each state (as the moves of a grid MDP of
that size reach cells a few rows away); the two differ in nothing else, so the pair shows what
scattered successors cost. Each is exported from our SparseMDP to every
tool's format (terminal cells become self-loops with reward 0) and solved by

- ours: ``vqmdp.dp.value_iteration`` on the SparseMDP: the serial Fig. 2.5 sweep (Gauss-Seidel,
  over the compact lossless layout ``SparseMDP.sweep_rows()``; bit for bit the plain CSR loop),
  the block Gauss-Seidel sweep (``blocks=2``: two contiguous state blocks swept in parallel on
  two threads, each reading the other's values from the start of the sweep), the previous
  plain CSR kernel (kept here as the before of the before/after) and, for the puddle, the
  SeparableGridMDP (the structured kernel);
- scipy.sparse: one CSR matrix per action, ``max_a (R_a + P_a @ V)`` (Jacobi sweeps);
- QuantEcon ``DiscreteDP`` in state-action-pair form with a sparse Q: ``bellman_operator``
  swept at beta = 1 (its solvers refuse beta = 1), and ``solve('value_iteration')`` at
  beta = 0.9999, a slightly different problem (compared with ours on the same discounted
  problem, and its gap to the undiscounted V stated);
- pymdptoolbox ``ValueIteration`` (Jacobi) and ``ValueIterationGS`` (Gauss-Seidel, in Python),
  with its input check replaced by a sparse-safe equivalent and a NumPy 2 shim for GS.

Every method stops when the largest change of a sweep falls below --theta (the same test for
all of them). Timings are medians over repeats; numba compilation is excluded (warm-up).
The hardware bound is the bytes a sweep must read over the streaming read bandwidth measured
in the same run on a 1 GiB array, counted twice: for the plain float64/int32 CSR (the issue's
definition) and for the compact layout our sweep actually reads (fewer bytes, a lower bound).
Two floor kernels, timed in the same run on the CSR arrays, show what a pass over the entries
can reach on this machine: reading them alone, and forming every entry's product p V(t).
"""
from __future__ import annotations

import argparse
import contextlib
import io
import os
import time
import warnings

# numba picks its threading layer once, when it first starts its threads, and importing
# QuantEcon already does that: set it up before anything imports numba. GNU OpenMP, numba's
# default where it is installed, starts a parallel region fastest (about 75 us against
# workqueue's 160 us here), but by default its idle threads spin, which on this shared machine
# cost tens of ms per parallel sweep: they are told to sleep. Values set outside win.
os.environ.setdefault("OMP_WAIT_POLICY", "passive")
from dataclasses import dataclass, field
from pathlib import Path

import numba
import numpy as np
import pandas as pd
import scipy.sparse as sp

from _timing import (cache_bytes, machine_info, machine_markdown, markdown_table,
                     peak_memory, repeat_times, spread)

from vqmdp import dp
from vqmdp.experiments.warmup import compile_kernels
from vqmdp.mdp import SparseMDP
from vqmdp.tasks import puddle

try:
    import mdptoolbox.error
    import mdptoolbox.mdp
    import mdptoolbox.util
    from quantecon.markov import DiscreteDP
except ImportError as err:  # the peers are an optional dependency group
    raise SystemExit(f"bench_dp needs the peers ({err}); install them with "
                     "pip install -e '.[bench]'") from err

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
    from vqmdp.mdp import SweepRows
    return SweepRows.build(mdp).seconds


# ----------------------------------------------------------------------------- MDPs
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


@dataclass
class Exported:
    """One MDP in the peers' formats: terminal states are absorbing self-loops, reward 0."""

    rows: sp.csr_matrix          # (N*M, N), row s*M + a: QuantEcon's Q
    per_action: list             # M csr (N, N): scipy and pymdptoolbox
    reward_sa: np.ndarray        # (N, M)
    s_indices: np.ndarray
    a_indices: np.ndarray
    seconds: float
    nbytes: dict = field(default_factory=dict)


def export(mdp: SparseMDP) -> Exported:
    t0 = time.perf_counter()
    N, M = mdp.n_states, mdp.n_actions
    if np.any(mdp.terminal_value[mdp.terminal] != 0):
        raise ValueError("the peers' absorbing self-loops need terminal values of 0")
    counts = np.diff(mdp.indptr)
    loop_row = np.repeat(mdp.terminal, M)
    if np.any(counts[loop_row]):
        raise ValueError("terminal rows are expected to be empty")
    new_counts = np.where(loop_row, 1, counts)
    indptr = np.concatenate([[0], np.cumsum(new_counts)])
    is_loop = np.repeat(loop_row, new_counts)
    # int32 everywhere scipy would pick it anyway: a 64-bit indptr would widen the indices
    index_dtype = np.int32 if indptr[-1] < 2**31 else np.int64
    succ = np.empty(indptr[-1], dtype=index_dtype)
    prob = np.empty(indptr[-1])
    succ[~is_loop], prob[~is_loop] = mdp.succ, mdp.prob
    succ[is_loop], prob[is_loop] = np.repeat(np.flatnonzero(mdp.terminal), M), 1.0
    rows = sp.csr_matrix((prob, succ, indptr.astype(index_dtype)), shape=(N * M, N))
    per_action = [rows[a::M].tocsr() for a in range(M)]
    reward = np.where(mdp.terminal[:, None], 0.0, mdp.reward)
    ex = Exported(rows, per_action, reward, np.repeat(np.arange(N), M), np.tile(np.arange(M), N),
                  time.perf_counter() - t0)
    csr_bytes = lambda m: m.data.nbytes + m.indices.nbytes + m.indptr.nbytes  # noqa: E731
    ex.nbytes = {"rows": csr_bytes(rows), "per_action": sum(map(csr_bytes, per_action)),
                 "reward": reward.nbytes, "sa_indices": ex.s_indices.nbytes + ex.a_indices.nbytes}
    return ex


def sparse_mdp_bytes(mdp: SparseMDP) -> int:
    return (mdp.indptr.nbytes + mdp.succ.nbytes + mdp.prob.nbytes + mdp.reward.nbytes
            + mdp.terminal.nbytes)


# ----------------------------------------------------------------------------- methods
@dataclass
class Run:
    """One solve: final V, sweeps to the tolerance (or those run), per-sweep times."""

    V: np.ndarray
    sweeps: int
    sweep_seconds: list
    seconds: float
    setup_seconds: float = 0.0
    work_sweeps: int | None = None  # sweeps of work done when it differs from ``sweeps``


def run_ours(mdp, theta, max_sweeps, blocks=1):
    stamps = []
    t0 = time.perf_counter()
    res = dp.value_iteration(mdp, theta=theta, max_sweeps=max_sweeps, blocks=blocks,
                             callback=lambda k, V, r: stamps.append(time.perf_counter()))
    seconds = time.perf_counter() - t0
    # sweep k runs between callbacks k-1 and k; the first also sets up, so it is left out
    return Run(res.V, res.sweeps, list(np.diff(stamps)), seconds)


@numba.njit(cache=True)
def _previous_csr_sweep(indptr, succ, prob, reward, terminal, V):
    """The sweep vqmdp.dp ran before the compact layout: one (s, a) row after the other over
    the plain CSR (int64 row pointers, int32 successors, float64 probabilities, unsigned
    views). The new serial sweep gives bit for bit the same V."""
    N, M = reward.shape
    delta = 0.0
    for s in range(N):
        if terminal[s]:
            continue
        best = -np.inf
        for a in range(M):
            r = s * M + a
            q = reward[s, a]
            for j in range(indptr[r], indptr[r + 1]):
                q += prob[j] * V[succ[j]]
            if q > best:
                best = q
        d = abs(best - V[s])
        if d > delta:
            delta = d
        V[s] = best
    return delta


def run_previous_csr(mdp: SparseMDP, theta, max_sweeps):
    """value_iteration's loop around the previous kernel (same start, test and policy)."""
    indptr, succ = mdp.indptr.view(np.uint64), mdp.succ.view(np.uint32)
    times = []
    t0 = time.perf_counter()
    V = np.where(mdp.terminal, mdp.terminal_value, 0.0)
    for _ in range(max_sweeps):
        t = time.perf_counter()
        delta = _previous_csr_sweep(indptr, succ, mdp.prob, mdp.reward, mdp.terminal, V)
        times.append(time.perf_counter() - t)
        if delta < theta:
            break
    dp.greedy(mdp, V)
    return Run(V, len(times), times[1:], time.perf_counter() - t0)


def run_scipy_jacobi(ex: Exported, theta, max_sweeps):
    P, R = ex.per_action, np.ascontiguousarray(ex.reward_sa.T)
    V = np.zeros(R.shape[1])
    times = []
    t0 = time.perf_counter()
    for _ in range(max_sweeps):
        t = time.perf_counter()
        Q = np.stack([R[a] + P[a] @ V for a in range(len(P))])
        V_new = Q.max(axis=0)
        delta = np.abs(V_new - V).max()
        V = V_new
        times.append(time.perf_counter() - t)
        if delta < theta:
            break
    Q.argmax(axis=0)  # the greedy policy, as a user would take it
    return Run(V, len(times), times, time.perf_counter() - t0)


def _quantecon(ex: Exported, beta):
    with warnings.catch_warnings():
        # beta = 1: "infinite horizon solution methods are disabled"
        warnings.simplefilter("ignore")
        return DiscreteDP(ex.reward_sa.ravel(), ex.rows, beta, ex.s_indices, ex.a_indices)


def run_quantecon_bellman(ex: Exported, theta, max_sweeps):
    t0 = time.perf_counter()
    ddp = _quantecon(ex, 1.0)
    setup = time.perf_counter() - t0
    v, Tv = np.zeros(ddp.num_states), np.empty(ddp.num_states)
    times = []
    for _ in range(max_sweeps):
        t = time.perf_counter()
        ddp.bellman_operator(v, Tv=Tv)
        delta = np.abs(Tv - v).max()
        v, Tv = Tv, v
        times.append(time.perf_counter() - t)
        if delta < theta:
            break
    ddp.compute_greedy(v)
    return Run(v, len(times), times, time.perf_counter() - t0 - setup, setup)


def run_quantecon_solve(ex: Exported, theta, max_sweeps, beta):
    t0 = time.perf_counter()
    ddp = _quantecon(ex, beta)
    setup = time.perf_counter() - t0
    # QuantEcon stops when max|Tv - v| < epsilon (1 - beta) / (2 beta): pick epsilon so
    # that this is theta, the test every other method uses
    epsilon = theta * 2 * beta / (1 - beta)
    t = time.perf_counter()
    res = ddp.solve(method="value_iteration", v_init=np.zeros(ddp.num_states), epsilon=epsilon,
                    max_iter=max_sweeps)
    seconds = time.perf_counter() - t
    return Run(res.v, res.num_iter, [seconds / res.num_iter], seconds, setup)


class _Row:
    """A sparse row whose dot with V is a scalar: pymdptoolbox 4.0b3's ValueIterationGS calls
    float() on P[a][s, :].dot(V), a (1,)-array, which NumPy 2 refuses."""

    __slots__ = ("row",)

    def __init__(self, row):
        self.row = row

    def dot(self, V):
        return self.row.dot(V)[0]


class _ScalarRowMatrix:
    """P[a] for ValueIterationGS: indexing gives a _Row; everything else the csr matrix."""

    def __init__(self, matrix):
        self.matrix, self.shape = matrix, matrix.shape

    def __getitem__(self, key):
        return _Row(self.matrix[key])


def sparse_safe_check(P, R):
    """pymdptoolbox's util.check, sparse-safe: the same conditions and tolerance (rows sum to
    1 within 10 ulp, entries non-negative, square and consistent shapes), tested on the
    stored entries. The original tests ``matrix >= 0`` on the whole sparse matrix, which
    builds an S x S dense array and an S^2-entry sparse matrix."""
    mats = [getattr(p, "matrix", p) for p in P]
    S = mats[0].shape[0]
    for m in mats:
        if m.shape != (S, S):
            raise mdptoolbox.error.SquareError
        if np.abs(np.asarray(m.sum(axis=1)).ravel() - 1.0).max() > 10 * np.spacing(1.0):
            raise mdptoolbox.error.StochasticError
        if not (m.data >= 0).all():
            raise mdptoolbox.error.NonNegativeError
    if np.shape(R) != (S, len(mats)):
        raise mdptoolbox.error.InvalidError("R must be (S, A)")


@contextlib.contextmanager
def mdptoolbox_patched(stamps):
    """util.check -> sparse_safe_check; util.getSpan (called once per iteration by both
    ValueIteration and ValueIterationGS) also records when it is called."""
    util = mdptoolbox.util
    check, get_span = util.check, util.getSpan

    def timed_span(W):
        stamps.append(time.perf_counter())
        return get_span(W)

    util.check, util.getSpan = sparse_safe_check, timed_span
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # its discount = 1 warning is a print
            yield
    finally:
        util.check, util.getSpan = check, get_span


def run_mdptoolbox(ex: Exported, theta, max_sweeps, gauss_seidel):
    stamps = []
    with mdptoolbox_patched(stamps):
        t0 = time.perf_counter()
        if gauss_seidel:
            solver = mdptoolbox.mdp.ValueIterationGS(
                [_ScalarRowMatrix(p) for p in ex.per_action], ex.reward_sa, 1.0, epsilon=theta,
                max_iter=max_sweeps)
        else:
            solver = mdptoolbox.mdp.ValueIteration(ex.per_action, ex.reward_sa, 1.0,
                                                   epsilon=theta, max_iter=max_sweeps)
        setup = time.perf_counter() - t0
        t = time.perf_counter()
        solver.run()
        seconds = time.perf_counter() - t
    work = solver.iter + 1 if gauss_seidel else solver.iter  # GS ends with one more pass
    sweep_seconds = list(np.diff(stamps)) if len(stamps) > 1 else [seconds / work]
    return Run(np.asarray(solver.V), solver.iter, sweep_seconds, seconds, setup, work)


def original_check_cost(ex: Exported):
    """What pymdptoolbox's own check needs for one action's matrix (it checks all M)."""
    seconds = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "Comparing a sparse matrix with 0 using >= ..."
        traced, rss, _ = peak_memory(
            lambda: mdptoolbox.util.checkSquareStochastic(ex.per_action[0]))
    return time.perf_counter() - seconds, traced, rss


# ----------------------------------------------------------------------------- driver
def warm_up():
    """Compile our kernels and QuantEcon's numba helpers on a tiny MDP."""
    compile_kernels()
    tiny = synthetic_mdp(200, 2, 4, 0.2, 1)
    ex = export(tiny)
    run_quantecon_bellman(ex, 1e-3, 5)
    run_quantecon_solve(ex, 1e-3, 5, 0.99)
    run_ours(discounted_as_terminal(tiny, 0.99), 1e-3, 5)
    run_ours(tiny, 1e-3, 5, blocks=2)
    run_previous_csr(tiny, 1e-3, 5)


def bench_mdp(label, sparse, separable, args, repeats, bound_GBps):
    """Rows of dp.csv for one MDP, plus facts for dp.md."""
    N, M = sparse.n_states, sparse.n_actions
    theta, big = args.theta, args.max_sweeps
    ex = export(sparse)
    base = {"mdp": label, "N": N, "M": M, "nnz": sparse.nnz,
            "terminal_states": int(sparse.terminal.sum())}
    sweep_bytes = csr_sweep_bytes(sparse)
    bound_s = sweep_bytes / (bound_GBps * 1e9)
    layout_s = layout_build_seconds(sparse)
    layout_bytes = layout_sweep_bytes(sparse)
    layout_bound_s = layout_bytes / (bound_GBps * 1e9)
    ours_bytes = sparse_mdp_bytes(sparse) + sparse.sweep_rows().nbytes

    def with_setup(run, seconds):
        run.setup_seconds = seconds
        return run

    methods = []  # (name, sweep kind, gamma, fn(max_sweeps) -> Run, model bytes, repeats)
    methods.append(("vqmdp_csr", "gauss-seidel", 1.0,
                    lambda k: with_setup(run_ours(sparse, theta, k), layout_s), ours_bytes,
                    repeats))
    methods.append((f"vqmdp_csr_blocks{args.blocks}",
                    f"block gauss-seidel ({args.blocks} blocks, {args.threads} threads)", 1.0,
                    lambda k: with_setup(run_ours(sparse, theta, k, blocks=args.blocks),
                                         layout_s), ours_bytes, repeats))
    methods.append(("vqmdp_csr_previous", "gauss-seidel (previous kernel)", 1.0,
                    lambda k: run_previous_csr(sparse, theta, k), sparse_mdp_bytes(sparse),
                    repeats))
    if separable is not None:
        sep_bytes = sum(getattr(separable, a).nbytes for a in (
            "kx_offsets", "kx_weights", "ky_offsets", "ky_weights", "boundary_indptr",
            "boundary_succ", "boundary_prob", "reward", "terminal"))
        methods.append(("vqmdp_separable", "gauss-seidel rows", 1.0,
                        lambda k: run_ours(separable, theta, k), sep_bytes, repeats))
    per_action_bytes = ex.nbytes["per_action"] + ex.nbytes["reward"]
    qe_bytes = ex.nbytes["rows"] + ex.nbytes["reward"] + ex.nbytes["sa_indices"]
    methods += [
        ("scipy_jacobi", "jacobi", 1.0, lambda k: run_scipy_jacobi(ex, theta, k),
         per_action_bytes, repeats),
        ("quantecon_bellman_operator", "jacobi", 1.0,
         lambda k: run_quantecon_bellman(ex, theta, k), qe_bytes, repeats),
        (f"quantecon_solve_vi_beta{args.beta}", "jacobi", args.beta,
         lambda k: run_quantecon_solve(ex, theta, k, args.beta), qe_bytes, repeats),
        ("mdptoolbox_ValueIteration", "jacobi", 1.0,
         lambda k: run_mdptoolbox(ex, theta, k, False), per_action_bytes, repeats),
    ]
    gs_full = N <= args.gs_full_max_states
    methods.append(("mdptoolbox_ValueIterationGS", "gauss-seidel (python)", 1.0,
                    lambda k: run_mdptoolbox(ex, theta, k if gs_full else args.gs_sweeps, True),
                    per_action_bytes, 1))

    rows, runs = [], {}
    # the repeats go round the methods (ours, peers, ours, ...), so that a change of the
    # machine's load falls on all of them alike; the Python Gauss-Seidel runs once
    all_solves = {name: [] for name, *_ in methods}
    for rep in range(max(m[-1] for m in methods)):
        for name, kind, gamma, fn, model_bytes, reps in methods:
            if rep < reps:
                all_solves[name].append(fn(big))
    for name, kind, gamma, fn, model_bytes, reps in methods:
        solves = all_solves[name]
        runs[name] = solves[-1]
        # peak memory of setup + a short solve (every allocation of a sweep is made in the
        # first ones; the tool's end-of-solve work still runs); not for the Python
        # Gauss-Seidel where even that takes minutes (it allocates V, Vprev and R's columns)
        traced, rss = np.nan, np.nan
        if name != "mdptoolbox_ValueIterationGS" or gs_full:
            traced, rss, _ = peak_memory(lambda: fn(args.memory_sweeps))
        rows.append({**base, "method": name, "sweep": kind, "gamma": gamma, "solves": solves,
                     "model_bytes": model_bytes, "peak_tracemalloc_bytes": traced,
                     "peak_rss_rise_bytes": rss, "repeats": reps})
        print(f"{label} {name}: {solves[-1].sweeps} sweeps, "
              f"{np.median([r.seconds for r in solves]):.3f} s", flush=True)
    V_ours = runs["vqmdp_csr"].V
    floors = measure_floors(sparse, V_ours, args.floor_repeats, args.threads)

    # ours on the same discounted problem as QuantEcon's solve (reference, one run)
    disc = discounted_as_terminal(sparse, args.beta)
    run_d = run_ours(disc, theta, big)
    run_d.V = V_disc = run_d.V[:N]  # without the extra absorbing state
    expected_gap = float(np.abs(V_disc - V_ours).max())
    rows.append({**base, "method": f"vqmdp_csr_beta{args.beta}", "sweep": "gauss-seidel",
                 "gamma": args.beta, "solves": [run_d],
                 "model_bytes": sparse_mdp_bytes(disc), "peak_tracemalloc_bytes": np.nan,
                 "peak_rss_rise_bytes": np.nan, "repeats": 1})
    del disc

    out = []
    for r in rows:
        solves, name = r.pop("solves"), r["method"]
        run = solves[-1]
        s = spread(np.concatenate([x.sweep_seconds for x in solves]))
        solve_s = [x.seconds for x in solves]
        extrapolated = name == "mdptoolbox_ValueIterationGS" and not gs_full
        compared = "ours converged"
        if extrapolated:
            # the same sweep order and test as ours: its V after the sweeps run is ours
            # after as many sweeps, and it would need as many sweeps to converge
            k = run.work_sweeps
            V_ref = run_ours(sparse, 1e-300, k).V
            dV = float(np.abs(run.V - V_ref).max())
            compared = f"ours after {k} sweeps"
            sweeps = runs["vqmdp_csr"].sweeps
            total = s["median"] * (sweeps + 1)
        else:
            dV = float(np.abs(run.V - V_ours).max())
            sweeps = run.sweeps
            total = float(np.median(solve_s))
        row = {**r, "sweeps": sweeps, "sweeps_extrapolated": extrapolated,
               "s_per_sweep": s["median"], "s_per_sweep_min": s["min"],
               "s_per_sweep_q1": s["q1"], "s_per_sweep_q3": s["q3"],
               "s_per_sweep_max": s["max"], "sweep_samples": s["n"],
               "updates_per_s": r["nnz"] / s["median"], "total_s": total,
               "total_s_min": float(min(solve_s)) if not extrapolated else np.nan,
               "setup_s": float(np.median([x.setup_seconds for x in solves])),
               "export_s": 0.0 if name.startswith("vqmdp") else ex.seconds,
               "max_abs_dV_vs_ours": dV, "dV_compared_with": compared,
               "bytes_per_sweep": sweep_bytes, "bound_s_per_sweep": bound_s,
               "bound_fraction": bound_s / s["median"],
               "layout_bytes_per_sweep": layout_bytes, "layout_bound_s_per_sweep": layout_bound_s,
               "layout_bound_fraction": layout_bound_s / s["median"],
               "layout_build_s": layout_s, **floors}
        if r["gamma"] != 1.0:
            row["expected_gap_vs_undiscounted"] = expected_gap
            row["max_abs_dV_vs_ours_same_beta"] = float(np.abs(run.V - V_disc).max())
        out.append(row)

    check = {}
    if N <= args.original_check_max_states:
        sec, traced, rss = original_check_cost(ex)
        check = {"mdp": label, "N": N, "seconds_one_action": sec, "traced_bytes": traced,
                 "rss_rise_bytes": rss, "measured": True}
    return out, check


def verdicts(df, label, l3_bytes, ours_name="vqmdp_csr", threads=1):
    """Facts dp.md states for one MDP and one of our sweeps (on ``threads`` threads),
    computed from its rows."""
    d = df[df["mdp"] == label].set_index("method")
    ours = d.loc[ours_name]
    peers = d[~d.index.str.startswith("vqmdp")]
    fastest = peers["s_per_sweep"].idxmin()
    undiscounted_peers = peers[peers["gamma"] == 1.0]
    fastest_total = undiscounted_peers["total_s"].idxmin()
    out = {"ours_s": ours["s_per_sweep"], "fastest_peer": fastest,
           "fastest_s": peers.loc[fastest, "s_per_sweep"],
           "per_sweep_ratio": peers.loc[fastest, "s_per_sweep"] / ours["s_per_sweep"],
           "ours_total": ours["total_s"], "ours_sweeps": ours["sweeps"],
           "fastest_total_peer": fastest_total,
           "fastest_total": undiscounted_peers.loc[fastest_total, "total_s"],
           "fastest_total_sweeps": undiscounted_peers.loc[fastest_total, "sweeps"],
           "total_ratio": undiscounted_peers.loc[fastest_total, "total_s"] / ours["total_s"],
           "bound_s": ours["bound_s_per_sweep"],
           "over_bound": ours["s_per_sweep"] / ours["bound_s_per_sweep"],
           "layout_bound_s": ours["layout_bound_s_per_sweep"],
           # the same comparisons on each method's fastest sweep, and the bandwidth of the
           # bound test's fastest repeat: what the load of a shared machine disturbs least
           "best_sweep_ratio": peers["s_per_sweep_min"].min() / ours["s_per_sweep_min"],
           "best_over_best_bound": ours["s_per_sweep_min"] / (
               ours["bytes_per_sweep"] / (ours["bandwidth_bound_best_GBps"] * 1e9)),
           "over_layout_bound": ours["s_per_sweep"] / ours["layout_bound_s_per_sweep"],
           "fits_l3": bool(l3_bytes) and ours["bytes_per_sweep"] < l3_bytes,
           "best_bound_fraction": peers["bound_fraction"].max(),
           "best_bound_method": peers["bound_fraction"].idxmax(),
           # the floor kernels at the sweep's thread count
           "read_floor_s": ours[f"entries_read_{threads}t_s"],
           "products_floor_s": ours[f"entry_products_{threads}t_s"]}
    out["read_floor_over_bound"] = out["read_floor_s"] / out["bound_s"]
    out["floor_over_bound"] = out["products_floor_s"] / out["bound_s"]
    out["over_floor"] = out["ours_s"] / out["products_floor_s"]
    if "vqmdp_separable" in d.index:
        sep = d.loc["vqmdp_separable"]
        out["separable_speedup"] = ours["s_per_sweep"] / sep["s_per_sweep"]
        out["separable_total_speedup"] = ours["total_s"] / sep["total_s"]
    und = d[(d["gamma"] == 1.0)]
    out["worst_dV"] = und["max_abs_dV_vs_ours"].max()
    out["worst_dV_method"] = und["max_abs_dV_vs_ours"].idxmax()
    return out


TARGET_SPEEDUP, TARGET_OVER_BOUND = 1.5, 2.0   # issue 8: >= 1.5x the fastest peer, <= 2x bound


def acceptance(df, args, l3_bytes):
    """One row per MDP and each of our CSR sweeps: the issue's two targets, PASS or FAIL."""
    out = []
    verdict = lambda ok: "PASS" if ok else "FAIL"  # noqa: E731
    for label in df["mdp"].unique():
        for name, threads in (("vqmdp_csr", 1), (f"vqmdp_csr_blocks{args.blocks}", args.threads)):
            v = verdicts(df, label, l3_bytes, name, threads)
            out.append({
                "MDP": label, "our sweep": name, "sweeps": v["ours_sweeps"],
                "ms/sweep": v["ours_s"] * 1e3, "fastest peer": v["fastest_peer"],
                "peer ms/sweep": v["fastest_s"] * 1e3,
                "x faster per sweep": v["per_sweep_ratio"],
                "≥ 1.5x": verdict(v["per_sweep_ratio"] >= TARGET_SPEEDUP),
                "CSR bound ms": v["bound_s"] * 1e3, "time / CSR bound": v["over_bound"],
                "≤ 2x CSR bound": verdict(v["over_bound"] <= TARGET_OVER_BOUND),
                "layout bound ms": v["layout_bound_s"] * 1e3,
                "time / layout bound": v["over_layout_bound"],
                "≤ 2x layout bound": verdict(v["over_layout_bound"] <= TARGET_OVER_BOUND),
                "products floor ms": v["products_floor_s"] * 1e3,
                "floor / CSR bound": v["floor_over_bound"], "time / floor": v["over_floor"],
                "total s": v["ours_total"], "x faster in total": v["total_ratio"],
                "x faster, fastest sweeps": v["best_sweep_ratio"],
                "fastest sweep / CSR bound at best GB/s": v["best_over_best_bound"]})
    return pd.DataFrame(out)


def _faster(ratio):
    """'1.52x faster' or '1.67x slower' for ours, given peer time / our time."""
    return f"{ratio:.2f}x faster" if ratio >= 1 else f"{1 / ratio:.2f}x slower"


def acceptance_markdown(df, args, l3):
    """The acceptance table of issue 8 and one verdict line per MDP."""
    acc = acceptance(df, args, l3)
    L = ["## Acceptance (issue 8)", "",
         f"Targets, per MDP: our general CSR sweep at least {TARGET_SPEEDUP}x faster per sweep "
         f"than the fastest peer, and its time per sweep within {TARGET_OVER_BOUND:g}x of the "
         "memory-bandwidth bound (bytes a sweep must read / measured streaming bandwidth). The "
         "bound is given twice: for the bytes of the plain float64/int32 CSR (*CSR bound*, the "
         "issue's definition) and for the bytes of the compact layout our sweep actually reads "
         "(*layout bound*, lower, so harder to come within 2x of). Two of our sweeps: "
         "`vqmdp_csr`, the serial Fig. 2.5 sweep (the default, one thread), and "
         f"`vqmdp_csr_blocks{args.blocks}`, block Gauss-Seidel on {args.threads} threads (not "
         "Fig. 2.5: it needs more sweeps, so compare the totals too). The peers are "
         "single-threaded. PASS/FAIL is judged on medians, as the issue asks; the last two "
         "columns repeat the comparisons on each method's fastest sweep (and the fastest "
         "repeat of the bandwidth test), which the other jobs on this machine disturb least. "
         "*products floor*: the time, measured in the same run at the sweep's thread count, of "
         "the least work any sweep must do on the CSR arrays, forming every entry's p V(t) "
         "and summing them all (SIMD gathers, reassociated; no rows, rewards, max or writes): "
         "where it is itself above 2x the bound, no sweep that gathers V(t) entry by entry "
         "meets the bound target on this machine.",
         "",
         markdown_table(acc, "{:.3g}"), ""]
    for label in acc["MDP"].unique():
        a = acc[acc["MDP"] == label]
        both = a[(a["≥ 1.5x"] == "PASS") & (a["≤ 2x CSR bound"] == "PASS")]
        strict = both[both["≤ 2x layout bound"] == "PASS"]
        met = [name for name, col in (("speed", "≥ 1.5x"), ("CSR bound", "≤ 2x CSR bound"))
               if (a[col] == "PASS").any()]
        line = (f"- **{label}**: both targets together with the CSR bound "
                + ("**PASS**" if len(both) else "**FAIL**")
                + (f" (met alone by some sweep: {', '.join(met) or 'neither'})" if not len(both)
                   else "")
                + (f" ({', '.join(both['our sweep'])})" if len(both) else "")
                + "; with the layout bound: " + ("**PASS**" if len(strict) else "**FAIL**")
                + (f" ({', '.join(strict['our sweep'])})" if len(strict) else "") + "."
                + ("" if len(both) else
                   " The products floor alone is " + " and ".join(
                       f"{r['floor / CSR bound']:.2f}x the CSR bound at {r['our sweep']}'s "
                       "thread count" for _, r in a.iterrows()) + "."))
        L.append(line)
    return L + [""]


def write_markdown(path, df, checks, bandwidth, bound_name, bound_GBps, info, args):
    l3 = cache_bytes().get("L3", 0)
    L = ["# Value iteration: vqmdp against its peers and the memory bandwidth", "",
         "Written by `python benchmarks/bench_dp.py`; every number below comes from that one "
         "run (the CSV beside this file holds them all). The machine is shared with other "
         "jobs: read the ratios, measured minutes apart in one run, more than the absolute "
         f"times (1-minute load average at the start: "
         f"{info.get('load_average_1min_at_start', 'n/a')}, at the end: "
         f"{info.get('load_average_1min_at_end', 'n/a')}, on "
         f"{info.get('usable_cpus', 'n/a')} CPUs).", "",
         *acceptance_markdown(df, args, l3), "## Machine", "", machine_markdown(info), "",
         "## Streaming bandwidth (1 GiB arrays)", "",
         markdown_table(pd.DataFrame([{"test": k, "median GB/s": v["median_GBps"],
                                       "best GB/s": v["best_GBps"]}
                                      for k, v in bandwidth.items()]), "{:.2f}"), "",
         f"The bound uses the best median read: {bound_name}, {bound_GBps:.2f} GB/s (two "
         "threads: a serial sweep cannot use all of it). Bytes a CSR sweep must move = nnz x "
         "(4 B index + 8 B probability) + (N M + 1) x 8 B row pointers + N M x 8 B rewards + "
         "N x 1 B final-state flags + N x 16 B (V read and written). Bytes our layout "
         "(`SparseMDP.sweep_rows()`, lossless) must move = nnz x (2 B offset to the state, or "
         "4 B index where a successor is 2^15 or more states away, + 2 B code into the table of "
         "distinct probabilities, or 8 B where there are too many of them) + the table once "
         "+ (N + 1) x 8 B state pointers + N M x 2 B row lengths + N M x 8 B rewards + N x 1 B "
         "flags + N x 16 B.", "",
         f"## Results (common stopping test: largest change of a sweep < {args.theta:g})", ""]
    cols = {"method": "method", "sweep": "sweep", "gamma": "γ", "sweeps": "sweeps",
            "s_per_sweep": "s/sweep (median)", "s_per_sweep_min": "min",
            "s_per_sweep_max": "max", "updates_per_s": "successor updates/s",
            "total_s": "total s", "setup_s": "setup s",
            "bound_fraction": "CSR bound / s-per-sweep",
            "layout_bound_fraction": "layout bound / s-per-sweep",
            "peak_tracemalloc_MB": "peak MB (tracemalloc)", "peak_rss_MB": "peak MB (RSS rise)",
            "max_abs_dV_vs_ours": "max abs(V - V_ours)"}
    for label in df["mdp"].unique():
        d = df[df["mdp"] == label].copy()
        d["peak_tracemalloc_MB"] = d["peak_tracemalloc_bytes"] / 1e6
        d["peak_rss_MB"] = d["peak_rss_rise_bytes"] / 1e6
        first = d.iloc[0]
        L += [f"### {label}: N = {first['N']:,}, M = {first['M']}, nnz = {first['nnz']:,}, "
              f"{first['terminal_states']:,} terminal states; "
              f"{first['bytes_per_sweep'] / 1e6:.0f} MB per CSR sweep, bound "
              f"{first['bound_s_per_sweep'] * 1e3:.1f} ms; "
              f"{first['layout_bytes_per_sweep'] / 1e6:.0f} MB per sweep of our layout, bound "
              f"{first['layout_bound_s_per_sweep'] * 1e3:.1f} ms (built in "
              f"{first['layout_build_s']:.2f} s)", "",
              markdown_table(d[list(cols)].rename(columns=cols)), ""]
        notes = []
        ext = d[d["sweeps_extrapolated"]]
        for _, r in ext.iterrows():
            notes.append(f"{r['method']}: too slow to converge here (a sweep takes "
                         f"{r['s_per_sweep']:.1f} s); its per-sweep time comes from "
                         f"{args.gs_sweeps} iteration(s) plus its final pass, its sweep count and "
                         f"total are ours (same order, same test: checked where it runs to the "
                         f"end), and its V is compared with {r['dV_compared_with']}.")
        for _, r in d[d["gamma"] != 1.0].iterrows():
            notes.append(f"{r['method']}: a different problem (γ = {r['gamma']}). Expected gap "
                         f"to the undiscounted V (ours, solved both ways): "
                         f"{r['expected_gap_vs_undiscounted']:.3g}; measured "
                         f"{r['max_abs_dV_vs_ours']:.3g}; against ours on the same discounted "
                         f"problem: {r['max_abs_dV_vs_ours_same_beta']:.3g}.")
        L += [f"- {n}" for n in notes] + ([""] if notes else [])

    L += ["## Verdicts", ""]
    for label in df["mdp"].unique():
        v = verdicts(df, label, l3)
        met = lambda ok: "**met**" if ok else "**not met**"  # noqa: E731
        vb = verdicts(df, label, l3, f"vqmdp_csr_blocks{args.blocks}", args.threads)
        d = df[df["mdp"] == label].set_index("method")
        prev = d.loc["vqmdp_csr_previous"]
        L.append(f"- **{label}**: per sweep, our serial CSR sweep takes {v['ours_s'] * 1e3:.1f} "
                 f"ms, the fastest peer ({v['fastest_peer']}) {v['fastest_s'] * 1e3:.1f} ms: "
                 f"ours is {_faster(v['per_sweep_ratio'])} (target: at least 1.5x faster, "
                 f"{met(v['per_sweep_ratio'] >= 1.5)}). To the tolerance, with "
                 f"{v['ours_sweeps']} Gauss-Seidel sweeps against "
                 f"{v['fastest_total_sweeps']} Jacobi sweeps, ours takes {v['ours_total']:.3g} s "
                 f"and the fastest undiscounted peer ({v['fastest_total_peer']}) "
                 f"{v['fastest_total']:.3g} s: ours is {_faster(v['total_ratio'])}. "
                 f"Bandwidth: our sweep takes {v['over_bound']:.2f}x the "
                 f"{v['bound_s'] * 1e3:.1f} ms CSR bound (target: within 2x, "
                 f"{met(v['over_bound'] <= 2)}) and {v['over_layout_bound']:.2f}x the "
                 f"{v['layout_bound_s'] * 1e3:.1f} ms bound of the bytes our layout reads "
                 f"({met(v['over_layout_bound'] <= 2)}).")
        L.append(f"  Block Gauss-Seidel ({args.blocks} blocks, {args.threads} threads): "
                 f"{vb['ours_s'] * 1e3:.1f} ms per sweep, {_faster(vb['per_sweep_ratio'])} than "
                 f"the fastest peer, {vb['over_bound']:.2f}x the CSR bound and "
                 f"{vb['over_layout_bound']:.2f}x the layout bound; {vb['ours_sweeps']} sweeps "
                 f"(serial: {v['ours_sweeps']}), {vb['ours_total']:.3g} s in total, "
                 f"{_faster(vb['total_ratio'])} than the fastest peer's total and "
                 f"{_faster(v['ours_total'] / vb['ours_total'])} than the serial sweep's.")
        L.append(f"  Floors on the CSR arrays (same run): reading every entry's index and "
                 f"probability takes {v['read_floor_s'] * 1e3:.3g} ms on 1 thread and "
                 f"{vb['read_floor_s'] * 1e3:.3g} ms on {args.threads} "
                 f"({vb['read_floor_over_bound']:.2f}x the CSR bound); forming every entry's "
                 f"product p V(t) as well takes {v['products_floor_s'] * 1e3:.3g} ms and "
                 f"{vb['products_floor_s'] * 1e3:.3g} ms ({vb['floor_over_bound']:.2f}x the "
                 f"bound). The serial sweep takes {v['over_floor']:.2f}x the 1-thread floor, the "
                 f"block sweep {vb['over_floor']:.2f}x the {args.threads}-thread floor.")
        L.append(f"  Before/after in this run: the previous kernel (plain int64/int32/float64 CSR) "
                 f"takes {prev['s_per_sweep'] * 1e3:.1f} ms per sweep "
                 f"({prev['s_per_sweep'] / prev['bound_s_per_sweep']:.2f}x the CSR bound), "
                 f"the serial sweep on the compact layout is "
                 f"{_faster(prev['s_per_sweep'] / v['ours_s'])}, with the same V "
                 f"(max abs difference {prev['max_abs_dV_vs_ours']:.2g}).")
        if v["fits_l3"]:
            L.append(f"  The {df.loc[df['mdp'] == label, 'bytes_per_sweep'].iloc[0] / 1e6:.0f} MB "
                     f"a sweep reads fit in the {l3 >> 20} MiB L3 cache this machine reports, so "
                     "between sweeps they may stay in cache and the DRAM bound is not a hard "
                     f"limit here (the best peer, {v['best_bound_method']}, runs at "
                     f"{v['best_bound_fraction']:.2f} of it).")
        if "separable_speedup" in v:
            L.append(f"  The structured puddle kernel sweeps {v['separable_speedup']:.1f}x faster "
                     f"than the CSR sweep ({v['separable_total_speedup']:.1f}x in total time).")
        L.append(f"  V agreement (γ = 1 methods): worst max abs(V - V_ours) = "
                 f"{v['worst_dV']:.2g} ({v['worst_dV_method']}): "
                 f"{'within' if v['worst_dV'] <= 1e-6 else 'NOT within'} 1e-6. The γ = "
                 f"{args.beta} runs: see the notes under the table.")
    L += ["", "## How each method is run", "",
          "- Sweeps: ours and ValueIterationGS are Gauss-Seidel (in place, ascending states); "
          "scipy, QuantEcon and ValueIteration are Jacobi (a new V from the old), which needs "
          "more sweeps to the same test. Both sweep counts are in the tables as measured.",
          "- vqmdp_csr: `value_iteration(SparseMDP)`, the default serial sweep of Fig. 2.5. It "
          "reads the rows from `SparseMDP.sweep_rows()`, a lossless re-encoding built once "
          "per MDP and cached (its build time is our setup s; its arrays are in model_bytes): "
          "16-bit successor offsets where they fit, 16-bit codes into a table of the distinct "
          "float64 probabilities where there are few, a per-state pointer plus 16-bit row "
          "lengths instead of per-(s, a) row pointers, unsigned indices throughout (no "
          "negative-index wrap in the inner loop). Every row is still summed in entry order, "
          "so V is bit for bit the one of the plain CSR loop (vqmdp_csr_previous, the kernel "
          "this replaced, timed in the same run; its max abs(V - V_ours) is 0).",
          f"- vqmdp_csr_blocks{args.blocks}: `value_iteration(SparseMDP, blocks="
          f"{args.blocks})`, block Gauss-Seidel: the states are cut into {args.blocks} "
          "contiguous blocks of about equal work, swept in parallel (numba prange over the "
          "blocks); each block is swept in place in its own copy of V and reads the other "
          "blocks' values as they stood at the start of the sweep, then the copies are merged. "
          "Same fixed point; the result does not depend on the number of threads or their "
          "timing (tested bit for bit with 1 and 2 threads), but it is not the serial sweep's "
          "V, and it needs more sweeps wherever successors cross the cut. numba's threading "
          f"layer: {info.get('numba_threading_layer', 'n/a')}, with OMP_WAIT_POLICY="
          f"{os.environ.get('OMP_WAIT_POLICY', 'unset')} (by default GNU OpenMP's idle "
          "threads spin, and on this shared machine that cost tens of ms per sweep).",
          "- s/sweep: median (min, max) over the sweeps of the timed solves: ours between "
          "successive callbacks (the first sweep, which also sets up, left out); scipy and "
          "QuantEcon's bellman_operator each call timed with its convergence test; "
          "pymdptoolbox between successive calls of its once-per-iteration util.getSpan; "
          "QuantEcon's solve only as total / iterations (one sample per repeat).",
          "- total s: median over repeats of the whole solve to the test, including the "
          "greedy policy as each tool takes it (ours: Eq. 2.12 on the final V, one more "
          "Q computation; QuantEcon: compute_greedy, and solve also builds its MarkovChain; "
          "pymdptoolbox GS: a final Gauss-Seidel pass). setup s: the tool's constructor on "
          "the exported arrays (export itself: the export_s column of the CSV).",
          "- successor updates/s: the nonzeros of the live (non-terminal) rows, the same count "
          "for every method, over the median s/sweep (the peers also touch one self-loop per "
          "terminal state and action).",
          "- Peak memory: for each method one extra run of its setup and "
          f"{args.memory_sweeps} sweeps; *tracemalloc* = peak of what Python/NumPy/SciPy "
          "allocated (numba's own allocations are invisible to it), *RSS rise* = rise of "
          "the process's resident high-water mark over the RSS before the call (reset "
          "through /proc/self/clear_refs), which sees numba's allocations too but only "
          "memory the process had to take from the OS: memory it had freed and reuses is "
          "not counted, so it is a lower bound, 0 where everything fit in reused memory. The "
          "model itself (model_bytes in the CSV) was allocated before and is not included. "
          "The Python Gauss-Seidel has no memory run where it is extrapolated.",
          "- Floors (`_entries_read`, `_entry_products`, numba prange with fastmath so that "
          "they vectorise; median of --floor-repeats calls at 1 and at the sweep's thread "
          "count, on the plain int32/float64 CSR arrays and the converged V): the first only "
          "reads each entry's index and probability, so it shows how much of the streaming "
          "bandwidth a pass over the entries can reach; the second also gathers V at every "
          "successor and sums the products, the part of a sweep that no layout or order "
          "removes. Where successors are scattered over a V larger than the L1 cache, these "
          "gathers, not the stream, set the pace.",
          "- CSR bound / s-per-sweep: the bandwidth bound of a CSR sweep over the method's "
          "measured s/sweep (1 = at the bound); layout bound / s-per-sweep: the same with the "
          "bytes of our compact layout. The structured kernel reads no CSR rows, so for it "
          "this only says how far below the CSR sweep's cost it gets.",
          "- QuantEcon refuses β = 1 in its solvers, so its bellman_operator is swept by hand "
          f"at β = 1, and solve(method='value_iteration') runs at β = {args.beta} with "
          "epsilon chosen so that its stopping test, max abs(Tv - v) < ε(1-β)/(2β), is the "
          "common test.",
          "- pymdptoolbox 4.0b3: its util.check tests `matrix >= 0` on each sparse P[a], which "
          "SciPy evaluates by building an S x S dense boolean array and an S²-entry sparse "
          "matrix. It is replaced (patched for the call only) by sparse_safe_check, the same "
          "conditions and tolerance tested on the stored entries. ValueIterationGS calls "
          "float() on the (1,)-array that a sparse row's dot returns, which NumPy 2 refuses: "
          "P[a] is wrapped so that a row's dot returns a scalar (one extra Python call per "
          "(s, a), small beside the SciPy row slice it wraps). Its discount = 1 warning "
          "(printed) is silenced.", ""]
    if checks:
        c = checks[0]
        L += ["What pymdptoolbox's own check needs, measured on one action's matrix of "
              f"{c['mdp']} (N = {c['N']:,}): {c['seconds_one_action']:.1f} s and "
              f"{c['traced_bytes'] / 1e9:.2f} GB traced ({c['rss_rise_bytes'] / 1e9:.2f} GB "
              f"RSS rise); it runs once per action. It grows as N²: "
              + "; ".join(f"{r['mdp']} (N = {r['N']:,}) would need about "
                          f"{r['traced_bytes'] / 1e9:.0f} GB" for r in checks[1:])
              + f", against {info.get('memory_GB', 'n/a')} GB of memory on this machine "
              "(dp_mdptoolbox_check.csv).", ""]
    Path(path).write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 200], help="puddle n")
    ap.add_argument("--synthetic-states", type=int, default=200_000)
    ap.add_argument("--synthetic-actions", type=int, default=4)
    ap.add_argument("--synthetic-successors", type=int, default=20)
    ap.add_argument("--synthetic-terminal-fraction", type=float, default=0.1)
    ap.add_argument("--synthetic-window", type=int, default=4000,
                    help="also the synthetic MDP with successors within this many states "
                         "around each state (0: not); 4000 is about 9 rows of a 447 x 447 "
                         "grid, the size of the synthetic MDP")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--theta", type=float, default=1e-8, help="common stopping test")
    ap.add_argument("--beta", type=float, default=0.9999, help="QuantEcon solve's discount")
    ap.add_argument("--max-sweeps", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--repeats-large", type=int, default=2, help="repeats above --large-nnz")
    ap.add_argument("--large-nnz", type=float, default=3e7)
    ap.add_argument("--memory-sweeps", type=int, default=3)
    ap.add_argument("--gs-full-max-states", type=int, default=10_000,
                    help="run pymdptoolbox's Python Gauss-Seidel to the end up to this N")
    ap.add_argument("--gs-sweeps", type=int, default=1, help="its iterations above that N")
    ap.add_argument("--original-check-max-states", type=int, default=10_000)
    ap.add_argument("--bandwidth-gib", type=float, default=1.0)
    ap.add_argument("--bandwidth-repeats", type=int, default=7)
    ap.add_argument("--floor-repeats", type=int, default=15)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--blocks", type=int, default=2, help="blocks of our block Gauss-Seidel")
    ap.add_argument("--out-dir", default="results/bench")
    args = ap.parse_args()
    t_start = time.perf_counter()
    numba.set_num_threads(args.threads)
    info = machine_info(("numpy", "scipy", "numba", "pandas", "quantecon", "pymdptoolbox"))
    try:
        info["memory_GB"] = round(int(open("/proc/meminfo").read().split()[1]) * 1024 / 1e9, 1)
    except (OSError, ValueError, IndexError):
        pass
    warm_up()
    info["numba_threading_layer"] = numba.threading_layer()
    info["omp_wait_policy"] = os.environ.get("OMP_WAIT_POLICY", "unset")
    bandwidth = measure_bandwidth(int(args.bandwidth_gib * GIB), args.bandwidth_repeats)
    reads = {k: v for k, v in bandwidth.items() if k.endswith("_read")}
    bound_name = max(reads, key=lambda k: reads[k]["median_GBps"])
    bound_GBps = reads[bound_name]["median_GBps"]
    print("bandwidth GB/s:", {k: round(v["median_GBps"], 2) for k, v in bandwidth.items()},
          flush=True)

    cases = []
    for n in args.sizes:
        cases.append((f"puddle_{n}x{n}", lambda n=n: _puddle(n)))
    cases.append((f"synthetic_{args.synthetic_states}", lambda: (synthetic_mdp(
        args.synthetic_states, args.synthetic_actions, args.synthetic_successors,
        args.synthetic_terminal_fraction, args.seed), None)))
    if args.synthetic_window:
        cases.append((f"synthetic_{args.synthetic_states}_window{args.synthetic_window}",
                      lambda: (synthetic_mdp(
                          args.synthetic_states, args.synthetic_actions,
                          args.synthetic_successors, args.synthetic_terminal_fraction,
                          args.seed, args.synthetic_window), None)))
    rows, checks = [], []
    for label, build in cases:
        sparse, separable = build()
        reps = args.repeats if sparse.nnz <= args.large_nnz else args.repeats_large
        out, check = bench_mdp(label, sparse, separable, args, reps, bound_GBps)
        rows += out
        if check:
            checks.append(check)
        elif checks:  # the original check's cost grows as N^2: scale the measured one
            c = checks[0]
            scale = (sparse.n_states / c["N"]) ** 2
            checks.append({"mdp": label, "N": sparse.n_states,
                           "seconds_one_action": c["seconds_one_action"] * scale,
                           "traced_bytes": c["traced_bytes"] * scale,
                           "rss_rise_bytes": c["rss_rise_bytes"] * scale, "measured": False})
        del sparse, separable
    df = pd.DataFrame(rows)
    for k, v in info.items():
        df[f"machine_{k}"] = v
    df["bandwidth_bound_test"] = bound_name
    df["bandwidth_bound_GBps"] = bound_GBps
    df["bandwidth_bound_best_GBps"] = bandwidth[bound_name]["best_GBps"]
    for k, v in bandwidth.items():
        df[f"bandwidth_{k}_GBps"] = v["median_GBps"]
    out_dir = Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    df.to_csv(out_dir / "dp.csv", index=False, float_format="%.6g")
    if checks:
        pd.DataFrame(checks).to_csv(out_dir / "dp_mdptoolbox_check.csv", index=False,
                                    float_format="%.6g")
    info["bench_seconds"] = round(time.perf_counter() - t_start, 1)
    with contextlib.suppress(OSError):
        info["load_average_1min_at_end"] = round(os.getloadavg()[0], 2)
    write_markdown(out_dir / "dp.md", df, checks, bandwidth, bound_name, bound_GBps, info, args)
    print(df[["mdp", "method", "sweeps", "s_per_sweep", "total_s", "bound_fraction",
              "max_abs_dV_vs_ours"]].to_string(index=False))
    print(f"wrote {out_dir / 'dp.csv'} and {out_dir / 'dp.md'} in {info['bench_seconds']} s")


def _puddle(n):
    t0 = time.perf_counter()
    separable = puddle.build_model(n)
    sparse = separable.to_sparse()
    print(f"puddle {n}x{n}: built and materialised in {time.perf_counter() - t0:.1f} s",
          flush=True)
    return sparse, separable


if __name__ == "__main__":
    main()
