"""Puddle-world baselines (thesis Sec. 2.4, 3.6.2) and peers, from the workflow's stores.

Value-function agents (plain table, interpolation, tile coding) decide by Monte Carlo
look-ahead at every step, about 100 times the work of a map lookup at l = 100, so they are run
from ``starts_per_axis``^2 starts of their own (the row's ``n_runs`` says how many); trees,
learned trees and k-means VQ maps are maps on a grid and run from the maps' 10^6 starts.
Every job that evaluates several policies keeps the finished rows in a checkpoint beside its
output and carries on after a kill.
"""
from __future__ import annotations

import json
import logging

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..baselines import interpolation, peers, tilecoding, tree, valuefn
from ..checkpoint import fingerprint, resumable_steps
from ..sim import puddle as sim
from ..vq.vqmap import VQMap
from .puddle import load_solution
from .puddle_vq import blocking_for

log = logging.getLogger(__name__)

VALUE_FUNCTION_KINDS = ("plain", "interpolation", "tile")


# ----------------------------------------------------------------------------- tile coding
def tile_values(n_tile: int, path, value_iteration: dict, transitions: dict, plain_vi=None,
                code: str = ""):
    """Value iteration on the five tilings of sqrt(N_tile) = n_tile (Sec. 2.4.2), one tiling a
    step; S_0 is the plain n_tile^2 value function (line 867), read from ``plain_vi`` if given."""
    n = int(n_tile)
    vi = {k: value_iteration[k] for k in ("theta", "max_sweeps", "order")}
    tr = {k: transitions[k] for k in ("eta", "renormalise", "reward_points_per_axis")}
    plain = None
    if plain_vi is not None:
        pn, V, _, _ = load_solution(plain_vi)
        if pn != n:
            raise ValueError(f"{plain_vi} is the {pn}^2 map, not {n}^2")
        plain = V

    def compute(k):
        shift = tilecoding.THESIS_SHIFTS[k]
        layer_values = {0: plain} if (k == 0 and plain is not None) else None
        tc = tilecoding.tile_coding(n, shifts=(shift,), layer_values=layer_values, **vi, **tr)
        log.info("tiling %s: %d sweeps, %.1f s", tilecoding.LAYER_NAMES[k], tc.sweeps[0],
                 tc.seconds[0])
        return ({"layer": tilecoding.LAYER_NAMES[k], "shift": list(shift), "sweeps": tc.sweeps[0],
                 "converged": bool(tc.converged[0]), "seconds": tc.seconds[0],
                 "n_values": int(tc.values[0].size)},
                {f"values_{k}": tc.values[0]})

    keys = list(range(len(tilecoding.THESIS_SHIFTS)))
    fp = fingerprint(n=n, vi=vi, tr=tr, code=code,
                     plain=None if plain_vi is None else store.read_attrs(plain_vi).get("created"))
    rows, arrays, ckpt = resumable_steps(path, fp, keys, compute)
    store.write_store(path, arrays, store.provenance(
        __name__, kind="tile_coding", task="puddle", n_tile=n, layers=rows,
        value_iteration=vi, transitions=tr))
    ckpt.clear()
    return load_tile_coding(path)


def load_tile_coding(path) -> tilecoding.TileCoding:
    arrays, attrs = store.read_store(path)
    n = int(attrs["n_tile"])
    layers = attrs["layers"]
    shifts = tuple(tuple(r["shift"]) for r in layers)
    edges = [(tilecoding.layer_edges(n, sx), tilecoding.layer_edges(n, sy)) for sx, sy in shifts]
    return tilecoding.TileCoding(n, shifts, [e[0] for e in edges], [e[1] for e in edges],
                                 [arrays[f"values_{k}"] for k in range(len(layers))],
                                 [r["sweeps"] for r in layers], [r["converged"] for r in layers],
                                 [r["seconds"] for r in layers])


def value_function(kind: str, source, z: int | None) -> valuefn.ValueFunction:
    """The stored function of one kind at z bits: a vi.zarr (plain, interpolation) or a tile
    store."""
    if kind == "tile":
        return load_tile_coding(source).value_function(z)
    n, V, _, _ = load_solution(source)
    if kind == "plain":
        return valuefn.table(V, n, z)
    if kind == "interpolation":
        return interpolation.interpolated(V, n, z)
    raise ValueError(f"unknown value-function kind {kind!r}; known: {VALUE_FUNCTION_KINDS}")


