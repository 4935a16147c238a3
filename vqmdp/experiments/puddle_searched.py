"""The map search's kinds on the puddle world, run in the simulator: every candidate of
``mapsearch.Kinds`` for one map -- VQ maps over every blocking (n <= ``full_up_to``) or the
``top_blockings`` of least normalised entropy, at each N_c of the grid; the same after VQ value
iteration; DLVQ; partitioned VQ; our k-d trees after VQ value iteration -- so that
``peers_smallest.csv`` sets the smallest of each beside CART, k-means and zstd at every -J
target, each measured from the maps' 10^6 starts.

Screening, in order of size: each distinct policy runs from (starts_per_axis / 10)^2 starts
(10^4 of 10^6), then about a tenth of the starts (``screen_lattices``), and from every start
only if it passes both screens: it may be on the size-quality front, its first screen's -J
within ``SCREEN_STEPS`` of the map's and, at each screen, no smaller candidate (any of these
kinds) screened better by more than that screen's ``SCREEN_SLACKS``. Every policy runs from
the same starts with the same seed, so a screen orders two policies far more finely than its
standard error (about 0.1 and 0.04 steps): on the 10^2 map the offsets from screen to every
start spread by 0.006 and 0.003 steps (sd over 342 maps, measured), and the slacks are 16 and
6 of those.
The trees' visits are the k-d tree rule's (``puddle_kdtree.visits``), so ``kdtree_vi`` of k
leaves is that rule's tree of k leaves with its leaves' actions re-chosen.
"""
from __future__ import annotations

import hashlib
import json
import logging

import numpy as np
from ..lazy import pandas as pd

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
SCREEN_SLACKS = (0.1, 0.02)   # [steps] by which a smaller candidate must screen better


def screen_lattices(starts_per_axis: int) -> list[int]:
    """Starts per axis of the screens: a hundredth, then about a tenth of the starts."""
    k = int(starts_per_axis)
    return [max(10, k // SCREEN_FACTOR), max(10, int(round(k / np.sqrt(SCREEN_FACTOR))))]


def _digest(policy) -> str:
    return hashlib.sha1(np.ascontiguousarray(policy, dtype=np.int8).tobytes()).hexdigest()


def dominated(size, minus_J, sizes, minus_Js, slack) -> bool:
    """Whether a candidate of ``size`` screened at ``minus_J`` is beaten by one of at most its
    size screened more than ``slack`` steps better."""
    sizes, minus_Js = np.asarray(sizes, dtype=np.float64), np.asarray(minus_Js, dtype=np.float64)
    return bool(np.any(minus_Js[sizes <= size] < minus_J - slack))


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
    screens = [sim.start_points(k) for k in screen_lattices(starts_per_axis)]
    plain = sim.evaluate(policy, n, screens[0], seed=seed, max_steps=max_steps).summary()

    fp = fingerprint(vi=attrs.get("created"), keys=[[c.kind, c.params] for c in cands],
                     starts=starts_per_axis, seed=seed, max_steps=max_steps, code=code)
    ckpt = Checkpoint(path, fp, every_seconds=60)
    saved = ckpt.load()
    arrays, rows = ({}, []) if saved is None else (dict(saved[0]), list(saved[1]["rows"]))
    if rows:
        log.info("resuming with %d of %d candidates done", len(rows), len(cands))
    runs = {}                             # policy digest -> its screens' summaries, then full
    for r in rows:
        had = r["screens"] + ([r["full"]] if r["full"] else [])
        if len(had) > len(runs.get(r["digest"], [])):
            runs[r["digest"]] = had
    for c in cands[len(rows):]:
        if c.map is None:
            c.map = c.build()
        pol = mapsearch.policy_of(c.map)
        key = _digest(pol)
        done = runs.setdefault(key, [])

        def run(stage):
            if len(done) <= stage:
                lattice = screens[stage] if stage < len(screens) else starts
                done.append(sim.evaluate(pol, n, lattice, seed=seed,
                                         max_steps=max_steps).summary())
            return done[stage]

        passed = 0
        for stage in range(len(screens)):
            scr = run(stage)
            if stage == 0 and scr["minus_J_steps"] > plain["minus_J_steps"] + SCREEN_STEPS:
                break
            seen = [r for r in rows if len(r["screens"]) > stage]
            if dominated(c.size_bits, scr["minus_J_steps"], [r["size_bits"] for r in seen],
                         [r["screens"][stage]["minus_J_steps"] for r in seen],
                         SCREEN_SLACKS[stage]):
                break
            passed += 1
        ev = run(len(screens)) if passed == len(screens) else None
        if ev is not None:
            log.info("N=%d^2 %s %s: %d bit, -J %.3f (screened %.3f)", n, c.kind, c.params,
                     c.size_bits, ev["minus_J_steps"], done[0]["minus_J_steps"])
            arrays[f"policy_{len(rows)}"] = pol.astype(np.int8)
        rows.append({"kind": ROW_KIND[c.kind], "params": c.params,
                     "size_bits": int(c.size_bits), "digest": key,
                     "screens": done[:min(passed + 1, len(screens))], "full": ev})
        ckpt.maybe_save(len(rows), lambda: dict(arrays), {"rows": rows})

    def flat(r, ev):
        out = {"kind": r["kind"], "N": n * n, "parameter": r["params"],
               "size_bits": r["size_bits"], "random_access": True,
               "screens_run": len(r["screens"])}
        for k, scr in enumerate(r["screens"], 1):
            out.update({f"screen{k}_{q}": scr[q] for q in ("n_runs", "minus_J_steps",
                                                            "minus_J_stderr")})
        return {**out, **(ev or {})}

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
