"""Multi-layered VQ on the puddle world (thesis Sec. 4.3.3-4.4): Fig. 4.15, Tables 4.2 and 4.3.

- ``dlvq``: every VQ map after VQ value iteration (the better of the two algorithms, as
  Fig. 4.6 draws) turned into its DLVQ map; the policy is unchanged, so -J is the VQ map's.
- ``table4_2``: for each uncompressed map, the smallest VQ map of the next finer map that is
  at least as efficient, with its DLVQ size.
- ``tune``: Table 4.3's search. N_c of the next finer map is tuned: each candidate is
  clustered (PNN + Lloyd), improved by both VQ value iteration algorithms, evaluated in the
  continuous world and layered; the smallest DLVQ map at least as efficient as the
  uncompressed map is kept. Candidates: the configured N_c grid in ascending order until one
  meets the target, then bisection between it and the last one that failed (efficiency after
  VI is close to monotone in N_c, not exactly, so every candidate tried is recorded).
"""
from __future__ import annotations

import json
import logging

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..checkpoint import Checkpoint, fingerprint
from ..mdp.stored import load_mdp
from ..vq import multilayer
from ..vq.blocking import Blocking
from ..vq.lloyd import lloyd
from ..vq.pnn import pnn
from ..vq.vqmap import VQMap
from ..vq.vqvi import METHODS, vq_value_iteration
from .puddle import load_solution
from .puddle_vq import load_vqmaps, run_vq_map
from .puddle_vqvi import run_better_method

log = logging.getLogger(__name__)

# Table 4.2 / 4.3 of the thesis: uncompressed N -> (VQ map N, N_c, L_VQ, L_DLVQ, -J after VI,
# final compression ratio).
THESIS_TABLE4_2 = {
    10 ** 2: (20 ** 2, 3, 160, 142, 21.29, 0.71), 20 ** 2: (40 ** 2, 4, 400, 326, 20.86, 0.41),
    40 ** 2: (100 ** 2, 16, 3600, 2196, 20.38, 0.67),
    100 ** 2: (200 ** 2, 32, 13_800, 7072, 20.31, 0.35),
    200 ** 2: (400 ** 2, 64, 53_600, 23_600, 20.29, 0.30)}
THESIS_TABLE4_3 = {
    10 ** 2: (20 ** 2, 3, 160, None, 21.29, 142, 0.71),
    20 ** 2: (40 ** 2, 4, 400, 20.88, 20.86, 326, 0.41),
    40 ** 2: (100 ** 2, 11, 2600, 20.42, 20.41, 1274, 0.40),
    100 ** 2: (200 ** 2, 21, 9400, 20.35, 20.34, 4180, 0.21),
    200 ** 2: (400 ** 2, 36, 31_200, 20.30, 20.30, 12_900, 0.16)}


def _layer_row(vqmap: VQMap, n_layers: int) -> tuple[multilayer.QuantisedTable, dict]:
    layered = multilayer.layered_vqmap(vqmap, n_layers)
    if not np.array_equal(layered.lookup(np.arange(vqmap.n_states)), vqmap.to_policy()):
        raise AssertionError("the layered map does not give the VQ map's policy")
    row = {"dlvq_size_bits": layered.size_bits, "dlvq_omega_bits": layered.omega.size_bits,
           "dlvq_codebook_bits": layered.codebook.size_bits,
           "omega_vector_length": (layered.omega.blocking.n_elements
                                   if isinstance(layered.omega, multilayer.QuantisedTable) else 0),
           "omega_codewords": (layered.omega.n_codewords
                               if isinstance(layered.omega, multilayer.QuantisedTable) else 0),
           "codebook_codewords": (layered.codebook.n_codewords
                                  if isinstance(layered.codebook, multilayer.QuantisedTable) else 0)}
    return layered, row


