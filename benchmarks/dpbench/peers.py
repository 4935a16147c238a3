"""The tools a user would pick instead of vqmdp, as bench_dp runs them: scipy.sparse (one CSR
matrix per action, Jacobi sweeps), QuantEcon's DiscreteDP (bellman_operator swept at beta = 1,
solve at beta < 1) and pymdptoolbox's ValueIteration / ValueIterationGS, with the export of a
SparseMDP to their formats and the shims they need (a sparse-safe input check, a NumPy 2
row wrapper for Gauss-Seidel)."""
from __future__ import annotations

import contextlib
import io
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from common import peak_memory, timed_sweeps
from dpbench.ours import Run

from vqmdp.mdp import SparseMDP

try:
    import mdptoolbox.error
    import mdptoolbox.mdp
    import mdptoolbox.util
    from quantecon.markov import DiscreteDP
except ImportError as err:  # the peers are an optional dependency group
    raise SystemExit(f"bench_dp needs the peers ({err}); install them with "
                     "pip install -e '.[bench]'") from err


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
    """``mdp`` as every peer takes it, timed (``seconds``), with the bytes of each array."""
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


def run_scipy_jacobi(ex: Exported, theta, max_sweeps):
    """max_a (R_a + P_a @ V) over the per-action CSR matrices, a new V from the old."""
    P, R = ex.per_action, np.ascontiguousarray(ex.reward_sa.T)
    V, Q = np.zeros(R.shape[1]), None

    def sweep():
        nonlocal V, Q
        Q = np.stack([R[a] + P[a] @ V for a in range(len(P))])
        V_new = Q.max(axis=0)
        delta = np.abs(V_new - V).max()
        V = V_new
        return delta

    t0 = time.perf_counter()
    times = timed_sweeps(sweep, theta, max_sweeps)
    Q.argmax(axis=0)  # the greedy policy, as a user would take it
    return Run(V, len(times), times, time.perf_counter() - t0)


def _quantecon(ex: Exported, beta):
    with warnings.catch_warnings():
        # beta = 1: "infinite horizon solution methods are disabled"
        warnings.simplefilter("ignore")
        return DiscreteDP(ex.reward_sa.ravel(), ex.rows, beta, ex.s_indices, ex.a_indices)


def run_quantecon_bellman(ex: Exported, theta, max_sweeps):
    """DiscreteDP.bellman_operator swept by hand at beta = 1 (its solvers refuse it)."""
    t0 = time.perf_counter()
    ddp = _quantecon(ex, 1.0)
    setup = time.perf_counter() - t0
    v, Tv = np.zeros(ddp.num_states), np.empty(ddp.num_states)

    def sweep():
        nonlocal v, Tv
        ddp.bellman_operator(v, Tv=Tv)
        delta = np.abs(Tv - v).max()
        v, Tv = Tv, v
        return delta

    times = timed_sweeps(sweep, theta, max_sweeps)
    ddp.compute_greedy(v)
    return Run(v, len(times), times, time.perf_counter() - t0 - setup, setup)


def run_quantecon_solve(ex: Exported, theta, max_sweeps, beta):
    """DiscreteDP.solve('value_iteration') at ``beta`` < 1, stopped by the common test."""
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
    """pymdptoolbox's ValueIteration, or ValueIterationGS, at discount 1, patched."""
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


def original_check(ex: Exported, label):
    """What pymdptoolbox's own check needs for one action's matrix of ``label`` (it checks
    all M): a row of dp_mdptoolbox_check.csv."""
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "Comparing a sparse matrix with 0 using >= ..."
        traced, rss, _ = peak_memory(
            lambda: mdptoolbox.util.checkSquareStochastic(ex.per_action[0]))
    return {"mdp": label, "N": ex.reward_sa.shape[0],
            "seconds_one_action": time.perf_counter() - t0, "traced_bytes": traced,
            "rss_rise_bytes": rss, "measured": True}


def scaled_check(measured, label, n_states):
    """The original check's cost for an MDP of ``n_states``, scaled from a measured one by
    (N / N_measured)^2, as it grows."""
    scale = (n_states / measured["N"]) ** 2
    return {"mdp": label, "N": n_states,
            "seconds_one_action": measured["seconds_one_action"] * scale,
            "traced_bytes": measured["traced_bytes"] * scale,
            "rss_rise_bytes": measured["rss_rise_bytes"] * scale, "measured": False}
