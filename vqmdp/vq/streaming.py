"""Lloyd iteration (Fig. 3.9) out of core, for maps whose distortions do not fit on disk.

The distortions come from a *source* one group of vectors at a time (``DistortionSource``):
recomputed from the value function, or read from wherever they are. They are integers (the
thesis stored them as 2-byte integers, Sec. 6.5.1), so every sum is exact: the order in which
groups are visited, and where a pass is cut by a checkpoint, cannot change a bit.

One pass over the vectors per Lloyd iteration does both half-steps: each vector of a group is
composed into the cluster of least D_vector (Eq. 3.24; ties to the lowest codeword) and its
distortions are added to its cluster's accumulator at once; the computation of representative
vectors (Eq. 3.26) is then the argmin of the accumulators (N_c x N_eps x M integers in memory).
When the composition leaves a cluster empty, ``lloyd.fill_empty_clusters`` moves vectors as
the in-memory ``lloyd`` does and their distortions (recomputed) move between accumulators
exactly. The result equals ``lloyd`` on the same distortions bit for bit.

Progress (the codebook, the assignment so far, the accumulators) is saved by a
``checkpoint.Checkpoint`` between groups, so a kill loses at most the groups since the last
save; the map after every half-step goes to ``on_half_step`` before the save that marks it
done.
"""
from __future__ import annotations

import logging
import time
from typing import Callable, Protocol

import numba
import numpy as np

from .lloyd import LloydResult, fill_empty_clusters
from .pnn import Clustering

log = logging.getLogger(__name__)

COMPOSITION, COMPUTATION = "composition", "computation"


class DistortionSource(Protocol):
    """Distortions d(s, a) as integers, a group of vectors at a time."""

    n_vectors: int
    n_elements: int
    n_actions: int
    bound: int           # |d| <= bound everywhere

    @property
    def n_groups(self) -> int: ...

    def group_vectors(self, group: int) -> np.ndarray:
        """The vector indices of a group (the groups cover every vector once)."""

    def distortions(self, group: int) -> np.ndarray:
        """int32 (len(group_vectors(group)), N_eps, M)."""

    def vector(self, v: int) -> np.ndarray:
        """int32 (N_eps, M) of one vector."""