def dlvq(vq_path, vqvi_path, vqvi_eval_csv, store_path, csv_path, n_layers: int = 2) -> pd.DataFrame:
    """The DLVQ map of every VQ map of one store after VQ value iteration (Fig. 4.15); of the
    two algorithms the better one as Fig. 4.6 draws it (``better`` of evaluate_vqvi)."""
    attrs = store.read_attrs(vqvi_path)
    n = int(attrs["n"])
    after = pd.read_csv(vqvi_eval_csv).set_index(["n_codewords", "method"])
    before = load_vqmaps(vq_path)
    arrays, structures, rows = {}, {}, []
    for c, vqmap in sorted(before.items()):
        method = next(m for m in METHODS if after.loc[(c, m), "better"])
        improved = VQMap(vqmap.omega, store.read_array(vqvi_path, f"codebook_{method}_{c}"),
                         vqmap.blocking, vqmap.n_actions)
        layered, row = _layer_row(improved, n_layers)
        arrays[f"bits_{c}"] = np.frombuffer(multilayer.tobytes(layered), dtype=np.uint8)
        structures[str(c)] = layered.to_dict()
        rows.append({"N": n * n, "n_codewords": c, "method": method,
                     "size_bits": improved.size_bits, **row,
                     "minus_J_steps": after.loc[(c, method), "minus_J_steps"],
                     "capped_runs": int(after.loc[(c, method), "capped_runs"])})
    store.write_store(store_path, arrays, store.provenance(
        __name__, kind="dlvq", task="puddle", n=n, n_layers=n_layers, structures=structures,
        summary=json.loads(pd.DataFrame(rows).to_json(orient="records"))))
    df = pd.DataFrame(rows)
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


def fig4_15_table(dlvq_csvs, plain: pd.DataFrame, path) -> pd.DataFrame:
    out = pd.concat([plain.assign(kind="uncompressed")]
                    + [pd.read_csv(p).assign(kind="vq_after_vi") for p in dlvq_csvs],
                    ignore_index=True)
    out = out.sort_values(["kind", "N", "n_codewords"])
    out.to_csv(path, index=False, float_format="%.6g")
    return out


def table4_2(fig4_15: pd.DataFrame, plain: pd.DataFrame, path) -> pd.DataFrame:
    """For each uncompressed map, the smallest VQ map (after VI) of the next finer map whose -J
    is no worse, and its DLVQ size (Table 4.2)."""
    vq = fig4_15[fig4_15["kind"] == "vq_after_vi"]
    plain = plain.sort_values("N").reset_index(drop=True)
    rows = []
    for k, u in plain.iterrows():
        row = {"N": int(u["N"]), "size_bits": int(u["size_bits"]),
               "minus_J_steps": u["minus_J_steps"]}
        if k + 1 < len(plain):
            finer = int(plain.loc[k + 1, "N"])
            cand = vq[(vq["N"] == finer) & (vq["minus_J_steps"] <= u["minus_J_steps"])]
            if len(cand):
                b = cand.sort_values(["size_bits", "minus_J_steps"]).iloc[0]
                row.update(vq_N=finer, vq_n_codewords=int(b["n_codewords"]),
                           vq_size_bits=int(b["size_bits"]),
                           dlvq_size_bits=int(b["dlvq_size_bits"]),
                           vq_minus_J_steps=b["minus_J_steps"],
                           dlvq_over_vq=b["dlvq_size_bits"] / b["size_bits"],
                           vq_compression_ratio=b["size_bits"] / u["size_bits"],
                           dlvq_compression_ratio=b["dlvq_size_bits"] / u["size_bits"])
        t = THESIS_TABLE4_2.get(int(u["N"]))
        if t:
            row.update(dict(zip(("thesis_vq_N", "thesis_vq_n_codewords", "thesis_vq_size_bits",
                                 "thesis_dlvq_size_bits", "thesis_vq_minus_J_steps",
                                 "thesis_dlvq_compression_ratio"), t)))
        rows.append(row)
    df = pd.DataFrame(rows)
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def _candidate(model, V, table, blocking, c, lloyd_max_iterations, vqvi_max_sweeps,
               theta, n, evaluation, n_layers):
    M = model.n_actions
    start = pnn(table, [c])[c]
    refined = lloyd(table, start.codebook, max_iterations=lloyd_max_iterations).clustering
    vqmap = VQMap.from_clustering(refined, blocking, M)
    ev = run_vq_map(vqmap.to_policy(), n, **evaluation)
    row = {"n_codewords": c, "size_bits": vqmap.size_bits,
           "before_minus_J_steps": ev["minus_J_steps"], "before_n_runs": ev["n_runs"],
           "before_capped_runs": ev["capped_runs"]}
    improved, sweeps = {}, {}
    for method in METHODS:
        res = vq_value_iteration(model, vqmap, V0=V, method=method, theta=theta,
                                 max_sweeps=vqvi_max_sweeps)
        improved[method], sweeps[method] = res.vqmap, res.sweeps
    method, evs = run_better_method(improved, n, **evaluation)   # as evaluate_vqvi ranks them
    for m in METHODS:
        e = evs[m]
        row.update({f"{m}_minus_J_steps": e["minus_J_steps"], f"{m}_n_runs": e["n_runs"],
                    f"{m}_capped_runs": e["capped_runs"], f"{m}_sweeps": sweeps[m]})
    layered, layer_row = _layer_row(improved[method], n_layers)
    row.update(best_method=method, after_minus_J_steps=row[f"{method}_minus_J_steps"],
               after_n_runs=row[f"{method}_n_runs"],
               after_capped_runs=row[f"{method}_capped_runs"], **layer_row)
    return row, improved[method], layered


