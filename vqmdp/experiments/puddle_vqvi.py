"""Value iteration for VQ maps on the puddle world (thesis Sec. 4.1.2-4.1.3, Fig. 4.6).

Kept apart from ``puddle_vq`` so that a change to ``vqmdp.vq.vqvi`` reruns only these steps.
"""
from __future__ import annotations

import logging

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..checkpoint import Checkpoint, fingerprint
from ..mdp.stored import load_mdp
from ..vq.vqmap import VQMap
from ..vq.vqvi import METHODS, vq_value_iteration
from .puddle import load_solution
from .puddle_vq import horizontal_rows, load_vqmaps, run_better_vq_map

log = logging.getLogger(__name__)


def vq_value_iterate(mdp_path, vi_path, vq_path, path, max_sweeps: int, theta: float,
                     code: str = "", checkpoint_every_seconds: float | None = 60.0):
    """Both algorithms of Sec. 4.1.2 on every VQ map of a store, clustering kept.

    Checkpointed beside ``path`` (the maps done, and the sweeps of the one in progress) at
    most every ``checkpoint_every_seconds``, and resumed after a kill with the numbers of a
    run never stopped; a checkpoint of other inputs, parameters or ``code`` is discarded.
    """
    model = load_mdp(mdp_path)
    _, V, _, _ = load_solution(vi_path)
    attrs = store.read_attrs(vq_path)
    ckpt = Checkpoint(path, fingerprint(mdp=store.read_attrs(mdp_path),
                                        vi=store.read_attrs(vi_path), vq=attrs,
                                        max_sweeps=max_sweeps, theta=theta, code=code),
                      every_seconds=checkpoint_every_seconds)
    saved = ckpt.load()
    arrays, rows, current, resume, steps = {}, [], None, None, 0
    if saved is not None:
        saved_arrays, progress = saved
        arrays = {k: v for k, v in saved_arrays.items() if k.startswith("codebook_")}
        rows, current, steps = list(progress["rows"]), progress.get("current"), progress["step"]
        resume = {k.removeprefix("current_"): v for k, v in saved_arrays.items()
                  if k.startswith("current_")}
        log.info("resuming with %d maps done%s", len(rows), "" if current is None else
                 f", N_c={current[0]} {current[1]} after sweep {len(resume['residuals'])}")
    done = {(r["n_codewords"], r["method"]) for r in rows}
    for c, vqmap in load_vqmaps(vq_path).items():
        for method in METHODS:
            if (c, method) in done:
                continue

            def save_sweep(sweep, state, c=c, method=method):
                nonlocal steps
                steps += 1
                ckpt.maybe_save(steps, lambda: {**arrays, **{f"current_{k}": v for k, v in
                                                            state().items()}},
                                {"rows": rows, "current": [c, method]})

            res = vq_value_iteration(model, vqmap, V0=V, method=method, theta=theta,
                                     max_sweeps=max_sweeps, callback=save_sweep,
                                     resume=resume if current == [c, method] else None)
            arrays[f"codebook_{method}_{c}"] = res.vqmap.codebook.astype(np.uint8)
            rows.append({"n_codewords": c, "method": method, "sweeps": res.sweeps,
                         "converged": bool(res.converged),
                         "value_sum": float(res.value_sums.max())})
            log.info("N_c=%d %s: %d sweeps, converged %s", c, method, res.sweeps, res.converged)
    store.write_store(path, arrays, store.provenance(
        __name__, kind="vq_value_iteration", task="puddle", n=attrs["n"],
        measure=attrs["measure"], blocking=attrs["blocking"], n_actions=attrs["n_actions"],
        n_codewords=attrs["n_codewords"], max_sweeps=max_sweeps, theta=theta, summary=rows))
    ckpt.clear()
    return rows


