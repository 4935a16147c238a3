"""The adaptive map kind on the puddle world: k-d tree maps pruned for the state-value
distortion weighted by the map's visits (``vqmdp.kdtree.grow``), at the leaf counts the CART peer uses, each run from the
maps' 10^6 starts, so that ``peers_smallest.csv`` sets them beside CART, k-means and zstd."""
from __future__ import annotations

import json
import logging

import numpy as np
from ..lazy import pandas as pd

from .. import kdtree, store
from ..checkpoint import fingerprint, resumable_steps
from ..sim import puddle as sim
from .puddle import load_solution

log = logging.getLogger(__name__)

SCREEN_FACTOR = 10       # the screen runs from (starts_per_axis / 10)^2 starts (10^4 of 10^6)
SCREEN_STEPS = 5.0       # ... and a tree whose screened -J is within 5 steps of the map's
                         # is run from every start (the targets lie within 5 steps)


def _distortion(dist_path) -> tuple[int, np.ndarray]:
    """d(s, a) as (N, M) in Eq. 2.16 order from a horizontal-blocking distortion store."""
    attrs = store.read_attrs(dist_path)
    n = int(attrs["n"])
    if attrs["blocking"]["widths"] != [1, n]:
        raise ValueError(f"{dist_path}: need the horizontal blocking (1, {n})")
    d = store.read_array(dist_path, "distortion")
    return n, d.reshape(n * n, d.shape[-1])


def visits(policy, n: int, starts_per_axis: int, seed: int, max_steps: int) -> np.ndarray:
    """Expected visits of each cell per run of the map from a uniform start, counted by the
    simulator (the model's rows of a 400^2 map do not fit in memory) from its own starts:
    (starts_per_axis / 4)^2 of them and seed + 1, so not the runs that score the trees."""
    k = max(10, starts_per_axis // 4)
    counts = sim.visit_counts(policy, n, sim.start_points(k), seed=seed + 1,
                              max_steps=max_steps, cells_per_axis=n)
    return counts / k ** 2 + 1.0 / (n * n)


def kdtree_maps(vi_path, dist_path, path, csv_path, leaf_counts, starts_per_axis: int,
                seed: int, max_steps: int, code: str = "") -> pd.DataFrame:
    """One full tree and its pruning sequence; the tree of each leaf count coded and run."""
    n, _, policy, _ = load_solution(vi_path)
    dn, d = _distortion(dist_path)
    if dn != n:
        raise ValueError(f"{dist_path} is for {dn}^2, {vi_path} for {n}^2")
    M = d.shape[1]
    counts = sorted({int(k) for k in leaf_counts})
    grown = kdtree.grow(d, (n, n), policy, occupancy=visits(policy, n, starts_per_axis, seed,
                                                            max_steps))
    counts = [k for k in counts if k <= grown.full_leaves] or [grown.full_leaves]
    starts = sim.start_points(starts_per_axis)
    screen = sim.start_points(max(10, starts_per_axis // SCREEN_FACTOR))
    plain = sim.evaluate(policy, n, starts, seed=seed, max_steps=max_steps).summary()

    def compute(k):
        t = grown.tree(k)
        pol = t.to_policy()
        # a tree far from the map (small ones that trap agents until the step cap) is run
        # from the screen's starts only: its -J is far beyond any target either way
        ev = sim.evaluate(pol, n, screen, seed=seed, max_steps=max_steps).summary()
        if ev["minus_J_steps"] <= plain["minus_J_steps"] + SCREEN_STEPS:
            ev = sim.evaluate(pol, n, starts, seed=seed, max_steps=max_steps).summary()
        log.info("N=%d^2 k-d tree of %d leaves: %d nodes, %d bit, -J %.3f", n, k, t.n_nodes,
                 t.size_bits, ev["minus_J_steps"])
        row = {"kind": "kdtree", "N": n * n, "parameter": k, "size_bits": t.size_bits,
               "random_access": True, "n_nodes": t.n_nodes, "n_leaves": t.n_leaves,
               "distortion": float(d[np.arange(n * n), pol].sum()), **ev}
        return row, {f"kdtree_{k}_fields": np.column_stack([t.axis, t.cut, t.fields])}

    fp = fingerprint(vi=store.read_attrs(vi_path).get("created"), keys=counts,
                     starts=starts_per_axis, seed=seed, max_steps=max_steps, code=code)
    rows, arrays, ckpt = resumable_steps(path, fp, counts, compute)
    store.write_store(path, arrays, store.provenance(
        __name__, kind="kdtree_maps", task="puddle", n=n, n_actions=M, shape=[n, n],
        summary=json.loads(pd.DataFrame(rows).to_json(orient="records"))))
    ckpt.clear()
    df = pd.DataFrame(rows)
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


def load_kdtree(path, n_leaves: int) -> kdtree.KDTreeMap:
    attrs = store.read_attrs(path)
    f = store.read_array(path, f"kdtree_{int(n_leaves)}_fields")
    return kdtree.KDTreeMap(tuple(attrs["shape"]), attrs["n_actions"], f[:, 0], f[:, 1], f[:, 2:])