class ArraySource:
    """A distortion table in memory (N_nu, N_eps, M) served in groups of ``group_size``."""

    def __init__(self, table, group_size: int = 64):
        table = np.asarray(table)
        if table.ndim != 3:
            raise ValueError(f"distortions must be (N_nu, N_eps, M), got {table.shape}")
        if not np.issubdtype(table.dtype, np.integer):
            if not np.array_equal(table, np.round(table)):
                raise ValueError("out-of-core Lloyd needs integer distortions")
        self.table = np.ascontiguousarray(table, dtype=np.int32)
        self.n_vectors, self.n_elements, self.n_actions = self.table.shape
        self.bound = int(np.abs(self.table).max()) if self.table.size else 0
        self.group_size = int(group_size)

    @property
    def n_groups(self) -> int:
        return -(-self.n_vectors // self.group_size)

    def group_vectors(self, group):
        return np.arange(group * self.group_size,
                         min(self.n_vectors, (group + 1) * self.group_size))

    def distortions(self, group):
        return self.table[self.group_vectors(group)]

    def vector(self, v):
        return self.table[v]


def accumulator_dtype(source) -> type:
    """int32 when no cluster's sum can overflow it (N_nu * bound < 2^31), else int64."""
    return np.int32 if source.n_vectors * max(1, source.bound) < 2 ** 31 else np.int64


COMPOSE_RUNS = 4   # runs of elements a vector's sums are cut into: a group's work balanced


@numba.njit(parallel=True, cache=True)
def _compose_group(d, codebook_t, vectors, assignment, own, best_own):
    """Each vector of the group to its cluster of least D_vector; its own cost and best cost.
    The sums are integers, formed over runs of elements in parallel and then added (the same
    values in any order). An element whose distortions are all 0 (a final, ball-out or
    reverse state of the 8-D map: a quarter of its elements) adds nothing and is skipped."""
    n_vectors, n_elements, n_actions = d.shape[0], d.shape[1], d.shape[2]
    n_codewords = codebook_t.shape[1]
    n_runs = min(COMPOSE_RUNS, n_elements)
    acc = np.zeros((n_vectors, n_runs, n_codewords), dtype=np.int64)
    low = np.zeros((n_vectors, n_runs), dtype=np.int64)
    for task in numba.prange(n_vectors * n_runs):
        k, run = task // n_runs, task % n_runs
        a_k = acc[k, run]
        for e in range(run * n_elements // n_runs, (run + 1) * n_elements // n_runs):
            row = d[k, e]
            m = row[0]
            nonzero = row[0] != 0
            for a in range(1, n_actions):
                v = row[a]
                nonzero |= v != 0
                if v < m:
                    m = v
            if not nonzero:
                continue
            low[k, run] += m
            cb = codebook_t[e]
            for c in range(n_codewords):
                a_k[c] += row[cb[c]]
    for k in range(n_vectors):
        total = acc[k].sum(axis=0)
        best = 0
        for c in range(1, n_codewords):
            if total[c] < total[best]:
                best = c
        v = vectors[k]
        assignment[v], own[v], best_own[v] = best, total[best], low[k].sum()


@numba.njit(parallel=True, cache=True)
def _accumulate(d, labels, sign, T):
    """T[labels[k]] += sign * d[k], elements split between threads (no two write one cell)."""
    n_elements, n_actions = d.shape[1], d.shape[2]
    for e in numba.prange(n_elements):
        for k in range(d.shape[0]):
            c = labels[k]
            for a in range(n_actions):
                T[c, e, a] += sign * d[k, e, a]


class StreamingLloyd:
    """Lloyd on a ``DistortionSource`` from ``codebook`` (N_c, N_eps), or, with
    ``assignment`` instead, from a partition (the first half-step then computes the
    representative vectors of the given clusters).

    ``checkpoint``: a ``checkpoint.Checkpoint`` (its fingerprint must name the source, the
    start and the code); ``on_half_step(kind, iteration, assignment, codebook, total)`` is
    called after each half-step (``kind``: "composition" or "computation").
    """

    def __init__(self, source: DistortionSource, n_codewords: int, codebook=None,
                 assignment=None, max_iterations: int = 1000, checkpoint=None,
                 on_half_step: Callable | None = None):
        if (codebook is None) == (assignment is None):
            raise ValueError("start from a codebook or from an assignment, not both or neither")
        if max_iterations < 1:
            raise ValueError(f"max_iterations must be >= 1, got {max_iterations}")
        self.source = source
        self.n_codewords = int(n_codewords)
        self.max_iterations = int(max_iterations)
        self.checkpoint = checkpoint
        self.on_half_step = on_half_step or (lambda *args: None)
        shape = (self.n_codewords, source.n_elements)
        if codebook is not None:
            codebook = np.array(codebook, dtype=np.int64)
            if codebook.shape != shape:
                raise ValueError(f"codebook must be {shape}, got {codebook.shape}")
            if codebook.min() < 0 or codebook.max() >= source.n_actions:
                raise ValueError(f"codebook holds an action outside 0..{source.n_actions - 1}")
        if assignment is not None:
            assignment = np.array(assignment, dtype=np.int64)
            if assignment.shape != (source.n_vectors,) or assignment.min() < 0 \
                    or assignment.max() >= self.n_codewords:
                raise ValueError(f"assignment must give each of {source.n_vectors} vectors a "
                                 f"cluster 0..{self.n_codewords - 1}")
        self.start_codebook, self.start_assignment = codebook, assignment
        self.dtype = accumulator_dtype(source)

    # ------------------------------------------------------------------ state
    def _fresh(self) -> dict:
        nv = self.source.n_vectors
        partition = self.start_assignment is not None
        return {"iteration": 0, "groups_done": 0, "best": None, "history": np.zeros((0, 2)),
                "partition_pass": partition, "finished": False,
                "codebook": (np.zeros((self.n_codewords, self.source.n_elements), np.int64)
                             if partition else self.start_codebook.copy()),
                "assignment": (self.start_assignment.copy() if partition
                               else np.zeros(nv, np.int64)),
                "own": np.zeros(nv, np.int64), "best_own": np.zeros(nv, np.int64),
                "kept_assignment": np.zeros(nv, np.int64),
                "kept_codebook": np.zeros((self.n_codewords, self.source.n_elements), np.int64),
                "T": None}

    def _arrays(self, state) -> dict:
        out = {k: state[k] for k in ("codebook", "assignment", "own", "best_own",
                                     "kept_assignment", "kept_codebook", "history")}
        if state["groups_done"]:
            out["T"] = state["T"]
        return out

    def _save(self, state, force: bool = False):
        if self.checkpoint is None:
            return
        progress = {k: state[k] for k in ("iteration", "groups_done", "best", "partition_pass",
                                          "finished")}
        step = state["iteration"] * (self.source.n_groups + 1) + state["groups_done"]
        if force:
            self.checkpoint.save(step, self._arrays(state), progress)
        else:
            self.checkpoint.maybe_save(step, lambda: self._arrays(state), progress)

    def _load(self) -> dict:
        state = self._fresh()
        found = self.checkpoint.load() if self.checkpoint is not None else None
        if found is None:
            return state
        arrays, progress = found
        state.update({k: progress[k] for k in ("iteration", "groups_done", "best",
                                               "partition_pass", "finished")})
        state.update({k: np.asarray(v) for k, v in arrays.items()})
        state["history"] = state["history"].reshape(-1, 2)
        log.info("Lloyd resumed at iteration %d, group %d of %d", state["iteration"] + 1,
                 state["groups_done"], self.source.n_groups)
        return state

    # ------------------------------------------------------------------ the passes
    def _pass(self, state):
        """Finish the current pass: compose (unless this is a partition's first pass) and
        accumulate every group not yet done."""
        src = self.source
        if state["T"] is None or not state["groups_done"]:
            state["T"] = np.zeros((self.n_codewords, src.n_elements, src.n_actions), self.dtype)
        codebook_t = np.ascontiguousarray(state["codebook"].T)
        t0 = time.perf_counter()
        for g in range(state["groups_done"], src.n_groups):
            vectors = np.ascontiguousarray(src.group_vectors(g), dtype=np.int64)
            d = np.ascontiguousarray(src.distortions(g), dtype=np.int32)
            if not state["partition_pass"]:
                _compose_group(d, codebook_t, vectors, state["assignment"], state["own"],
                               state["best_own"])
            _accumulate(d, state["assignment"][vectors], 1, state["T"])
            state["groups_done"] = g + 1
            if g + 1 < src.n_groups:
                self._save(state)
            if (g + 1) % max(1, src.n_groups // 10) == 0:
                log.info("Lloyd iteration %d: %d/%d groups, %.0f s", state["iteration"] + 1,
                         g + 1, src.n_groups, time.perf_counter() - t0)

    def run(self) -> LloydResult:
        state = self._load()
        src = self.source
        while state["iteration"] < self.max_iterations and not state["finished"]:
            it = state["iteration"] + 1
            self._pass(state)
            T = state["T"]
            if not state["partition_pass"]:
                codebook = state["codebook"]
                for v, old, new in fill_empty_clusters(
                        state["assignment"], state["own"], state["best_own"], codebook,
                        lambda v: np.argmin(src.vector(v), axis=1)):
                    dv = np.ascontiguousarray(src.vector(v)[None], dtype=np.int32)
                    _accumulate(dv, np.array([old]), -1, T)
                    _accumulate(dv, np.array([new]), 1, T)
                self.on_half_step(COMPOSITION, it, state["assignment"], codebook,
                                  int(state["own"].sum()))
            codebook = np.argmin(T, axis=2).astype(np.int64)
            computed = int(T.min(axis=2).sum(dtype=np.int64))
            self.on_half_step(COMPUTATION, it, state["assignment"], codebook, computed)
            composed = np.nan if state["partition_pass"] else float(state["own"].sum())
            state["history"] = np.vstack([state["history"], [[composed, float(computed)]]])
            improved = state["best"] is None or computed < state["best"]
            if improved:
                state["best"] = computed
                state["kept_assignment"] = state["assignment"].copy()
                state["kept_codebook"] = codebook.copy()
            # with ties the last pass may re-pick codewords: the last improvement is kept
            state.update(codebook=codebook, groups_done=0, T=None, iteration=it,
                         partition_pass=False, finished=not improved)
            self._save(state, force=True)
            log.info("Lloyd iteration %d: composed %s, computed %d", it, composed, computed)
        history = state["history"]
        clustering = Clustering(state["kept_assignment"].astype(np.int64),
                                state["kept_codebook"].astype(np.int64), float(state["best"]))
        return LloydResult(clustering, history, int(history.shape[0]))
