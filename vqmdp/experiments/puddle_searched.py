"""The map search's kinds on the puddle world, run in the simulator: every candidate of
``mapsearch.Kinds`` for one map -- VQ maps over every blocking (n <= ``full_up_to``) or the
``top_blockings`` of least normalised entropy, at each N_c of the grid; the same after VQ value
iteration; DLVQ; partitioned VQ; our k-d trees after VQ value iteration -- so that
``peers_smallest.csv`` sets the smallest of each beside CART, k-means and zstd at every -J
target, each measured from the maps' 10^6 starts.

Screening, in order of size: each distinct policy runs from (starts_per_axis / 10)^2 starts
first, and from every start only if it may be on the size-quality front: its screened -J
within ``SCREEN_STEPS`` of the map's, and no smaller candidate (any of these kinds) screened
better by more than ``SCREEN_SIGMAS`` standard errors of the difference. The trees' visits
are the k-d tree rule's (``puddle_kdtree.visits``), so ``kdtree_vi`` of k leaves is that
rule's tree of k leaves with its leaves' actions re-chosen.
"""
from __future__ import annotations

import hashlib
import json
import logging

import numpy as np
import pandas as pd

from .. import store
from ..checkpoint import Checkpoint, fingerprint
from ..sim import puddle as sim
from . import mapsearch
from .puddle_kdtree import SCREEN_FACTOR, SCREEN_STEPS, visits

log = logging.getLogger(__name__)

KINDS = ("vq", "vq_vi", "dlvq", "partitioned", "kdtree_vi")
ROW_KIND = {"vq": "searched_vq", "vq_vi": "searched_vq_after_vi", "dlvq": "searched_dlvq",
            "partitioned": "partitioned_vq", "kdtree_vi": "kdtree_vi"}
VQVI_KINDS = ("vq_vi", "dlvq", "kdtree_vi")
SCREEN_SIGMAS = 3.0


def _digest(policy) -> str:
    return hashlib.sha1(np.ascontiguousarray(policy, dtype=np.int8).tobytes()).hexdigest()


def dominated(size, minus_J, stderr, sizes, minus_Js, stderrs, sigmas=SCREEN_SIGMAS) -> bool:
    """Whether a candidate of ``size`` screened at ``minus_J`` +- ``stderr`` is beaten by one
    of at most its size by more than ``sigmas`` standard errors of the difference."""
    sizes, minus_Js, stderrs = (np.asarray(a, dtype=np.float64) for a in (sizes, minus_Js,
                                                                          stderrs))
    ok = sizes <= size
    gap = minus_J - minus_Js[ok]
    return bool(np.any(gap > sigmas * np.sqrt(stderr ** 2 + stderrs[ok] ** 2)))