def evaluate_value_functions(kind: str, source, path, samples, bits, starts_per_axis: int,
                             seed: int, max_steps: int, code: str = "") -> pd.DataFrame:
    """Fig. 2.18's points of one function: the agent of Eq. 2.19-2.20 for every (l, z)."""
    attrs = store.read_attrs(source)
    n = int(attrs["n_tile"] if kind == "tile" else attrs["n"])
    starts = sim.start_points(starts_per_axis)
    keys = [[int(ell), int(z)] for ell in samples for z in bits]

    def compute(key):
        ell, z = key
        policy = valuefn.ValueFunctionPolicy(value_function(kind, source, z), ell)
        ev = valuefn.evaluate_value_policy(policy, starts, seed, max_steps).summary()
        log.info("%s %d^2, l=%d, z=%d: %d bit, -J %.3f +- %.3f, %d capped", kind, n, ell, z,
                 policy.size_bits, ev["minus_J_steps"], ev["minus_J_stderr"], ev["capped_runs"])
        return ({"kind": kind, "n": n, "N": n * n, "samples": ell, "bits": z,
                 "size_bits": policy.size_bits, **ev}, {})

    fp = fingerprint(kind=kind, source=attrs.get("created"), keys=keys, starts=starts_per_axis,
                     seed=seed, max_steps=max_steps, code=code)
    rows, _, ckpt = resumable_steps(path, fp, keys, compute)
    df = pd.DataFrame(rows)
    df.to_csv(path, index=False, float_format="%.6g")
    ckpt.clear()
    return df


def collect(csvs, path) -> pd.DataFrame:
    df = pd.concat([pd.read_csv(p) for p in csvs], ignore_index=True)
    df.to_csv(path, index=False, float_format="%.6g")
    return df


# ----------------------------------------------------------------------------- binary trees
def _distortion(dist_path) -> tuple[int, np.ndarray]:
    """d(s, a) as (N, M) in Eq. 2.16 order from a horizontal-blocking distortion store."""
    attrs = store.read_attrs(dist_path)
    n = int(attrs["n"])
    if attrs["blocking"]["widths"] != [1, n]:
        raise ValueError(f"{dist_path}: need the horizontal blocking (1, {n}), got "
                         f"{attrs['blocking']['widths']}")
    d = store.read_array(dist_path, "distortion")
    return n, d.reshape(n * n, d.shape[-1])


def trees(dist_path, path, csv_path, max_nodes: int, starts_per_axis: int, seed: int,
          max_steps: int, reconnect: bool = True, code: str = "") -> pd.DataFrame:
    """Fig. 3.17's trees of one value function: N_node = n 10^m up to ``max_nodes`` before
    the cuts, one growth serving all; each run at its exact resolution from the maps' starts.
    Counts that give a tree already made (growth stopped at one cell) keep one row each."""
    n, d = _distortion(dist_path)
    M = d.shape[1]
    counts = tree.thesis_node_counts(int(max_nodes))
    grown = tree.grow(d, max(counts))
    starts = sim.start_points(starts_per_axis)
    runs = {}          # coded tree -> its evaluation: counts past the end of growth repeat trees

    def compute(count):
        res = tree.tree_from_growth(grown, count, reconnect)
        k = res.tree.exact_resolution
        data = res.tree.tobytes()
        if data not in runs:
            runs[data] = sim.evaluate(res.tree.to_policy(k), k, starts, seed=seed,
                                      max_steps=max_steps).summary()
        ev = runs[data]
        mem = res.tree.memory()
        log.info("N=%d^2, N_node %d -> %d (%d leaves): %d bit, -J %.3f, %d capped", n, count,
                 res.n_nodes, res.n_leaves, res.tree.size_bits, ev["minus_J_steps"],
                 ev["capped_runs"])
        return ({**res.as_row(), "action_bits": mem.action_bits,
                 "structure_bits": mem.structure_bits, "exact_resolution": k, **ev},
                {f"tree_{count}": np.frombuffer(res.tree.tobytes(), dtype=np.uint8)})

    fp = fingerprint(dist=store.read_attrs(dist_path).get("created"), counts=counts,
                     reconnect=reconnect, starts=starts_per_axis, seed=seed, max_steps=max_steps,
                     code=code)
    rows, arrays, ckpt = resumable_steps(path, fp, counts, compute)
    store.write_store(path, arrays, store.provenance(
        __name__, kind="binary_trees", task="puddle", n=n, n_actions=M, reconnect=reconnect,
        trees={str(r["n_nodes_requested"]): r["n_nodes"] for r in rows}))
    ckpt.clear()
    df = pd.DataFrame(rows)
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


