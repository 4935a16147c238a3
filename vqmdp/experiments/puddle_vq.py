"""VQ maps of the puddle world (thesis ch. 3, Sec. 7.2) as store-to-store steps.

distortions (per map, blocking and measure) -> PNN then Lloyd for every N_c -> evaluation in
the continuous world -> tables. Blockings are (w_x, w_y) on the grid's axes (y, x).
"""
from __future__ import annotations

import logging

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..checkpoint import Checkpoint, ChunkedBuild, fingerprint
from ..mdp.stored import load_mdp
from ..sim import puddle as sim
from ..tasks import puddle
from ..vq import distortion as vqd
from ..vq import entropy
from ..vq.blocking import Blocking
from ..vq.lloyd import lloyd
from ..vq.pnn import pnn
from ..vq.vqmap import VQMap
from .puddle import load_solution

log = logging.getLogger(__name__)

# Table 3.1: (uncompressed N, size, -J) -> (VQ map N, N_c, size, -J, effective ratio)
THESIS_TABLE3_1 = [
    {"N": 20 ** 2, "size_bits": 800, "minus_J_steps": 20.87,
     "vq_N": 40 ** 2, "vq_n_codewords": 5, "vq_size_bits": 520, "vq_minus_J_steps": 20.79,
     "effective_compression_ratio": 0.65},
    {"N": 100 ** 2, "size_bits": 20_000, "minus_J_steps": 20.35,
     "vq_N": 200 ** 2, "vq_n_codewords": 32, "vq_size_bits": 13_800, "vq_minus_J_steps": 20.32,
     "effective_compression_ratio": 0.69},
    {"N": 200 ** 2, "size_bits": 80_000, "minus_J_steps": 20.30,
     "vq_N": 400 ** 2, "vq_n_codewords": 64, "vq_size_bits": 53_600, "vq_minus_J_steps": 20.29,
     "effective_compression_ratio": 0.67},
]


def blocking_for(n: int, wx: int, wy: int) -> Blocking:
    """Eq. 3.30 blocks of w_x by w_y cells on the n x n grid (axes y, x)."""
    return Blocking((n, n), (wy, wx))