def searched_maps(vi_path, path, csv_path, screened_csv_path, n_codewords, leaf_counts,
                  lloyd_max_iterations: int, vqvi_sweeps: int, starts_per_axis: int, seed: int,
                  max_steps: int, vqvi_maps=None, top_blockings: int = 8,
                  full_up_to: int = 20, kinds=KINDS, code: str = "") -> pd.DataFrame:
    """Every candidate screened, the front's run from every start (see the module's
    docstring): ``csv_path`` the rows run from every start (the comparison's points),
    ``screened_csv_path`` every candidate with its screened -J; ``path`` the policies of the
    rows run from every start. The N_c grid is ``n_codewords`` (the k-means peer's) and the
    search's default grid together; the leaf counts are the CART peer's. The kinds made by
    VQ value iteration (vq_vi, dlvq, kdtree_vi) only on the maps of ``vqvi_maps`` (all:
    None), as the thesis's chain runs it."""
    mdp, V, policy, shape, attrs = mapsearch.load_solved(vi_path)
    n = int(shape[0])
    if vqvi_maps is not None and n not in {int(m) for m in vqvi_maps}:
        kinds = [k for k in kinds if k not in VQVI_KINDS]
    full = n <= int(full_up_to)
    rho = visits(policy, n, starts_per_axis, seed, max_steps)
    grid = sorted({int(c) for c in (*n_codewords, *mapsearch.DEFAULT_N_CODEWORDS)})
    gen = mapsearch.Kinds(mdp, V, policy, shape, n_codewords=grid,
                          leaf_counts=sorted({int(k) for k in leaf_counts}),
                          top_blockings=int(top_blockings), full=full,
                          lloyd_max_iterations=int(lloyd_max_iterations),
                          vqvi_sweeps=int(vqvi_sweeps), occupancy=rho)
    cands = []
    for kind in kinds:
        for c in getattr(gen, kind)():
            if c.size_bits < 0:           # sizes known only once built (DLVQ, trees, slabs)
                c.map = c.build()
                c.size_bits = int(c.map.size_bits)
            cands.append(c)
    cands.sort(key=lambda c: (c.size_bits, c.kind, c.params))
    starts = sim.start_points(starts_per_axis)
    screen = sim.start_points(max(10, starts_per_axis // SCREEN_FACTOR))
    plain = sim.evaluate(policy, n, screen, seed=seed, max_steps=max_steps).summary()

    fp = fingerprint(vi=attrs.get("created"), keys=[[c.kind, c.params] for c in cands],
                     starts=starts_per_axis, seed=seed, max_steps=max_steps, code=code)
    ckpt = Checkpoint(path, fp, every_seconds=60)
    saved = ckpt.load()
    arrays, rows = ({}, []) if saved is None else (dict(saved[0]), list(saved[1]["rows"]))
    if rows:
        log.info("resuming with %d of %d candidates done", len(rows), len(cands))
    runs = {}                             # policy digest -> (screened, full) summaries
    for r in rows:
        runs[r["digest"]] = (r["screen"], r.get("full"))
    for c in cands[len(rows):]:
        if c.map is None:
            c.map = c.build()
        pol = mapsearch.policy_of(c.map)
        key = _digest(pol)
        if key not in runs:
            runs[key] = (sim.evaluate(pol, n, screen, seed=seed, max_steps=max_steps).summary(),
                         None)
        scr, ev = runs[key]
        near = scr["minus_J_steps"] <= plain["minus_J_steps"] + SCREEN_STEPS
        front = near and not dominated(
            c.size_bits, scr["minus_J_steps"], scr["minus_J_stderr"],
            [r["size_bits"] for r in rows], [r["screen"]["minus_J_steps"] for r in rows],
            [r["screen"]["minus_J_stderr"] for r in rows])
        if front and ev is None:
            ev = sim.evaluate(pol, n, starts, seed=seed, max_steps=max_steps).summary()
            runs[key] = (scr, ev)
            log.info("N=%d^2 %s %s: %d bit, -J %.3f (screened %.3f)", n, c.kind, c.params,
                     c.size_bits, ev["minus_J_steps"], scr["minus_J_steps"])
        row = {"kind": ROW_KIND[c.kind], "params": c.params, "size_bits": int(c.size_bits),
               "digest": key, "screen": scr, "full": ev if front else None}
        if front:
            arrays[f"policy_{len(rows)}"] = pol.astype(np.int8)
        rows.append(row)
        ckpt.maybe_save(len(rows), lambda: dict(arrays), {"rows": rows})

    def flat(r, ev):
        return {"kind": r["kind"], "N": n * n, "parameter": r["params"],
                "size_bits": r["size_bits"], "random_access": True,
                "screen_minus_J_steps": r["screen"]["minus_J_steps"],
                "screen_minus_J_stderr": r["screen"]["minus_J_stderr"], **(ev or {})}

    table = pd.DataFrame([flat(r, r["full"]) for r in rows if r["full"] is not None])
    screened = pd.DataFrame([{**flat(r, None), "run_from_every_start": r["full"] is not None}
                             for r in rows])
    store.write_store(path, arrays, store.provenance(
        __name__, kind="searched_maps", task="puddle", n=n, n_actions=int(mdp.n_actions),
        shape=[n, n], full_search=bool(full), n_candidates=len(rows),
        rows=json.loads(table.to_json(orient="records"))))
    ckpt.clear()
    table.to_csv(csv_path, index=False, float_format="%.6g")
    screened.to_csv(screened_csv_path, index=False, float_format="%.6g")
    return table
