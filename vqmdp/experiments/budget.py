"""Budget mode: the best VQ map of a solved task that fits in BITS (``vqmdp compress STORE
--budget BITS``).

Searched: blockings (every rectangular blocking of the stored grid with 2 ... ``max_vectors``
vectors and at least 2 elements, ranked by the normalised entropy of Eq. 4.4 -- the lowest
compress best, Sec. 4.2 -- and the ``top_blockings`` best kept), then per blocking the N_c of the grid nearest the
budget: the largest N_c whose VQ map (Eq. 3.18) or DLVQ map (Eq. 4.11, sized on the PNN map)
fits, and one grid step below it. These candidates are ranked by their PNN distortion (the
value lost, Eq. 3.28) and the ``refine`` best go on: Lloyd, VQ value iteration
(monotone, Fig. 4.5), sized as VQ and as DLVQ (the smaller that fits is the map's size), and
scored on the model: -J, minus the mean value of its own policy over the non-final cells
(exact policy evaluation; a map that strands cells scores -inf). The map returned is the
best -J that fits; the Pareto front of size against -J over every map tried is saved and
plotted. ``full=True`` is the grid search it is checked against: every blocking, every N_c.
Costs are counted as Lloyd runs and seconds.
"""
from __future__ import annotations

import itertools
import json
import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd

from .. import dp, store
from ..mdp.stored import load_mdp
from ..vq import distortion as vqd
from ..vq import entropy, multilayer
from ..vq.blocking import Blocking
from ..vq.lloyd import lloyd
from ..vq.pnn import pnn
from ..vq.vqmap import VQMap, vq_size_bits
from ..vq.vqvi import vq_value_iteration

log = logging.getLogger(__name__)

DEFAULT_N_CODEWORDS = (1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64, 96, 128, 192,
                       256)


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
    """Blockings with their mean (Eq. 4.3) and normalised (Eq. 4.4) entropy, lowest first."""
    rows = []
    for b in all_blockings(shape, max_vectors):
        rows.append({"widths": b.widths, "n_vectors": b.n_vectors, "n_elements": b.n_elements,
                     "mean_entropy": entropy.mean_entropy(policy, b, n_actions),
                     "normalised_entropy": entropy.normalised_entropy(policy, b, n_actions)})
    df = pd.DataFrame(rows)
    return df.sort_values(["normalised_entropy", "n_elements"], kind="stable").reset_index(
        drop=True)


def minus_J(mdp, policy) -> float:
    """-J of a map on the model: minus the mean of its values over the non-final cells."""
    V = dp.policy_evaluation(mdp, policy, method="direct", traps="inf").V
    live = ~mdp.terminal
    return float(-np.mean(V[live]))


class _Search:
    def __init__(self, mdp, V, policy, measure, lloyd_max_iterations, vqvi_sweeps, n_layers):
        self.mdp, self.V, self.policy = mdp, V, policy
        self.d = vqd.distortion_table(measure, mdp, V, policy)
        self.lloyd_max_iterations, self.vqvi_sweeps = lloyd_max_iterations, vqvi_sweeps
        self.n_layers = n_layers
        self.lloyd_runs, self.pnn_runs = 0, 0
        self.rows = []

    def pnn(self, blocking, grid):
        self.pnn_runs += 1
        table = vqd.blocked(self.d, blocking)
        return table, pnn(table, sorted(set(grid)))

    def candidate(self, blocking, table, start, c):
        self.lloyd_runs += 1
        M = self.mdp.n_actions
        refined = lloyd(table, start.codebook, max_iterations=self.lloyd_max_iterations)
        vqmap = VQMap.from_clustering(refined.clustering, blocking, M)
        if self.vqvi_sweeps:
            vqmap = vq_value_iteration(self.mdp, vqmap, V0=self.V, method="monotone",
                                       max_sweeps=self.vqvi_sweeps).vqmap
        dl = int(multilayer.layered_vqmap(vqmap, self.n_layers).size_bits)
        row = {"widths": "-".join(map(str, blocking.widths)), "n_codewords": c,
               "vq_size_bits": vqmap.size_bits, "dlvq_size_bits": dl,
               "size_bits": min(vqmap.size_bits, dl),
               "form": "dlvq" if dl < vqmap.size_bits else "vq",
               "minus_J": minus_J(self.mdp, vqmap.to_policy())}
        self.rows.append(row)
        return row, vqmap


def _fitting_codewords(search, blocking, grid, budget, table=None, start=None):
    """The N_c of ``grid`` to try for one blocking: the largest that fits as VQ or as DLVQ
    (DLVQ sized on the PNN map), and one grid step below it."""
    M = search.mdp.n_actions
    grid = [c for c in grid if c <= blocking.n_vectors]
    fits = [c for c in grid if vq_size_bits(blocking, c, M) <= budget]
    # DLVQ may fit a larger N_c than plain VQ: size the PNN maps above the VQ limit
    above = [c for c in grid if c not in fits]
    for c in above:
        vq = VQMap.from_clustering(start[c], blocking, M)
        if multilayer.layered_vqmap(vq, search.n_layers).size_bits <= budget:
            fits.append(c)
    fits = sorted(fits)
    return fits[-2:]