def tune(mdp_path, vi_path, dist_path, target_eval_json, path, csv_path, n_codewords,
         lloyd_max_iterations: int, vqvi_max_sweeps: int, theta: float, starts_per_axis: int,
         seed: int, max_steps: int, pilot: dict | None = None, n_layers: int = 2,
         code: str = "") -> pd.DataFrame:
    """Table 4.3's N_c search on one finer map against one uncompressed map's -J (each
    candidate run by run_vq_map: a broken one from ``pilot``'s starts only)."""
    with open(target_eval_json) as f:
        target = json.load(f)
    model = load_mdp(mdp_path)
    n, V, _, _ = load_solution(vi_path)
    table = store.read_array(dist_path, "distortion")
    attrs = store.read_attrs(dist_path)
    blocking = Blocking(**{k: tuple(v) for k, v in attrs["blocking"].items()})
    grid = sorted({int(c) for c in n_codewords if int(c) <= blocking.n_vectors})
    if not grid:
        raise ValueError(f"no n_codewords {sorted(n_codewords)} is at most the {blocking.n_vectors} "
                         f"vectors of the finer map")
    evaluation = {"starts_per_axis": starts_per_axis, "seed": seed, "max_steps": max_steps,
                  "pilot": pilot}
    goal = target["minus_J_steps"]
    ckpt = Checkpoint(path, fingerprint(distortion=attrs, target=goal, grid=grid, code=code,
                                        lloyd=lloyd_max_iterations, sweeps=vqvi_max_sweeps,
                                        theta=theta, starts=starts_per_axis, seed=seed,
                                        max_steps=max_steps, pilot=pilot, n_layers=n_layers))
    saved = ckpt.load()
    arrays, rows = ({}, []) if saved is None else (dict(saved[0]), saved[1]["rows"])
    done = {r["n_codewords"]: r for r in rows}

    def run(c):
        if c in done:
            return done[c]
        row, vqmap, _ = _candidate(model, V, table, blocking, c, lloyd_max_iterations,
                                   vqvi_max_sweeps, theta, n, evaluation, n_layers)
        row["meets_target"] = bool(row["after_minus_J_steps"] <= goal)
        arrays[f"omega_{c}"] = vqmap.omega.astype(np.uint32)
        arrays[f"codebook_{c}"] = vqmap.codebook.astype(np.uint8)
        rows.append(row)
        done[c] = row
        ckpt.save(len(rows), dict(arrays), {"rows": rows})   # a candidate is costly: keep each
        log.info("N_c=%d: %d bit, -J %.3f -> %.3f (%s), DLVQ %d bit", c, row["size_bits"],
                 row["before_minus_J_steps"], row["after_minus_J_steps"], row["best_method"],
                 row["dlvq_size_bits"])
        return row

    failing = 0
    meeting = None
    for c in grid:
        if run(c)["after_minus_J_steps"] <= goal:
            meeting = c
            break
        failing = c
    if meeting is not None:
        lo, hi = failing, meeting          # lo fails (or is 0), hi meets
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if run(mid)["after_minus_J_steps"] <= goal:
                hi = mid
            else:
                lo = mid
    df = pd.DataFrame(rows).sort_values("n_codewords")
    df.insert(0, "N", n * n)
    df.insert(1, "target_N", target["N"])
    df.insert(2, "target_minus_J_steps", goal)
    ok = df[df["meets_target"]]
    selected = int(ok.sort_values(["dlvq_size_bits", "n_codewords"]).iloc[0]["n_codewords"]) \
        if len(ok) else None
    df["selected"] = df["n_codewords"] == selected
    structures = {}
    if selected is not None:
        vqmap = VQMap(arrays[f"omega_{selected}"], arrays[f"codebook_{selected}"], blocking,
                      model.n_actions)
        layered = multilayer.layered_vqmap(vqmap, n_layers)
        arrays["dlvq_bits"] = np.frombuffer(multilayer.tobytes(layered), dtype=np.uint8)
        structures = layered.to_dict()
    store.write_store(path, arrays, store.provenance(
        __name__, kind="tuned_dlvq", task="puddle", n=n, target=target["N"],
        target_minus_J_steps=goal, selected=selected, structure=structures,
        blocking=attrs["blocking"], n_actions=model.n_actions,
        summary=json.loads(df.to_json(orient="records"))))
    ckpt.clear()
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


