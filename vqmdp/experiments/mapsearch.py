"""Every map kind in one search: the best map under a bit budget, or the smallest map that
meets a quality target (``vqmdp compress STORE --budget BITS | --max-loss L |
--target-return R``).

The kinds (``KINDS``), all random-access maps of the stored grid:

- ``plain``: the uncompressed map (Eq. 2.2).
- ``vq``: PNN + Lloyd VQ maps (Eq. 3.18) of the ``top_blockings`` blockings of least
  normalised entropy (Eq. 4.4), each N_c of ``n_codewords``.
- ``vq_vi``: each of them after VQ value iteration (Fig. 4.5, monotone; same size).
- ``dlvq``: the VQ-VI map double-layered (Eq. 4.11; the same actions, its own size).
- ``partitioned``: ``n_parts`` even slabs along each axis, each slab a VQ map over the best
  blocking that divides it, one N_c for all slabs (Eq. 4.14).
- ``cart``: the peer, CART with VIPER's regret weights (``kdtree.cart``), sized as a robot
  stores it (``kdtree.KDTreeMap``: axis, cut and two fields a node).
- ``kdtree``: ours, the tree of every cut the map needs pruned for the state-value
  distortion weighted by the map's visits on the model (``kdtree.grow``, ``occupancy``), at
  every leaf count of ``leaf_counts``.
- ``kdtree_vi``: the same with its leaves' actions re-chosen by VQ value iteration.

Quality is -J on the model: minus the mean value of the map's own policy over the non-final
cells (exact policy evaluation; a map that strands a cell scores inf). ``max_loss`` asks for
-J <= -J(plain) + max_loss, ``target_return`` for mean return >= target (-J <= -target).

On a going-to-ball store (``FactoredModel``: a factored MDP whose rows are never formed) -J
comes from policy evaluation on the factored operator, the VQ and DLVQ maps are Sec. 6.2.3's,
and vq_vi and kdtree_vi, which need VQ value iteration on rows, have no candidates
(``not_applicable`` in the answer).

The search builds each kind's candidates (cheap next to their evaluation), sorts them by size
and evaluates them in that order: in quality mode each kind stops at its first map that meets
the target, which is then exactly the smallest of that kind's candidates; in budget mode the
``refine`` that fit and lose least value (Eq. 3.28: the summed state-value distortion of the
map, or of its PNN start before Lloyd) are evaluated per kind. ``full=True`` is the exhaustive search it
is checked against: every blocking, every candidate evaluated.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from ..lazy import pandas as pd

from .. import dp, kdtree, store
from ..mdp.stored import load_mdp
from ..samap import StateActionMap
from ..vq import distortion as vqd
from ..vq import entropy, multilayer
from ..vq.blocking import Blocking
from ..vq.lloyd import lloyd
from ..vq.partition import Partition, PartitionedMap
from ..vq.pnn import pnn
from ..vq.vqmap import VQMap, vq_size_bits
from ..vq.vqvi import vq_value_iteration

log = logging.getLogger(__name__)

DEFAULT_N_CODEWORDS = (1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64, 96, 128, 192,
                       256)
KINDS = ("plain", "vq", "vq_vi", "dlvq", "partitioned", "cart", "kdtree", "kdtree_vi")
DEFAULT_LEAF_COUNTS = tuple(sorted({int(k * 10 ** m) for m in range(5) for k in (1, 1.5, 2, 3, 5, 7)
                                    if 2 <= k * 10 ** m <= 20000}))
DIRECT_LIMIT = 5_000       # states up to which -J comes from a sparse solve (exact, finds
                           # traps), else from sweeps (the solve took minutes on a 35k-state
                           # Acrobot map that 281 sweeps evaluate in 3 s)
OCCUPANCY_LIMIT = 40_000   # states up to which a separable grid is expanded into rows


def minus_J(mdp, policy) -> float:
    """-J of a map on the model (inf when a live cell never reaches a final state)."""
    live = ~mdp.terminal
    if mdp.n_states <= DIRECT_LIMIT:
        V = dp.policy_evaluation(mdp, policy, method="direct", traps="inf").V
    else:
        # a map that strands a cell is found on its graph: its sweeps would only diverge
        if np.any(dp.never_ending(mdp, policy) & live):
            return float("inf")
        r = dp.policy_evaluation(mdp, policy, theta=1e-6, max_sweeps=3000)
        V = r.V if r.converged else np.full(mdp.n_states, -np.inf)
    m = float(-np.mean(V[live]))
    return m if np.isfinite(m) else float("inf")


def divisors(n: int) -> list[int]:
    return [d for d in range(1, n + 1) if n % d == 0]


def all_blockings(shape, max_vectors: int = 4096) -> list[Blocking]:
    """Every rectangular blocking with 2 ... max_vectors vectors."""
    out = []
    for widths in itertools.product(*[divisors(s) for s in shape]):
        b = Blocking(tuple(shape), widths)
        if 2 <= b.n_vectors <= max_vectors:
            out.append(b)
    return out


def ranked_blockings(policy, shape, n_actions, max_vectors=4096) -> pd.DataFrame:
    """Blockings with their mean (Eq. 4.3) and normalised (Eq. 4.4) entropy, lowest first:
    the lowest compress best (Sec. 4.2)."""
    rows = []
    for b in all_blockings(shape, max_vectors):
        rows.append({"widths": b.widths, "n_vectors": b.n_vectors, "n_elements": b.n_elements,
                     "mean_entropy": entropy.mean_entropy(policy, b, n_actions),
                     "normalised_entropy": entropy.normalised_entropy(policy, b, n_actions)})
    df = pd.DataFrame(rows)
    return df.sort_values(["normalised_entropy", "n_elements"], kind="stable").reset_index(
        drop=True)


def pareto_front(tried: pd.DataFrame) -> pd.DataFrame:
    """The maps no other beats in both size and -J (smaller is better in both)."""
    if tried.empty:
        return tried
    t = tried.sort_values(["size_bits", "minus_J"]).reset_index(drop=True)
    keep, best = [], np.inf
    for i, r in t.iterrows():
        if r["minus_J"] < best:
            keep.append(i)
            best = r["minus_J"]
    return t.loc[keep].reset_index(drop=True)


def load_solved(vi_path):
    """(mdp, V, policy, grid shape, attrs) of a value-iteration store with its mdp.zarr
    beside it (the puddle world's or any task's)."""
    vi_path = Path(vi_path)
    mdp_path = vi_path.parent / "mdp.zarr"
    if not mdp_path.is_dir():
        raise ValueError(f"{vi_path}: the map search needs the MDP beside it ({mdp_path})")
    attrs = store.read_attrs(vi_path)
    if attrs.get("kind") not in ("value_iteration", "task_value_iteration"):
        raise ValueError(f"{vi_path}: a store of kind {attrs.get('kind')!r}, not a value "
                         f"iteration")
    mdp = load_mdp(mdp_path)
    V = store.read_array(vi_path, "V")
    policy = store.read_array(vi_path, "policy").astype(np.int64)
    if "n" in attrs and attrs.get("task") == "puddle":
        shape = (int(attrs["n"]), int(attrs["n"]))
    else:
        shape = tuple(len(a["edges"]) - 1 for a in attrs["grid"]["axes"])
    return mdp, V, policy, shape, attrs


def fanout_as_sparse(mdp):
    """A fan-out MDP (the Acrobot's, Sec. 5.3.1) as a ``SparseMDP`` over the same states: a
    successor that leaves the velocity range ends in the absorbing failure state worth
    ``failure_value``, so its share k/K moves into the reward (r + k/K failure_value) and
    into ``dropped``, the mass that leaves the grid."""
    from ..mdp import SparseMDP

    N, M, K = mdp.succ.shape
    inside = mdp.succ >= 0
    count = inside.sum(axis=2)
    indptr = np.concatenate([[0], np.cumsum(count.ravel())]).astype(np.int64)
    succ = mdp.succ[inside].astype(np.int32)
    prob = np.full(succ.size, 1.0 / K)
    lost = (K - count) / K
    reward = np.asarray(mdp.reward, dtype=np.float64)[None, :] + lost * mdp.failure_value
    return SparseMDP(N, M, indptr, succ, prob, reward, np.asarray(mdp.terminal, bool),
                     np.asarray(mdp.terminal_value, dtype=np.float64) * np.ones(N), lost)


def load_store(vi_path, model_options=None):
    """(mdp, V, policy, grid shape, attrs) of a solved store: the puddle world's or a task's
    (``load_solved``), the Acrobot's (its fan-out transitions as rows), or going to
    ball's (a ``FactoredModel`` for mdp, V None: its tables.zarr beside vi.zarr;
    ``model_options``: its VQ maps' options)."""
    vi_path = Path(vi_path)
    attrs = store.read_attrs(vi_path)
    if attrs.get("task") == "ball":
        model = FactoredModel.from_store(vi_path.parent / "tables.zarr", vi_path,
                                         **(model_options or {}))
        return model, None, model.policy, model.grid.shape, attrs
    if attrs.get("task") == "acrobot":
        from . import acrobot

        grid = acrobot.grid_from(attrs["grid"])
        mdp = fanout_as_sparse(acrobot.load_mdp(vi_path.parent / "mdp.zarr"))
        return (mdp, store.read_array(vi_path, "V"),
                store.read_array(vi_path, "policy").astype(np.int64), grid.shape, attrs)
    return load_solved(vi_path)


class FactoredModel:
    """Going to ball's store (Sec. 6.2) for the search: its factored operator (tables.zarr,
    ``mdp.factored``) under the value iteration's off-field reading, the uncompressed map and
    its state-value distortion as ``ball_vq`` builds them (zero off the field where the
    reading says so).

    -J is the mean cost to go [steps] of a map's policy (``factored.policy_costs``, exact
    policy evaluation in floating point) over the cells a simulated trial may start in: not
    final, the ball on the field at some corner of the cell (the simulator's "cells" starts),
    and not saturated under the uncompressed map (no map does better there: value iteration's
    costs are the least). A map that saturates such a cell (an action not allowed there, or a
    loop that never ends) strands it and scores inf.

    Where the reading gives no distortion to the states whose ball is off the field, they
    keep the uncompressed map's costs in every map's evaluation: no trial reaches them (the
    ball stays on the field), only Eq. 6.11's product of a pose and a ball factor does, and
    an action there costs a map nothing in the distortion, so it costs nothing in -J either.
    (Evaluated with them, the coarse grid's VQ maps and trees scored -J 147-165 against the
    uncompressed map's 94.8 on actions no trial ever takes.)

    Its VQ maps are ``ball_vq``'s: PNN of the distortion with free vectors aside, in
    ``n_parts`` partitions along theta (Eq. 6.13), over Eq. 6.14's blockings
    (``ball_blockings.blockings`` with ``min_elements`` .. ``max_elements`` per vector); DLVQ
    is each sub-map double-layered. The rows are never formed, so neither VQ value iteration
    nor visit weights apply (the kinds vq_vi and kdtree_vi are left out, the k-d tree is
    pruned on the unweighted distortion)."""

    THETA = 1e-6  # [steps], largest change of the last policy-evaluation sweep

    def __init__(self, grid, op, costs, policy, off_field, n_parts: int = 3,
                 min_elements: int = 20, max_elements: int = 200):
        from ..mdp import factored as fm
        from ..tasks import ball as tb
        from .ball_vq import distortion

        self._fm = fm
        self.grid, self.op = grid, op
        self.policy = np.asarray(policy, dtype=np.int64)
        zero = off_field.test if off_field.zero_distortion else None
        self.distortion = distortion(grid, op, costs, self.policy, zero)
        self.n_actions, self.n_states = self.op.n_actions, self.op.n_states
        self.terminal = self.op.terminal
        self.n_parts, self.min_elements, self.max_elements = n_parts, min_elements, max_elements
        self.saturated = fm.SATURATED * fm.COST_UNIT
        self.plain_costs = fm.policy_costs(self.op, self.policy, theta=self.THETA).costs
        self.held = (tb.off_field_mask(grid, off_field.test) if off_field.zero_distortion
                     else np.zeros(self.n_states, dtype=bool))
        self.live = (~self.terminal & ~tb.off_field_mask(self.grid, "corners")
                     & (self.plain_costs < self.saturated) & ~self.held)
        self._pnn = {}

    @classmethod
    def from_store(cls, tables_path, vi_path, **options) -> FactoredModel:
        """The model of a ball store: its tables and value iteration (``options``: n_parts,
        min_elements, max_elements)."""
        from .. import store
        from .ball import load_operator, load_policy, off_field_of

        off = off_field_of(vi_path)
        grid, op = load_operator(tables_path, off)
        return cls(grid, op, store.read_array(vi_path, "costs"), load_policy(vi_path)[1], off,
                   **options)

    def minus_J(self, policy) -> float:
        c = self._fm.policy_costs(self.op, policy, theta=self.THETA, C0=self.plain_costs,
                                  held=self.held).costs[self.live]
        return float("inf") if np.any(c >= self.saturated) else float(c.mean())

    def blockings(self, top: int | None):
        """Eq. 6.14's blockings, lowest mean normalised entropy (Eq. 4.4) over the parts
        first; the ``top`` first (all: None)."""
        from ..tasks.ball_blockings import blockings
        from ..vq.entropy import normalised_entropy

        part = Partition.even(self.grid.shape, 2, self.n_parts)
        rows = []
        for w in blockings(self.grid, self.n_parts, self.min_elements, self.max_elements):
            h = [normalised_entropy(self.policy[part.states(j)], Blocking(part.part_shape(j), w),
                                    self.n_actions) for j in range(self.n_parts)]
            rows.append((float(np.nanmean(h)) if np.isfinite(h).any() else np.inf, w))
        rows.sort(key=lambda r: (r[0], int(np.prod(r[1]))))
        return [w for _, w in rows[:top]]

    def n_vectors(self, widths) -> int:
        return Blocking(Partition.even(self.grid.shape, 2, self.n_parts).part_shape(0),
                        tuple(widths)).n_vectors

    def vq_map(self, widths, n_codewords: int, stops, layered: bool = False):
        """``ball_vq``'s partitioned VQ map (one PNN run per blocking for every N_c of
        ``stops``); ``layered``: its DLVQ map."""
        from .ball_vq import partitioned_map, partitioned_pnn

        key = tuple(widths)
        if key not in self._pnn:
            self._pnn[key] = partitioned_pnn(self.distortion, self.policy, self.grid.shape,
                                             key, self.n_parts, stops, self.n_actions)[:2]
        part, per_part = self._pnn[key]
        vq = partitioned_map(part, per_part, int(n_codewords), self.n_actions)
        if layered:
            return PartitionedMap(part, [multilayer.layered_vqmap(s, 2) for s in vq.submaps])
        return vq


def simulator_check(attrs, max_time: float = 60.0, n_trials: int = 1000,
                    max_steps: int = 100, seed: int = 0):
    """The task's own simulator for a map's policy, where the project has one for the store:
    a function of the policy giving a dict with its ``quality`` in the units of -J.

    - The Acrobot: the swing-up from Sec. 5.3.4's starts (``sim.acrobot.evaluate``); quality
      is the mean time to the height over every start, a run that fails or is still going at
      ``max_time`` counted as ``max_time`` (its least time).
    - Going to ball: ``n_trials`` trials (``sim.ball.run``) from the "cells" starts (Sec.
      6.2.4's Step 1; the same starts for every map), ``max_steps`` actions at most; quality
      is the mean number of steps, a failed trial counted as ``max_steps``; the success
      rate and the successes' mean steps beside."""
    task = attrs.get("task")
    if task == "ball":
        from ..sim import ball as sim_ball
        from ..tasks import ball as tb

        grid = tb.BallGrid.from_dict(attrs["grid"])
        terminal = tb.terminal_mask(grid)
        starts = sim_ball.random_starts(grid, n_trials, "cells", seed, terminal)

        def run_ball(policy):
            tr = sim_ball.run(np.asarray(policy), grid, starts, max_steps, terminal=terminal)
            return {"n_trials": int(n_trials), "max_steps": int(max_steps),
                    "success_rate": tr.success_rate, "mean_steps": tr.mean_steps,
                    "quality": float(np.where(tr.success, tr.steps, max_steps).mean())}

        return run_ball
    if task != "acrobot":
        return None
    from ..sim import acrobot as sim_acrobot
    from . import acrobot

    grid = acrobot.grid_from(attrs["grid"])

    def run(policy):
        ev = sim_acrobot.evaluate(grid, np.asarray(policy), max_time=max_time)
        out = ev.summary()
        ok = ev.status == sim_acrobot.SUCCESS
        out["quality"] = float(np.where(ok, ev.times_s, max_time).mean())
        return out

    return run


@dataclass
class Candidate:
    kind: str
    params: str
    size_bits: int
    build: object            # () -> map with to_policy()
    lost: object = None      # () -> the value its map loses (Eq. 3.28) before it is built
    minus_J: float | None = None
    map: object = None
    simulated: dict | None = None


class Kinds:
    """The candidates of every kind for one solved map: ``getattr(kinds, kind)()`` is the
    list of a kind's ``Candidate`` (``KINDS``), each built lazily and cached.
    ``occupancy``: the visits that weight the k-d trees' distortion (default: counted on the
    model where its rows are at hand, ``kdtree.occupancy``)."""

    def __init__(self, mdp, V, policy, shape, n_codewords=DEFAULT_N_CODEWORDS,
                 leaf_counts=DEFAULT_LEAF_COUNTS, top_blockings=4, n_parts=(2, 4),
                 lloyd_max_iterations=50, vqvi_sweeps=20, full=False, max_vectors=4096,
                 occupancy=None):
        self.occupancy = occupancy
        self.mdp, self.V, self.policy, self.shape = mdp, V, policy, tuple(shape)
        self.M = mdp.n_actions
        self.factored = isinstance(mdp, FactoredModel)
        self.d = (mdp.distortion if self.factored else
                  vqd.distortion_table("state_value", mdp, V, policy))
        self.n_codewords, self.leaf_counts = n_codewords, leaf_counts
        self.lloyd_max_iterations, self.vqvi_sweeps = lloyd_max_iterations, vqvi_sweeps
        if self.factored:   # the ball's own blockings, in the partitions of Eq. 6.13
            self.ball_blockings = mdp.blockings(None if full else top_blockings)
        ranked = ranked_blockings(policy, self.shape, self.M, max_vectors)
        self.blockings = [Blocking(self.shape, tuple(w)) for w in
                          (ranked["widths"] if full else ranked["widths"].head(top_blockings))]
        self.n_parts, self.full = n_parts, full
        self._vq = {}

    def _pnn(self, d, blocking, key):
        """One PNN run per table for every N_c of the grid (each is a stop of the same
        merge sequence): (table, {N_c: clustering})."""
        if key not in self._vq:
            table = vqd.blocked(d, blocking)
            self._vq[key] = table, pnn(table, self._grid(blocking))
        return self._vq[key]

    def _vqmap(self, blocking, c):
        key = (blocking.widths, c)
        if key not in self._vq:
            table, starts = self._pnn(self.d, blocking, ("pnn", blocking.widths))
            refined = lloyd(table, starts[c].codebook, max_iterations=self.lloyd_max_iterations)
            self._vq[key] = VQMap.from_clustering(refined.clustering, blocking, self.M)
        return self._vq[key]

    def _vq_vi(self, blocking, c):
        key = ("vi", blocking.widths, c)
        if key not in self._vq:
            self._vq[key] = vq_value_iteration(self.mdp, self._vqmap(blocking, c), V0=self.V,
                                               method="monotone",
                                               max_sweeps=self.vqvi_sweeps).vqmap
        return self._vq[key]

    def plain(self):
        m = StateActionMap(self.policy, self.M)
        return [Candidate("plain", "", m.size_bits, lambda: m)]

    def _grid(self, blocking):
        return [int(c) for c in self.n_codewords if int(c) <= blocking.n_vectors]

    def _ball_vq(self, kind):
        from ..tasks.ball_blockings import blocking_name

        n = self.mdp.n_parts
        stops = sorted({int(c) for c in self.n_codewords})
        return [Candidate(kind, f"{blocking_name(w)} x{n} N_c={c}", -1,
                          lambda w=w, c=c: self.mdp.vq_map(
                              w, c, [k for k in stops if k <= self.mdp.n_vectors(w)],
                              layered=kind == "dlvq"))
                for w in self.ball_blockings for c in stops if c <= self.mdp.n_vectors(w)]

    def vq(self):
        if self.factored:
            return self._ball_vq("vq")
        return [Candidate("vq", f"{'-'.join(map(str, b.widths))} N_c={c}",
                          vq_size_bits(b, c, self.M),
                          lambda b=b, c=c: self._vqmap(b, c),
                          lambda b=b, c=c: self._pnn_lost(b, c))
                for b in self.blockings for c in self._grid(b)]

    def _pnn_lost(self, blocking, c):
        """The value PNN's map of N_c = c loses (Eq. 3.28): Lloyd only lowers it."""
        return float(self._pnn(self.d, blocking, ("pnn", blocking.widths))[1][c].total)

    def value_lost(self, c: Candidate) -> float:
        """The value a candidate's map loses (Eq. 3.28, its summed distortion), the cheap
        ranking of budget mode; before a VQ map is built, its PNN start's."""
        if c.map is None and c.lost is not None:
            return c.lost()
        if c.map is None:
            c.map = c.build()
        pol = policy_of(c.map)
        return float(self.d[np.arange(pol.size), pol].sum())

    def vq_vi(self):
        if self.factored:
            return []
        return [Candidate("vq_vi", c.params, c.size_bits,
                          lambda b=b, k=k: self._vq_vi(b, k), c.lost)
                for c, (b, k) in zip(self.vq(), [(b, k) for b in self.blockings
                                                 for k in self._grid(b)])]

    def dlvq(self):
        """Sized once built (Eq. 4.11 depends on the codebook); built lazily by ``search``.
        On the ball (no VQ value iteration): each VQ map's sub-maps double-layered."""
        if self.factored:
            return self._ball_vq("dlvq")
        return [Candidate("dlvq", c.params, -1,
                          lambda b=b, k=k: multilayer.layered_vqmap(self._vq_vi(b, k), 2))
                for c, (b, k) in zip(self.vq(), [(b, k) for b in self.blockings
                                                 for k in self._grid(b)])]

    def partitioned(self):
        out = []
        for axis in range(len(self.shape)):
            for p in self.n_parts:
                if self.shape[axis] % p or p < 2:
                    continue
                part = Partition.even(self.shape, axis, p)
                sub = part.part_shape(0)
                widths = next((b.widths for b in self.blockings
                               if all(s % w == 0 for s, w in zip(sub, b.widths))
                               and Blocking(sub, b.widths).n_vectors >= 2), None)
                if widths is None:
                    continue
                nv = Blocking(sub, widths).n_vectors
                for c in self.n_codewords:
                    if int(c) > nv:
                        continue
                    # Eq. 4.14: the slabs' VQ sizes (Eq. 3.18), known before any is built
                    size = sum(vq_size_bits(Blocking(part.part_shape(j), widths), int(c), self.M)
                               for j in range(part.n_parts))
                    out.append(Candidate(
                        "partitioned", f"axis {axis} x{p} {'-'.join(map(str, widths))} N_c={c}",
                        size, lambda part=part, widths=widths, c=int(c): self._partitioned(
                            part, widths, c)))
        return out

    def _partitioned(self, part, widths, c):
        subs = []
        for j in range(part.n_parts):
            states = part.states(j)
            b = Blocking(part.part_shape(j), widths)
            table, starts = self._pnn(self.d[states], b, ("pnn", part.axis, part.n_parts, j,
                                                          widths))
            refined = lloyd(table, starts[c].codebook, max_iterations=self.lloyd_max_iterations)
            subs.append(VQMap.from_clustering(refined.clustering, b, self.M))
        return PartitionedMap(part, subs)

    def cart(self):
        w = kdtree.regret_weights(self.d)
        if not np.any(w > 0):
            w = None
        return [Candidate("cart", f"{k} leaves", -1,
                          lambda k=k: kdtree.cart(self.policy, self.shape, self.M, w, k))
                for k in self.leaf_counts if k <= self.policy.size]

    def _grown(self):
        if "grown" not in self._vq:
            # the visits weight the distortion where the model's rows are at hand
            rows = not self.factored and (hasattr(self.mdp, "indptr")
                                          or self.mdp.n_states <= OCCUPANCY_LIMIT)
            rho = self.occupancy
            if rho is None and rows:
                rho = kdtree.occupancy(self.mdp, self.policy)
            self._vq["grown"] = kdtree.grow(self.d, self.shape, self.policy, occupancy=rho)
        return self._vq["grown"]

    def _leaf_counts(self):
        g = self._grown()
        return [k for k in self.leaf_counts if k < g.full_leaves] + [g.full_leaves]

    def kdtree(self):
        return [Candidate("kdtree", f"{k} leaves", -1, lambda k=k: self._grown().tree(k))
                for k in self._leaf_counts()]

    def kdtree_vi(self):
        if self.factored:
            return []
        return [Candidate("kdtree_vi", f"{k} leaves", -1,
                          lambda k=k: self._grown().value_iterated(self.mdp, k, V0=self.V,
                                                                   max_sweeps=self.vqvi_sweeps))
                for k in self._leaf_counts()]


def policy_of(samap) -> np.ndarray:
    """The action of every state of any kind of map (a DLVQ table reads by ``lookup``)."""
    if hasattr(samap, "to_policy"):
        return np.asarray(samap.to_policy(), dtype=np.int64)
    return np.asarray(samap.lookup(np.arange(int(np.prod(samap.shape)))), dtype=np.int64)


def _meets(row_minus_J, threshold):
    return row_minus_J <= threshold + 1e-9


def search(mdp, V, policy, shape, budget: int | None = None, max_loss: float | None = None,
           target_return: float | None = None, kinds=KINDS, n_codewords=DEFAULT_N_CODEWORDS,
           leaf_counts=DEFAULT_LEAF_COUNTS, top_blockings: int = 4, n_parts=(2, 4),
           refine: int = 3, lloyd_max_iterations: int = 50, vqvi_sweeps: int = 20,
           full: bool = False, check=None) -> dict:
    """The answer of budget mode (``budget``) or quality mode (``max_loss`` or
    ``target_return``); see the module's docstring. ``check`` (quality mode): the task's
    simulator (``simulator_check``); a map that meets the target on the model must then meet
    it in the simulator too -- loss against the plain map's simulated quality, or the return
    -- else the scan goes on to the next larger map of its kind."""
    modes = [m for m in (budget, max_loss, target_return) if m is not None]
    if len(modes) != 1:
        raise ValueError("give exactly one of budget, max_loss, target_return")
    unknown = set(kinds) - set(KINDS)
    if unknown:
        raise ValueError(f"unknown map kinds {sorted(unknown)}; known: {list(KINDS)}")
    t0 = time.perf_counter()
    policy = np.asarray(policy, dtype=np.int64)
    evaluate = mdp.minus_J if isinstance(mdp, FactoredModel) else (lambda p: minus_J(mdp, p))
    plain_minus_J = evaluate(policy)
    threshold = None
    if max_loss is not None:
        threshold = plain_minus_J + float(max_loss)
    elif target_return is not None:
        threshold = -float(target_return)
    sim_threshold, plain_sim = None, None
    if check is not None and threshold is not None:
        plain_sim = check(policy)
        sim_threshold = (plain_sim["quality"] + float(max_loss) if max_loss is not None
                         else -float(target_return))
    gen = Kinds(mdp, V, policy, shape, n_codewords, leaf_counts, top_blockings, n_parts,
                 lloyd_max_iterations, vqvi_sweeps, full)
    rows, best, inapplicable = [], {}, []
    evaluations = 0
    known, simulated = {}, {}          # by policy: a DLVQ map acts as its VQ map, kinds agree

    def quality(pol):
        nonlocal evaluations
        key = hashlib.sha1(np.ascontiguousarray(pol, dtype=np.int16).tobytes()).digest()
        if key not in known:
            known[key] = evaluate(pol)
            evaluations += 1
        return key, known[key]
    for kind in kinds:
        cands = getattr(gen, kind)()
        if not cands:
            inapplicable.append(kind)         # e.g. VQ value iteration on the ball's model
        for c in cands:                       # sizes known only once built
            if c.size_bits < 0:
                c.map = c.build()
                c.size_bits = int(c.map.size_bits)
        cands.sort(key=lambda c: (c.size_bits, c.params))
        if budget is not None:
            fit = [c for c in cands if c.size_bits <= budget]
            # the refine that lose least value (Eq. 3.28), the larger first on ties: the
            # largest that fit come from whichever blocking has the most vectors
            todo = fit if full else sorted(fit, key=lambda c: (gen.value_lost(c),
                                                               -c.size_bits))[: int(refine)]
        else:
            todo = cands
        for c in todo:
            if c.map is None:
                c.map = c.build()
            pol = policy_of(c.map)
            key, c.minus_J = quality(pol)
            row = {"kind": kind, "params": c.params, "size_bits": c.size_bits,
                   "minus_J": c.minus_J}
            rows.append(row)
            meets = threshold is not None and _meets(c.minus_J, threshold)
            if meets and sim_threshold is not None:
                if key not in simulated:
                    simulated[key] = check(pol)
                c.simulated = simulated[key]
                row["simulated"] = c.simulated["quality"]
                meets = _meets(c.simulated["quality"], sim_threshold)
            if meets:
                if kind not in best or c.size_bits < best[kind].size_bits:
                    best[kind] = c
                if not full:
                    break                     # the first in size order is the smallest
            elif budget is not None:
                if kind not in best or c.minus_J < best[kind].minus_J or (
                        c.minus_J == best[kind].minus_J and c.size_bits < best[kind].size_bits):
                    best[kind] = c
        log.info("%s: %d candidates, best %s", kind, len(cands),
                 None if kind not in best else (best[kind].size_bits, best[kind].minus_J))
    tried = pd.DataFrame(rows)
    if tried.empty:
        tried = pd.DataFrame(columns=["kind", "params", "size_bits", "minus_J"])
    if threshold is not None:
        order = sorted(best.values(), key=lambda c: (c.size_bits, c.minus_J))
    else:
        order = sorted(best.values(), key=lambda c: (c.minus_J, c.size_bits))
    chosen = order[0] if order else None

    def row(c):
        out = {"kind": c.kind, "params": c.params, "size_bits": int(c.size_bits),
               "minus_J": float(c.minus_J)}
        if c.simulated is not None:
            out["simulated"] = c.simulated
        return out

    fronts = pd.concat([pareto_front(g).assign(kind=k) for k, g in tried.groupby("kind")],
                       ignore_index=True) if len(tried) else tried
    return {"chosen": None if chosen is None else row(chosen),
            "map": None if chosen is None else chosen.map,
            "runners_up": {c.kind: row(c) for c in order[1:]},
            "missing": [k for k in kinds if k not in best and k not in inapplicable],
            "nearest_misses": nearest_misses(tried, [k for k in kinds if k not in best]),
            "not_applicable": inapplicable,
            "mode": ("budget" if budget is not None else
                     "max_loss" if max_loss is not None else "target_return"),
            "limit": budget if budget is not None else (max_loss if max_loss is not None
                                                        else target_return),
            "threshold_minus_J": threshold, "plain_minus_J": plain_minus_J,
            "simulated_threshold": sim_threshold, "plain_simulated": plain_sim,
            "plain_size_bits": StateActionMap(policy, mdp.n_actions).size_bits,
            "tried": tried, "fronts": fronts,
            "cost": {"evaluations": evaluations, "seconds": round(time.perf_counter() - t0, 3),
                     "blockings_searched": len(gen.blockings)}}


def nearest_misses(tried: pd.DataFrame, kinds) -> dict:
    """Per kind that meets nothing, its evaluated map of least -J (the least simulated
    quality among those run in the simulator, where any was): how near the kind came."""
    out = {}
    for kind in kinds:
        t = tried[tried["kind"] == kind]
        if t.empty:
            continue
        if "simulated" in t and t["simulated"].notna().any():
            t = t[t["simulated"].notna()]
            r = t.loc[t["simulated"].idxmin()]
        else:
            r = t.loc[t["minus_J"].idxmin()]
        out[kind] = {k: (v.item() if hasattr(v, "item") else v) for k, v in r.items()
                     if not (isinstance(v, float) and np.isnan(v))}
    return out


def compress(vi_path, out_dir, model_options=None, **kwargs) -> dict:
    """``vqmdp compress`` over every kind: answer.json, tried.csv, fronts.csv, fronts.png, the
    chosen map's store (chosen.zarr: its bit string and policy) and its C export (c/)."""
    from ..plots.mapsearch import size_quality

    mdp, V, policy, shape, attrs = load_store(vi_path, model_options)
    if "check" not in kwargs and kwargs.get("budget") is None:
        kwargs["check"] = simulator_check(attrs)
    res = search(mdp, V, policy, shape, **kwargs)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    res["tried"].to_csv(out / "tried.csv", index=False, float_format="%.6g")
    res["fronts"].to_csv(out / "fronts.csv", index=False, float_format="%.6g")
    answer = {k: res[k] for k in ("mode", "limit", "threshold_minus_J", "plain_minus_J",
                                  "simulated_threshold", "plain_simulated", "plain_size_bits",
                                  "chosen", "runners_up", "missing", "nearest_misses",
                                  "not_applicable", "cost")}
    answer["store"] = str(vi_path)
    if res["map"] is not None:
        write_map(out / "chosen.zarr", res["map"], res["chosen"], attrs)
        answer["c_export"] = export_chosen(vi_path, res["map"], res["chosen"], out / "c")
    (out / "answer.json").write_text(json.dumps(answer, indent=1, default=float))
    size_quality(res, out / "fronts.png", f"{attrs.get('task', '?')}: {describe(res)}")
    return answer


def describe(res) -> str:
    if res["mode"] == "budget":
        return f"best map under {int(res['limit']):,} bit"
    if res["mode"] == "max_loss":
        return f"smallest map with -J <= {res['threshold_minus_J']:.4g} (loss {res['limit']:g})"
    return f"smallest map with return >= {res['limit']:g}"


def export_chosen(vi_path, samap, row, out_dir) -> dict:
    """The chosen map as C99 (``vqmdp.export``: chosen.h, chosen.c) with the store's own
    quantiser; its data and table bytes."""
    from .. import export
    from .export_store import load_map

    _, quantiser, description, names = load_map(vi_path)
    exp = export.export_c(samap, quantiser, out_dir, "chosen",
                          f"{row['kind']} {row['params']} from {description}", names)
    return {"header": str(exp.header), "source": str(exp.source), "data_bytes": exp.data_bytes,
            "table_bytes": exp.table_bytes}


def write_map(path, samap, row, attrs) -> None:
    """The chosen map's bits (``export.map_bits``) and its kind, for ``vqmdp export``."""
    from ..export import map_bits

    bits = map_bits(samap)
    store.write_store(path, {"bits": np.packbits(bits), "policy": policy_of(samap).astype(
        np.int16)}, store.provenance(__name__, kind="mapsearch_map", map_kind=row["kind"],
                                     params=row["params"], size_bits=int(row["size_bits"]),
                                     minus_J=float(row["minus_J"]),
                                     **{k: attrs[k] for k in ("task", "grid", "n") if k in attrs}))


def run_job(vi_path, png_path, loss, model_options=None) -> dict:
    """A workflow job: quality mode with ``loss`` into the folder of ``png_path``
    (``model_options``: a ball store's, ``FactoredModel``)."""
    return compress(vi_path, Path(png_path).parent, model_options, max_loss=float(loss))