def run_better_method(maps: dict, n: int, starts_per_axis: int, seed: int, max_steps: int,
                      pilot: dict | None = None) -> tuple[str, dict]:
    """Of the maps of both algorithms ({method: VQMap}), the better (``run_better_vq_map``;
    ties to the first of METHODS) and each method's run summary; a codebook both reach is
    run once, under the first method that reached it."""
    first = {m: next(o for o in METHODS if np.array_equal(maps[o].codebook, maps[m].codebook))
             for m in METHODS}
    distinct = [m for m in METHODS if first[m] == m]
    better, runs = run_better_vq_map([maps[m].to_policy() for m in distinct], n,
                                     starts_per_axis, seed, max_steps, pilot)
    summaries = dict(zip(distinct, runs))
    return distinct[better], {m: summaries[first[m]] for m in METHODS}


def evaluate_vqvi(vq_path, vqvi_path, path, starts_per_axis: int, seed: int,
                 max_steps: int, pilot: dict | None = None) -> pd.DataFrame:
    """The VQ maps after value iteration, run as every other VQ map is; ``better`` marks, per
    N_c, the algorithm whose map Fig. 4.6 draws (the lower -J, ties to ``free``).

    Both algorithms often end on the same codebook (at n = 20: N_c = 4, 5, 6): the same map
    from the same starts and seed runs the same, so it is run once. Otherwise, with ``pilot``,
    the two maps are ranked on the pilot's starts and only the better runs them all
    (run_better_vq_map): the other's row is the pilot's (its n_runs says so), which saves
    about half the job's runs; every table takes the better's row."""
    attrs = store.read_attrs(vqvi_path)
    n = int(attrs["n"])
    before = load_vqmaps(vq_path)
    summary = {(r["n_codewords"], r["method"]): r for r in attrs["summary"]}
    rows = []
    for c in sorted({c for c, _ in summary}):
        maps = {m: VQMap(before[c].omega, store.read_array(vqvi_path, f"codebook_{m}_{c}"),
                         before[c].blocking, before[c].n_actions) for m in METHODS}
        better, evs = run_better_method(maps, n, starts_per_axis, seed, max_steps, pilot)
        for method in METHODS:
            ev, info = evs[method], summary[(c, method)]
            rows.append({"N": n * n, "n_codewords": c, "method": method,
                         "size_bits": maps[method].size_bits, "sweeps": info["sweeps"],
                         "converged": info["converged"], "better": method == better,
                         "minus_J_steps": ev["minus_J_steps"],
                         "minus_J_stderr": ev["minus_J_stderr"], "n_runs": ev["n_runs"],
                         "capped_runs": ev["capped_runs"]})
    df = pd.DataFrame(rows)
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def vqvi_table(vq: pd.DataFrame, after_paths, path) -> pd.DataFrame:
    """Fig. 4.6: each VQ map before and after both algorithms; 'best' is the better -J."""
    after = pd.concat([pd.read_csv(p) for p in after_paths], ignore_index=True)
    before = horizontal_rows(vq[vq["distortion"] == "state_value"])[
        ["N", "n_codewords", "size_bits", "minus_J_steps", "n_runs", "capped_runs"]]
    wide = before.rename(columns={"minus_J_steps": "before_minus_J_steps",
                                  "n_runs": "before_n_runs", "capped_runs": "before_capped_runs"})
    for method in METHODS:
        columns = ["minus_J_steps", "n_runs", "capped_runs", "sweeps", "converged"]
        a = after[after["method"] == method][["N", "n_codewords", *columns]]
        wide = wide.merge(a.rename(columns={k: f"{method}_{k}" for k in columns}),
                          on=["N", "n_codewords"])
    better = after[after["better"].astype(bool)][["N", "n_codewords", "method"]]
    wide = wide.merge(better.rename(columns={"method": "best_method"}), on=["N", "n_codewords"])
    wide["best_minus_J_steps"] = [row[f"{row['best_method']}_minus_J_steps"]
                                  for _, row in wide.iterrows()]
    wide = wide.sort_values(["N", "n_codewords"])
    wide.to_csv(path, index=False, float_format="%.6g")
    return wide