def load_tree(path, n_nodes_requested: int) -> tree.BinaryTreePolicy:
    attrs = store.read_attrs(path)
    k = str(int(n_nodes_requested))
    if k not in attrs["trees"]:
        raise KeyError(f"{path} has no tree grown to {k} nodes (has {sorted(attrs['trees'], key=int)})")
    data = store.read_array(path, f"tree_{k}").tobytes()
    return tree.BinaryTreePolicy.frombytes(data, attrs["trees"][k], attrs["n_actions"])


# Table 3.2's VQ rows: (n, N_c); N_eps = n (horizontal blocking)
TABLE3_2_VQ = ((400, 16), (400, 256), (10, 6), (10, 8))
TABLE3_2_THESIS = {("binary-tree", 172): (2752, 554), ("binary-tree", 612): (12240, 3826),
                   ("vq", 400, 16): (14400, 12800), ("vq", 400, 256): (208000, 204800),
                   ("vq", 10, 6): (150, 120), ("vq", 10, 8): (190, 160)}


def table3_2(tree_store, tree_counts, vq_stores: dict, maps, path) -> pd.DataFrame:
    """Memory breakdown (Table 3.2): bits for actions (ceil(log2 M) per stored action) against
    structure, for the trees grown to ``tree_counts``, the VQ maps of TABLE3_2_VQ and the maps."""
    rows = []
    for count in tree_counts:
        t = load_tree(tree_store, count)
        m = t.memory()
        rows.append({"structure": "binary-tree", "parameters":
                     f"N_node = {t.n_nodes} ({t.n_leaves} leaves), grown to {count}",
                     "size_bits": m.size_bits, "action_bits": m.action_bits,
                     "thesis": TABLE3_2_THESIS.get(("binary-tree", t.n_nodes))})
    for (n, c), vq_path in vq_stores.items():
        attrs = store.read_attrs(vq_path)
        if c not in attrs["n_codewords"]:
            log.warning("%s has no VQ map of N_c = %d: row left out", vq_path, c)
            continue
        blocking = blocking_for(n, n, 1)
        vq = VQMap(store.read_array(vq_path, f"omega_{c}"), store.read_array(vq_path, f"codebook_{c}"),
                   blocking, attrs["n_actions"])
        rows.append({"structure": "VQ", "parameters": f"N = {n}^2, N_eps = {n}, N_c = {c}",
                     "size_bits": vq.size_bits, "action_bits": vq.codebook_bits,
                     "thesis": TABLE3_2_THESIS.get(("vq", n, c))})
    for n in maps:
        rows.append({"structure": "state-action map", "parameters": f"N = {n}^2",
                     "size_bits": 2 * n * n, "action_bits": 2 * n * n, "thesis": (2 * n * n,) * 2})
    df = pd.DataFrame(rows)
    df["action_percent"] = (100 * df["action_bits"] / df["size_bits"]).round(1)
    df["thesis_size_bits"] = [t[0] if t else np.nan for t in df["thesis"]]
    df["thesis_action_bits"] = [t[1] if t else np.nan for t in df["thesis"]]
    df = df.drop(columns="thesis")
    df.to_csv(path, index=False, float_format="%.6g")
    return df