def table4_3(tuned_csvs, plain: pd.DataFrame, path) -> pd.DataFrame:
    """Table 4.3: each uncompressed map beside the selected tuned DLVQ map."""
    rows = []
    by_target = {}
    for p in tuned_csvs:
        df = pd.read_csv(p)
        by_target[int(df["target_N"].iloc[0])] = df
    for _, u in plain.sort_values("N").iterrows():
        N = int(u["N"])
        if N not in by_target:
            continue
        df = by_target[N]
        row = {"N": N, "size_bits": int(u["size_bits"]), "minus_J_steps": u["minus_J_steps"],
               "candidates_tried": len(df)}
        sel = df[df["selected"]]
        if len(sel):
            s = sel.iloc[0]
            row.update(vq_N=int(s["N"]), vq_n_codewords=int(s["n_codewords"]),
                       vq_size_bits=int(s["size_bits"]),
                       vq_minus_J_steps=s["before_minus_J_steps"],
                       vq_n_runs=int(s["before_n_runs"]),
                       vq_capped_runs=int(s["before_capped_runs"]),
                       after_vi_minus_J_steps=s["after_minus_J_steps"],
                       after_vi_method=s["best_method"], dlvq_size_bits=int(s["dlvq_size_bits"]),
                       compression_ratio=s["dlvq_size_bits"] / u["size_bits"])
        t = THESIS_TABLE4_3.get(N)
        if t:
            row.update(dict(zip(("thesis_vq_N", "thesis_vq_n_codewords", "thesis_vq_size_bits",
                                 "thesis_vq_minus_J_steps", "thesis_after_vi_minus_J_steps",
                                 "thesis_dlvq_size_bits", "thesis_compression_ratio"), t)))
        rows.append(row)
    df = pd.DataFrame(rows)
    df.to_csv(path, index=False, float_format="%.6g")
    return df