def distortions(mdp_path, vi_path, path, measure: str, wx: int, wy: int, code: str = "",
                vectors_per_block: int | None = None):
    """d(s, a) laid out per vector, written block by block so a killed job carries on."""
    model = load_mdp(mdp_path)
    n, V, policy, _ = load_solution(vi_path)
    blocking = blocking_for(n, wx, wy)
    M = model.n_actions
    shape = (blocking.n_vectors, blocking.n_elements, M)
    per_block = vectors_per_block or max(1, (1 << 20) // (blocking.n_elements * M))
    build = ChunkedBuild(path, fingerprint(vi=store.read_attrs(vi_path), measure=measure,
                                           widths=blocking.widths, code=code),
                         "distortion", shape, per_block)
    table = blocking.state_table()
    for k in build.pending():
        states = table[build.rows_of(k)]
        d = vqd.distortion_table(measure, model, V, policy, controls=puddle.CONTROLS,
                                 states=states.ravel())
        build.write(k, d.reshape(states.shape + (M,)))
    build.finish(store.provenance(__name__, kind="distortion", task="puddle", n=n,
                                  measure=measure, blocking=blocking.to_dict(), n_actions=M))
    log.info("n=%d %s (w_x, w_y) = (%d, %d): N_nu = %d, N_eps = %d", n, measure, wx, wy,
             blocking.n_vectors, blocking.n_elements)
    return store.read_array(path, "distortion")


def cluster(dist_path, path, n_codewords, lloyd_max_iterations: int,
            checkpoint_every_seconds: float | None = 60.0, code: str = ""):
    """PNN down through every N_c (one pass), then Lloyd from each PNN codebook.

    Finished N_c and the Lloyd run in progress are checkpointed beside ``path``; a restarted
    job redoes the (deterministic) PNN and carries on, ending exactly as an uninterrupted one.
    """
    table = store.read_array(dist_path, "distortion")
    attrs = store.read_attrs(dist_path)
    blocking = Blocking(**{k: tuple(v) for k, v in attrs["blocking"].items()})
    M = int(attrs["n_actions"])
    grid = sorted({int(c) for c in n_codewords if int(c) <= blocking.n_vectors})
    ckpt = Checkpoint(path, fingerprint(distortion=attrs, grid=grid, code=code,
                                        lloyd_max_iterations=lloyd_max_iterations),
                      every_seconds=checkpoint_every_seconds)
    arrays, rows, current = {}, [], {}
    saved = ckpt.load()
    if saved is not None:
        saved_arrays, progress = saved
        rows = progress["rows"]
        done = {r["n_codewords"] for r in rows}
        arrays = {k: v for k, v in saved_arrays.items() if not k.startswith("current_")}
        if "current_codebook" in saved_arrays:
            current = {"n_codewords": progress["current"], "best": progress["best"],
                       **{k[len("current_"):]: v for k, v in saved_arrays.items()
                          if k.startswith("current_")}}
        log.info("resuming with N_c %s done", sorted(done))
    done = {r["n_codewords"] for r in rows}
    start = pnn(table, grid)
    for c in grid:
        if c in done:
            continue

        def save_progress(state, c=c):
            ckpt.maybe_save(len(state["history"]), lambda: {
                **arrays, **{f"current_{k}": v for k, v in state.items() if k != "best"}},
                {"rows": rows, "current": c, "best": state["best"]})

        resume = current if current.get("n_codewords") == c else None
        refined = lloyd(table, start[c].codebook, max_iterations=lloyd_max_iterations,
                        resume=resume, callback=save_progress)
        vqmap = VQMap.from_clustering(refined.clustering, blocking, M)
        arrays[f"omega_{c}"] = vqmap.omega.astype(np.uint32)
        arrays[f"codebook_{c}"] = vqmap.codebook.astype(np.uint8)
        arrays[f"lloyd_history_{c}"] = refined.history
        rows.append({"n_codewords": c, "size_bits": vqmap.size_bits,
                     "pnn_distortion": start[c].total, "lloyd_distortion": refined.clustering.total,
                     "lloyd_iterations": refined.iterations})
        ckpt.maybe_save(0, lambda: dict(arrays), {"rows": rows})
        log.info("N_c=%d: %d bit, distortion PNN %.4g -> Lloyd %.4g (%d iterations)", c,
                 vqmap.size_bits, start[c].total, refined.clustering.total, refined.iterations)
    store.write_store(path, arrays, store.provenance(
        __name__, kind="vq_maps", task="puddle", n=attrs["n"], measure=attrs["measure"],
        blocking=attrs["blocking"], n_actions=M, n_codewords=grid, summary=rows))
    ckpt.clear()
    return rows


def load_vqmaps(path) -> dict[int, VQMap]:
    attrs = store.read_attrs(path)
    blocking = Blocking(**{k: tuple(v) for k, v in attrs["blocking"].items()})
    return {c: VQMap(store.read_array(path, f"omega_{c}"), store.read_array(path, f"codebook_{c}"),
                     blocking, attrs["n_actions"]) for c in attrs["n_codewords"]}


def run_vq_map(policy, n: int, starts_per_axis: int, seed: int, max_steps: int,
               pilot: dict | None = None) -> dict:
    """A VQ map's run summary from the start_points(starts_per_axis) lattice: every start, or
    with ``pilot`` ({stride, max_capped_share}, puddle.vq.pilot) a broken map's pilot starts
    only (sim.evaluate_screened; n_runs says which). The same seed either way, so a map that
    is not broken gets the same summary, bit for bit."""
    if pilot is None:
        ev = sim.evaluate(policy, n, sim.start_points(starts_per_axis), seed=seed,
                          max_steps=max_steps)
    else:
        ev = sim.evaluate_screened(policy, n, starts_per_axis, seed=seed, max_steps=max_steps,
                                   stride=int(pilot["stride"]),
                                   max_capped_share=float(pilot["max_capped_share"]))
    return ev.summary()


def run_better_vq_map(policies, n: int, starts_per_axis: int, seed: int, max_steps: int,
                      pilot: dict | None = None) -> tuple[int, list[dict]]:
    """The better of several maps (the lower -J, ties to the first) and their run summaries.
    With ``pilot`` only the better runs every start (sim.evaluate_better: the maps are ranked
    on the pilot's common starts); the others' summaries are the pilot's (n_runs says so).
    Without it every map runs every start."""
    if pilot is None:
        summaries = [run_vq_map(p, n, starts_per_axis, seed, max_steps) for p in policies]
        better = min(range(len(summaries)), key=lambda i: (summaries[i]["minus_J_steps"], i))
        return better, summaries
    better, evaluations = sim.evaluate_better(
        policies, n, starts_per_axis, seed=seed, max_steps=max_steps,
        stride=int(pilot["stride"]), max_capped_share=float(pilot["max_capped_share"]))
    return better, [ev.summary() for ev in evaluations]


def evaluate(vq_path, path, starts_per_axis: int, seed: int, max_steps: int,
             pilot: dict | None = None) -> pd.DataFrame:
    """Every VQ map of a store run in the continuous world, as the uncompressed maps are
    (a broken one from the pilot's starts only, with ``pilot``: run_vq_map)."""
    attrs = store.read_attrs(vq_path)
    n = int(attrs["n"])
    summary = {r["n_codewords"]: r for r in attrs["summary"]}
    rows = []
    for c, vqmap in load_vqmaps(vq_path).items():
        ev = run_vq_map(vqmap.to_policy(), n, starts_per_axis, seed, max_steps, pilot)
        rows.append({"N": n * n, "w_x": attrs["blocking"]["widths"][1],
                     "w_y": attrs["blocking"]["widths"][0], "distortion": attrs["measure"],
                     **summary[c], "minus_J_steps": ev["minus_J_steps"],
                     "minus_J_stderr": ev["minus_J_stderr"], "n_runs": ev["n_runs"],
                     "capped_runs": ev["capped_runs"],
                     "minus_J_steps_penalty_left": ev["minus_J_steps_penalty_left"]})
        log.info("N_c=%d: -J = %.3f, %d of %d runs capped", c, ev["minus_J_steps"],
                 ev["capped_runs"], ev["n_runs"])
    df = pd.DataFrame(rows)
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def collect(paths, path) -> pd.DataFrame:
    df = pd.concat([pd.read_csv(p) for p in paths], ignore_index=True)
    df = df.sort_values(["distortion", "w_x", "w_y", "N", "n_codewords"])
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def uncompressed_table(fig2_13_csv) -> pd.DataFrame:
    return pd.read_csv(fig2_13_csv)[["N", "size_bits", "minus_J_steps", "minus_J_stderr",
                                     "n_runs", "capped_runs"]]


def horizontal_rows(vq: pd.DataFrame) -> pd.DataFrame:
    """Rows of VQ maps with horizontal blocking (w_x, w_y) = (sqrt N, 1), Eq. 3.31."""
    return vq[(vq["w_y"] == 1) & (vq["w_x"] ** 2 == vq["N"])]


def fig3_11_table(vq: pd.DataFrame, plain: pd.DataFrame, path, measure="state_value",
                  horizontal=True) -> pd.DataFrame:
    """VQ maps (one measure, horizontal blocking) and uncompressed maps on the same axes."""
    sel = vq[vq["distortion"] == measure]
    if horizontal:
        sel = horizontal_rows(sel)
    out = pd.concat([plain.assign(kind="uncompressed", n_codewords=np.nan),
                     sel.assign(kind="vq")[["N", "n_codewords", "size_bits", "minus_J_steps",
                                            "minus_J_stderr", "n_runs", "capped_runs", "kind"]]],
                    ignore_index=True)[["kind", "N", "n_codewords", "size_bits", "minus_J_steps",
                                        "minus_J_stderr", "n_runs", "capped_runs"]]
    out.to_csv(path, index=False, float_format="%.6g")
    return out


def effective_compression(vq: pd.DataFrame, plain: pd.DataFrame, path,
                          measure="state_value") -> pd.DataFrame:
    """Table 3.1: for each uncompressed map, the smallest VQ map compressed from a finer map
    whose -J is no worse; effective ratio = its size / the uncompressed size."""
    sel = horizontal_rows(vq[vq["distortion"] == measure])
    thesis = {r["N"]: r for r in THESIS_TABLE3_1}
    rows = []
    for _, u in plain.sort_values("N").iterrows():
        cand = sel[(sel["N"] > u["N"]) & (sel["minus_J_steps"] <= u["minus_J_steps"])]
        row = {"N": int(u["N"]), "size_bits": int(u["size_bits"]),
               "minus_J_steps": u["minus_J_steps"]}
        if len(cand):
            best = cand.sort_values(["size_bits", "minus_J_steps"]).iloc[0]
            row.update(vq_N=int(best["N"]), vq_n_codewords=int(best["n_codewords"]),
                       vq_size_bits=int(best["size_bits"]), vq_minus_J_steps=best["minus_J_steps"],
                       vq_capped_runs=int(best["capped_runs"]),
                       effective_compression_ratio=best["size_bits"] / u["size_bits"])
        t = thesis.get(int(u["N"]))
        if t:
            row.update({f"thesis_{k}": v for k, v in t.items() if k != "N"})
        rows.append(row)
    df = pd.DataFrame(rows)
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def distortion_comparison(vq: pd.DataFrame, plain: pd.DataFrame, path) -> pd.DataFrame:
    """Fig. 7.1: every measure on every N (horizontal blocking), with the uncompressed maps,
    and for each N and measure the smallest map that is no worse than the uncompressed one.
    n_runs says how many starts each row ran (puddle.vq.other_measures_starts_per_axis)."""
    sel = horizontal_rows(vq)
    out = pd.concat([plain.assign(distortion="uncompressed", n_codewords=np.nan), sel],
                    ignore_index=True)[["distortion", "N", "n_codewords", "size_bits",
                                        "minus_J_steps", "minus_J_stderr", "n_runs",
                                        "capped_runs"]]
    out.to_csv(path, index=False, float_format="%.6g")
    return out


# Table 4.1: H-bar (Eq. 4.3) of horizontal and vertical blocking.
THESIS_TABLE4_1 = {10: (0.98, 1.19), 20: (1.03, 1.26), 40: (1.03, 1.24), 100: (1.04, 1.24),
                   200: (1.05, 1.24), 400: (1.06, 1.24)}


def entropy_table(vi_paths, path) -> pd.DataFrame:
    """Table 4.1: the entropy of horizontal and vertical blocking of every map."""
    rows = []
    for vi in vi_paths:
        n, _, policy, _ = load_solution(vi)
        row = {"N": n * n}
        for name, (wx, wy) in (("horizontal", (n, 1)), ("vertical", (1, n))):
            b = blocking_for(n, wx, wy)
            row[f"{name}_entropy"] = entropy.mean_entropy(policy, b, len(puddle.ACTIONS))
            row[f"{name}_normalised_entropy"] = entropy.normalised_entropy(
                policy, b, len(puddle.ACTIONS))
        thesis = THESIS_TABLE4_1.get(n, (np.nan, np.nan))
        row.update(thesis_horizontal_entropy=thesis[0], thesis_vertical_entropy=thesis[1])
        rows.append(row)
    df = pd.DataFrame(rows).sort_values("N")
    df.to_csv(path, index=False, float_format="%.4g")
    return df


def ratio_limit_table(n: int, path) -> pd.DataFrame:
    """Fig. 4.8's numbers: Eq. 4.1 for every rectangular blocking of the n x n map and every
    power-of-two N_c up to N_nu."""
    divisors = [d for d in range(1, n + 1) if n % d == 0]
    sizes = sorted({wx * wy for wx in divisors for wy in divisors})
    rows = []
    for n_eps in sizes:
        n_nu = n * n // n_eps
        c = 1
        while c <= n_nu:
            rows.append({"N": n * n, "n_elements": n_eps, "n_codewords": c,
                         "compression_ratio": entropy.compression_ratio_limit(
                             n * n, n_eps, c, len(puddle.ACTIONS))})
            c *= 2
    df = pd.DataFrame(rows)
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def blocking_comparison(eval_csvs, plain: pd.DataFrame, path) -> pd.DataFrame:
    """Fig. 4.10: VQ maps with horizontal and with vertical blocking on the same axes."""
    vq = pd.concat([pd.read_csv(p) for p in eval_csvs], ignore_index=True)
    n = np.sqrt(vq["N"]).round().astype(int)
    vq["blocking"] = np.where((vq["w_y"] == 1) & (vq["w_x"] == n), "horizontal",
                              np.where((vq["w_x"] == 1) & (vq["w_y"] == n), "vertical", "other"))
    out = pd.concat([plain.assign(blocking="uncompressed", n_codewords=np.nan), vq],
                    ignore_index=True)[["blocking", "N", "w_x", "w_y", "n_codewords", "size_bits",
                                        "minus_J_steps", "minus_J_stderr", "n_runs",
                                        "capped_runs"]]
    out = out.sort_values(["blocking", "N", "n_codewords"])
    out.to_csv(path, index=False, float_format="%.6g")
    return out


def entropy_vs_ratio(eval_csvs, vi_path, plain_eval_json, path, minus_J_steps=(),
                     above_uncompressed=()) -> pd.DataFrame:
    """Fig. 4.11: for every blocking of one map and each target, the smallest VQ map whose -J
    meets it, its compression ratio and the blocking's normalised entropy (Eq. 4.4).

    Targets are absolute -J (the thesis's 20.52 and 21.00 step) or offsets above the measured
    -J of the uncompressed map (the thesis's map had 20.51 step; ours differs a little)."""
    import json

    with open(plain_eval_json) as f:
        plain = json.load(f)
    n, _, policy, _ = load_solution(vi_path)
    targets = [("minus_J", float(t), float(t)) for t in minus_J_steps]
    targets += [("above_uncompressed", float(d), plain["minus_J_steps"] + float(d))
                for d in above_uncompressed]
    rows = []
    for p in eval_csvs:
        ev = pd.read_csv(p)
        wx, wy = int(ev["w_x"].iloc[0]), int(ev["w_y"].iloc[0])
        b = blocking_for(n, wx, wy)
        base = {"N": n * n, "w_x": wx, "w_y": wy, "n_elements": b.n_elements,
                "n_vectors": b.n_vectors,
                "mean_entropy": entropy.mean_entropy(policy, b, len(puddle.ACTIONS)),
                "normalised_entropy": entropy.normalised_entropy(policy, b, len(puddle.ACTIONS))}
        for kind, value, goal in targets:
            row = {**base, "target_kind": kind, "target_value": value, "target_minus_J_steps": goal}
            ok = ev[ev["minus_J_steps"] <= goal]
            if len(ok):
                best = ok.sort_values(["size_bits", "minus_J_steps"]).iloc[0]
                row.update(n_codewords=int(best["n_codewords"]), size_bits=int(best["size_bits"]),
                           minus_J_steps=best["minus_J_steps"],
                           compression_ratio=best["size_bits"] / plain["size_bits"])
            rows.append(row)
    df = pd.DataFrame(rows).sort_values(["target_kind", "target_value", "n_elements", "w_x"])
    df.to_csv(path, index=False, float_format="%.6g")
    return df