def search(mdp, V, policy, shape, budget: int, n_codewords=DEFAULT_N_CODEWORDS,
           top_blockings: int = 8, refine: int = 6, max_vectors: int = 4096,
           measure: str = "state_value", lloyd_max_iterations: int = 50,
           vqvi_sweeps: int = 20, n_layers: int = 2, full: bool = False) -> dict:
    """The best map under ``budget`` bits (see the module's docstring); ``full``: the grid
    search over every blocking and N_c instead."""
    t0 = time.perf_counter()
    ranked = ranked_blockings(policy, shape, mdp.n_actions, max_vectors)
    if not full:
        ranked = ranked[ranked["n_elements"] >= 2].reset_index(drop=True)
    chosen = ranked if full else ranked.head(int(top_blockings))
    s = _Search(mdp, V, policy, measure, lloyd_max_iterations, vqvi_sweeps, n_layers)
    # stage 1: PNN on every blocking kept, the N_c nearest the budget, ranked by PNN's
    # distortion (Eq. 3.28: the value the map loses, as the state-value measure counts it)
    pending = []
    for widths in chosen["widths"]:
        blocking = Blocking(tuple(shape), tuple(widths))
        grid = [int(c) for c in n_codewords if int(c) <= blocking.n_vectors]
        table, start = s.pnn(blocking, grid)
        cands = grid if full else _fitting_codewords(s, blocking, grid, budget, table, start)
        pending += [(start[c].total, blocking, table, start[c], c) for c in cands]
    if not full:
        pending = sorted(pending, key=lambda p: p[0])[: int(refine)]
    # stage 2: Lloyd, VQ value iteration and -J for the candidates left
    best, best_map = None, None
    for _, blocking, table, start, c in pending:
        row, vqmap = s.candidate(blocking, table, start, c)
        if row["size_bits"] <= budget and (
                best is None or row["minus_J"] < best["minus_J"]
                or (row["minus_J"] == best["minus_J"] and row["size_bits"] < best["size_bits"])):
            best, best_map = row, vqmap
    tried = pd.DataFrame(s.rows)
    front = pareto_front(tried)
    plain_bits = int(np.ceil(np.log2(max(mdp.n_actions, 2)))) * mdp.n_states
    return {"best": best, "map": best_map, "tried": tried, "front": front,
            "ranked": ranked, "budget_bits": int(budget), "plain_size_bits": plain_bits,
            "plain_minus_J": minus_J(mdp, policy),
            "cost": {"lloyd_runs": s.lloyd_runs, "pnn_runs": s.pnn_runs,
                     "seconds": round(time.perf_counter() - t0, 3),
                     "blockings_searched": int(len(chosen)),
                     "blockings_possible": int(len(ranked))}}


def within_one_grid_step(fast: dict, full: dict, grid=DEFAULT_N_CODEWORDS) -> bool:
    """The check of budget mode against the grid search: its map's -J is no worse than the
    best the full search found among maps that fit with N_c at most one grid step below the
    N_c of the full search's best map."""
    if full["best"] is None:
        return fast["best"] is None
    if fast["best"] is None:
        return False
    grid = sorted(int(c) for c in grid)
    c = int(full["best"]["n_codewords"])
    lower = grid[max(0, grid.index(c) - 1)] if c in grid else c
    t = full["tried"]
    ok = t[(t["size_bits"] <= full["budget_bits"]) & (t["n_codewords"] <= lower)]
    target = float(ok["minus_J"].min()) if len(ok) else float(full["best"]["minus_J"])
    return float(fast["best"]["minus_J"]) <= target + 1e-12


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
        raise ValueError(f"{vi_path}: budget mode needs the MDP beside it ({mdp_path})")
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


def compress_to_budget(vi_path, budget: int, out_dir, **kwargs) -> dict:
    """``vqmdp compress``: search, then write budget.json, tried.csv, pareto.csv, pareto.png
    and the chosen map (chosen.zarr: omega, codebook) into ``out_dir``."""
    from ..plots.task import pareto

    mdp, V, policy, shape, attrs = load_solved(vi_path)
    res = search(mdp, V, policy, shape, budget, **kwargs)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    res["tried"].to_csv(out / "tried.csv", index=False, float_format="%.6g")
    res["front"].to_csv(out / "pareto.csv", index=False, float_format="%.6g")
    ranked = res["ranked"].assign(widths=[ "-".join(map(str, w)) for w in res["ranked"]["widths"]])
    ranked.to_csv(out / "blockings.csv", index=False, float_format="%.6g")
    summary = {"store": str(vi_path), "budget_bits": res["budget_bits"],
               "plain_size_bits": res["plain_size_bits"], "plain_minus_J": res["plain_minus_J"],
               "best": res["best"], "cost": res["cost"]}
    if res["map"] is not None:
        vq = res["map"]
        store.write_store(out / "chosen.zarr", {
            "omega": vq.omega.astype(np.uint32), "codebook": vq.codebook.astype(np.uint8)},
            store.provenance(__name__, kind="budget_vqmap", blocking=vq.blocking.to_dict(),
                             n_actions=vq.n_actions, budget_bits=int(budget),
                             **{k: attrs[k] for k in ("task", "grid", "n") if k in attrs}))
    (out / "budget.json").write_text(json.dumps(summary, indent=1, default=float))
    pareto(res["front"], res["tried"], res["best"], int(budget), out / "pareto.png",
           f"{attrs.get('task', '?')}: maps under {int(budget):,} bit", score="minus_J")
    return summary