# ----------------------------------------------------------------------------- peers
def peer_policies(vi_path, dist_path, path, csv_path, leaf_counts, n_codewords, compressors,
                  starts_per_axis: int, seed: int, max_steps: int, code: str = "") -> pd.DataFrame:
    """The peers of one map: VIPER-weighted CART trees of ``leaf_counts`` leaves, k-means
    one-hot VQ maps of ``n_codewords`` codewords (horizontal blocking) and the compressors."""
    n, _, policy, _ = load_solution(vi_path)
    dn, d = _distortion(dist_path)
    if dn != n:
        raise ValueError(f"{dist_path} is for {dn}^2, {vi_path} for {n}^2")
    M = d.shape[1]
    weights = peers.regret_weights(d)
    blocking = blocking_for(n, n, 1)
    starts = sim.start_points(starts_per_axis)
    plain = sim.evaluate(policy, n, starts, seed=seed, max_steps=max_steps).summary()
    keys = ([["decision_tree", int(k)] for k in leaf_counts]
            + [["kmeans_vq", int(c)] for c in n_codewords if int(c) <= blocking.n_vectors]
            + [["compressor", name] for name in compressors])

    def compute(key):
        kind, param = key
        if kind == "compressor":
            bits = peers.compressed_sizes(policy, M, (param,))[param]
            return ({"kind": param, "N": n * n, "parameter": 0, "size_bits": bits,
                     "random_access": False, **plain}, {})
        if kind == "decision_tree":
            t = peers.decision_tree_policy(policy, n, M, weights, max_leaf_nodes=param)
            pol = t.to_policy()
            extra = {"n_nodes": t.n_nodes, "n_leaves": t.n_leaves}
            arrays = {f"tree_{param}": np.frombuffer(t.tobytes(), dtype=np.uint8),
                      f"tree_{param}_fields": np.column_stack([t.axis, t.split, t.fields])}
        else:
            vq = peers.kmeans_vqmap(policy, blocking, M, param)
            pol = vq.to_policy()
            extra = {"n_codewords": vq.n_codewords}
            t = vq
            arrays = {f"omega_{param}": vq.omega.astype(np.uint32),
                      f"codebook_{param}": vq.codebook.astype(np.uint8)}
        ev = sim.evaluate(pol, n, starts, seed=seed, max_steps=max_steps).summary()
        log.info("N=%d^2 %s %s: %d bit, -J %.3f, %d capped", n, kind, param, t.size_bits,
                 ev["minus_J_steps"], ev["capped_runs"])
        return ({"kind": kind, "N": n * n, "parameter": param, "size_bits": t.size_bits,
                 "random_access": True, **extra, **ev}, arrays)

    fp = fingerprint(vi=store.read_attrs(vi_path).get("created"), keys=keys,
                     starts=starts_per_axis, seed=seed, max_steps=max_steps, code=code)
    rows, arrays, ckpt = resumable_steps(path, fp, keys, compute)
    store.write_store(path, arrays, store.provenance(
        __name__, kind="peers", task="puddle", n=n, n_actions=M, blocking=blocking.to_dict(),
        summary=json.loads(pd.DataFrame(rows).to_json(orient="records"))))
    ckpt.clear()
    df = pd.DataFrame(rows)
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


# ----------------------------------------------------------------------------- the comparison
POINT_COLUMNS = ["kind", "N", "parameter", "size_bits", "minus_J_steps", "minus_J_stderr",
                 "capped_runs", "n_runs", "random_access"]


def comparison_points(plain, vq, vq_after_vi, value_functions, trees_table, peer_table) -> pd.DataFrame:
    """Every policy of every kind as (kind, N, parameter, size, -J) on one set of axes."""
    parts = [plain.assign(kind="map", parameter=0),
             vq.assign(kind="vq_map", parameter=vq["n_codewords"]),
             vq_after_vi.assign(kind="vq_map_after_vi", parameter=vq_after_vi["n_codewords"]),
             vq_after_vi.assign(kind="dlvq_map", parameter=vq_after_vi["n_codewords"],
                                size_bits=vq_after_vi["dlvq_size_bits"]),
             value_functions.assign(kind=value_functions["kind"] + "_value_function",
                                    parameter=[f"l={a},z={b}" for a, b in
                                               zip(value_functions["samples"], value_functions["bits"])]),
             trees_table.assign(kind="binary_tree", parameter=trees_table["n_nodes_requested"]),
             peer_table]
    out = []
    for p in parts:
        p = p.copy()
        for col in POINT_COLUMNS:
            if col not in p:
                p[col] = np.nan if col != "random_access" else True
        out.append(p[POINT_COLUMNS])
    df = pd.concat(out, ignore_index=True)
    df["random_access"] = df["random_access"].astype(bool)
    # VQ and DLVQ maps are run by the maps' simulator from the maps' starts
    maps_runs = plain["n_runs"].iloc[0] if "n_runs" in plain and len(plain) else np.nan
    df["n_runs"] = df["n_runs"].fillna(maps_runs)
    df["parameter"] = [_parameter_text(p) for p in df["parameter"]]
    return df


def _parameter_text(p) -> str:
    """N_c, N_node, leaf count or (l, z) as text; whole numbers without a decimal point."""
    if isinstance(p, (int, np.integer)):
        return str(int(p))
    if isinstance(p, (float, np.floating)):
        return "" if np.isnan(p) else (str(int(p)) if float(p).is_integer() else f"{p:g}")
    return str(p)


def smallest_per_target(points: pd.DataFrame, targets) -> pd.DataFrame:
    """For each target -J, the smallest policy of each kind that reaches it (-J <= target)."""
    rows = []
    for target in targets:
        for kind, g in points.groupby("kind", sort=True):
            ok = g[g["minus_J_steps"] <= target]
            row = {"target_minus_J_steps": target, "kind": kind}
            if len(ok):
                best = ok.sort_values(["size_bits", "minus_J_steps"]).iloc[0]
                row.update({k: best[k] for k in ("N", "parameter", "size_bits", "minus_J_steps",
                                                 "minus_J_stderr", "n_runs", "random_access")})
            rows.append(row)
    return pd.DataFrame(rows)
