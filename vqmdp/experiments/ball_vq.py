"""Going to ball (thesis Sec. 6.2.2-6.2.6): the figures of the map, entropy per slicing axis,
the VQ grid over the blockings of Eq. 6.14, the tables and figures drawn from it, and
conditions I-III. (Kept apart from ``ball`` so that value iteration's code hash leaves out
the clustering and plotting code.)

Readings: VQ maps are PNN clusterings (the thesis builds every N_c of a blocking from one PNN
run, Sec. 6.2.3) of the state-value distortion, no Lloyd refinement, in three partitions along
theta (Eq. 6.13); vectors with no distortion at all (every state's ball off the field) are set
aside (``vq.pnn.pnn_free_vectors_aside``); a compression-ratio target 1 : rho picks, per blocking, the largest VQ map no
larger than rho times the uncompressed map.
"""
from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..mdp import factored as fm
from ..sim import ball as sim
from ..tasks import ball as tb
from ..tasks.ball_blockings import blocking_name, parse_blocking, xy_blocking
from ..vq.blocking import Blocking
from ..vq.distortion import state_value_distortion_from_q
from ..vq.entropy import normalised_entropy
from ..vq.multilayer import layered_vqmap
from ..vq.partition import Partition, PartitionedMap
from ..vq.pnn import pnn_free_vectors_aside
from ..vq.vqmap import VQMap
from .ball import AXES, THESIS_SUCCESS, load_operator, load_policy, off_field_of

log = logging.getLogger(__name__)

THESIS_TABLE6_5 = {"x": 0.75, "y": 0.93, "theta": 1.50, "r": 1.82, "phi": 1.82}
N_C_STOPS = tuple(range(1, 10)) + tuple(range(10, 100, 10)) + tuple(range(100, 1000, 100))
FORBIDDEN_COST = 2 * fm.SATURATED * fm.COST_UNIT  # [steps], in the distortion only


def table6_5(vi_path, csv_path) -> pd.DataFrame:
    """Eq. 4.4 for the five slicings, each vector one slice perpendicular to an axis."""
    grid, policy = load_policy(vi_path)
    rows = []
    for axis, name in enumerate(AXES):
        widths = list(grid.shape)
        widths[axis] = 1
        h = normalised_entropy(policy, Blocking(grid.shape, tuple(widths)), len(tb.ACTIONS))
        rows.append({"slices_perpendicular_to": name,
                     **{f"w_{a}": w for a, w in zip(AXES, widths)},
                     "entropy": h, "thesis_entropy": THESIS_TABLE6_5[name]})
    df = pd.DataFrame(rows)
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


# ----------------------------------------------------------------------------- VQ grid
def distortion(grid: tb.BallGrid, op: fm.FactoredMDP, costs, policy,
               zero_off_field: str | None = None) -> np.ndarray:
    """Eq. 3.22 with V = -cost: d(s, a) = Q-cost(s, a) - Q-cost(s, pi(s)) [steps]; an action
    that is not allowed costs twice the saturation (more than any allowed action, whose cost
    is at most one step plus the saturation), and states without an allowed action, like
    final states, have no distortion.

    ``zero_off_field`` (an off-field test, "corners" or "centre"; None: off): no distortion
    either where the ball is off the field (``tb.off_field_mask``), as the Acrobot's hopeless
    states. No trial ever visits such a state (the ball is on the field), but with their
    long, slowly settling costs (NOTES.md) their distortions dwarf the others' and PNN
    would spend codewords on them: on the thesis's grid the thesis's (1, 1, 3, 9, 15),
    N_c = 8 map succeeds from 87 % of random cells with them and above 99 % without."""
    Q = fm.q_costs(op, costs).astype(np.float64)
    dead = ~np.isfinite(Q).any(axis=1)
    Q[~np.isfinite(Q)] = FORBIDDEN_COST
    if zero_off_field is not None:
        dead |= tb.off_field_mask(grid, zero_off_field)
    return state_value_distortion_from_q(-Q, policy, op.terminal, zero_where=dead)


def map_distortion(tables_path, vi_path, zero_off_field: bool | None = None):
    """(grid, operator, policy, distortions) of a solved map, the operator under the value
    iteration's off-field reading, the distortion zero off the field as that reading says
    (``zero_off_field`` True or False overrides it)."""
    off = off_field_of(vi_path)
    grid, op = load_operator(tables_path, off)
    _, policy = load_policy(vi_path)
    zero = off.zero_distortion if zero_off_field is None else zero_off_field
    d = distortion(grid, op, store.read_array(vi_path, "costs"), policy,
                   off.test if zero else None)
    return grid, op, policy, d


def compress_blocking(tables_path, vi_path, widths, csv_path, labels_path, n_parts: int,
                      n_trials: int, max_steps: int, seed: int, start_distribution: str,
                      stops=N_C_STOPS) -> pd.DataFrame:
    """PNN per partition for one blocking; every VQ map at ``stops`` evaluated against the
    uncompressed map from the same starts (Steps 1-3, Sec. 6.2.4)."""
    grid, op, policy, d = map_distortion(tables_path, vi_path)
    M = len(tb.ACTIONS)
    starts = sim.random_starts(grid, n_trials, start_distribution, seed, op.terminal)
    base = sim.run(policy, grid, starts, max_steps, terminal=op.terminal)
    t0 = time.perf_counter()
    part, per_part, entropy, labels = partitioned_pnn(d, policy, grid.shape, widths, n_parts,
                                                      stops, M)
    pnn_seconds = time.perf_counter() - t0
    rows = []
    n_vectors = per_part[0][0].n_vectors
    for c in [c for c in stops if c <= n_vectors]:
        vq = partitioned_map(part, per_part, c, M)
        vq_policy = vq.to_policy()
        tr = sim.run(vq_policy, grid, starts, max_steps, terminal=op.terminal)
        both = base.success & tr.success
        rows.append({"blocking": blocking_name(widths),
                     **{f"w_{a}": int(w) for a, w in zip(AXES, widths)},
                     "n_elements": per_part[0][0].n_elements, "n_vectors": n_vectors,
                     "n_codewords": c, "size_bits": vq.size_bits,
                     "compression_ratio": vq.size_bits / (grid.n_states * 6),
                     "entropy": float(np.mean(entropy)),
                     "failure_rate_percent": 100.0 * (1.0 - tr.success_rate),
                     "uncompressed_failure_rate_percent": 100.0 * (1.0 - base.success_rate),
                     "step_loss": float((tr.steps[both] - base.steps[both]).mean())
                     if both.any() else np.nan,
                     "mean_steps": tr.mean_steps, "uncompressed_mean_steps": base.mean_steps,
                     "changed_actions": int((vq_policy != policy).sum()),
                     "distortion_total": float(sum(cl[c].total for _, cl in per_part))})
    df = pd.DataFrame(rows)
    df.to_csv(csv_path, index=False, float_format="%.6g")
    np.savez_compressed(labels_path, **labels)
    log.info("%s: PNN %.1f s, %d maps", blocking_name(widths), pnn_seconds, len(rows))
    return df


def partitioned_pnn(d, policy, shape, widths, n_parts: int, stops, n_actions: int):
    """PNN per partition along theta (Eq. 6.13) of the distortions ``d`` (N, M) for one
    blocking: (partition, [(blocking, {N_c: clustering})] per part, the parts' normalised
    entropies of ``policy``, labels "p{part}_n{N_c}")."""
    part = Partition.even(shape, 2, n_parts)
    labels, entropy, per_part = {}, [], []
    for j in range(n_parts):
        states = part.states(j)
        blocking = Blocking(part.part_shape(j), tuple(widths))
        entropy.append(normalised_entropy(policy[states], blocking, n_actions))
        table = blocking.vectors(d[states])
        cs = [c for c in stops if c <= blocking.n_vectors]
        clusterings = pnn_free_vectors_aside(table, cs)
        per_part.append((blocking, clusterings))
        for c, cl in clusterings.items():
            labels[f"p{j}_n{c}"] = cl.assignment.astype(np.int32)
    return part, per_part, entropy, labels


def partitioned_map(part, per_part, n_codewords: int, n_actions: int) -> PartitionedMap:
    """The VQ map of ``partitioned_pnn``'s clusterings with ``n_codewords`` per part."""
    return PartitionedMap(part, [VQMap.from_clustering(cl[n_codewords], blk, n_actions)
                                 for blk, cl in per_part])


def vq_map(tables_path, vi_path, widths, n_codewords: int, n_parts: int,
           zero_off_field: bool | None = None):
    """One partitioned VQ map, rebuilt by PNN (for figures and the chosen map)."""
    grid, op, policy, d = map_distortion(tables_path, vi_path, zero_off_field)
    part = Partition.even(grid.shape, 2, n_parts)
    sub = []
    for j in range(n_parts):
        blocking = Blocking(part.part_shape(j), tuple(widths))
        c = min(n_codewords, blocking.n_vectors)
        table = blocking.vectors(d[part.states(j)])
        sub.append(VQMap.from_clustering(pnn_free_vectors_aside(table, [c])[c], blocking,
                                         len(tb.ACTIONS)))
    return PartitionedMap(part, sub)


def collect(csv_paths, path) -> pd.DataFrame:
    df = pd.concat([pd.read_csv(p) for p in csv_paths], ignore_index=True)
    df["entropy_rank"] = df.groupby("n_codewords")["entropy"].rank(method="min")
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def at_ratio(grid_df: pd.DataFrame, ratio: float) -> pd.DataFrame:
    """Per blocking, the largest VQ map with size <= ratio x the uncompressed map."""
    ok = grid_df[grid_df["compression_ratio"] <= ratio]
    pick = ok.loc[ok.groupby("blocking")["size_bits"].idxmax()].copy()
    pick["target_ratio"] = ratio
    for col, name in (("entropy", "entropy_rank"), ("failure_rate_percent", "failure_rank"),
                      ("step_loss", "step_loss_rank")):
        pick[name] = pick[col].rank(method="min").astype(int)
    return pick.sort_values("entropy").reset_index(drop=True)


def rankings(grid_df, ratio: float, path, top: int = 5) -> pd.DataFrame:
    """Table 6.6 / 6.7: the top VQ maps by entropy, failure rate and step loss."""
    pick = at_ratio(grid_df, ratio)
    parts = []
    for crit, col in (("entropy", "entropy"), ("failure_rate", "failure_rate_percent"),
                      ("step_loss", "step_loss")):
        t = pick.sort_values([col, "entropy"]).head(top).copy()
        t.insert(0, "order", np.arange(1, len(t) + 1))
        t.insert(0, "ranked_by", crit)
        parts.append(t)
    cols = ["ranked_by", "order", "blocking", "n_codewords", "size_bits", "compression_ratio",
            "failure_rate_percent", "failure_rank", "step_loss", "step_loss_rank", "entropy",
            "entropy_rank"]
    df = pd.concat(parts)[cols]
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def table6_8(grid_df, path, top: int = 3) -> pd.DataFrame:
    per = grid_df.drop_duplicates("blocking").sort_values("entropy").head(top)
    df = per[["blocking", *[f"w_{a}" for a in AXES], "entropy", "n_elements"]].copy()
    df.insert(0, "set", list("ABC")[:len(df)])
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def chosen(grid_df, tables_path, vi_path, n_parts: int, path, min_success: float = 0.99):
    """The smallest VQ map with more than 99 % success, and its DLVQ (two-layer) size.

    Where no map succeeds that often (small grids whose uncompressed map does not either),
    the smallest map within one point of the uncompressed map's failure rate, else the map
    that fails least; ``rule`` in the output says which."""
    fail = grid_df["failure_rate_percent"]
    rules = (("success above min_success", fail < 100.0 * (1.0 - min_success)),
             ("within 1 point of the uncompressed map",
              fail <= grid_df["uncompressed_failure_rate_percent"] + 1.0),
             ("fewest failures", fail == fail.min()))
    rule, mask = next((r, m) for r, m in rules if m.any())
    best = grid_df[mask].sort_values(["size_bits", "failure_rate_percent"]).iloc[0]
    widths = parse_blocking(best["blocking"])
    vq = vq_map(tables_path, vi_path, widths, int(best["n_codewords"]), n_parts)
    dlvq_bits = sum(layered_vqmap(s).size_bits for s in vq.submaps)
    out = {"rule": rule, "min_success": min_success,
           "blocking": best["blocking"], "n_codewords": int(best["n_codewords"]),
           "size_bits": int(vq.size_bits), "compression_ratio": float(best["compression_ratio"]),
           "failure_rate_percent": float(best["failure_rate_percent"]),
           "dlvq_size_bits": int(dlvq_bits), "dlvq_over_vq": dlvq_bits / vq.size_bits,
           "off_field": off_field_of(vi_path).to_dict(),
           "thesis": {"blocking": "w1-1-3-9-15", "n_codewords": 8, "compression_ratio": 0.015,
                      "dlvq_over_vq": 0.87}}
    Path(path).write_text(json.dumps(out, indent=1))
    return out, vq


def table6_9(tables_path, vi_path, chosen_path, n_parts: int, path, n_trials: int,
             max_steps: int, seed: int, noise: dict) -> pd.DataFrame:
    """Conditions I-III in simulation, noisy sensing, uncompressed against the chosen map."""
    grid, op = load_operator(tables_path, vi_path)
    _, policy = load_policy(vi_path)
    ch = json.loads(Path(chosen_path).read_text())
    vq = vq_map(tables_path, vi_path, parse_blocking(ch["blocking"]), ch["n_codewords"], n_parts)
    maps = {"uncompressed": policy, "vq": vq.to_policy()}
    sensor = sim.SensorNoise(**noise)
    thesis = {"I": (1.00, 21.1, 1.00, 21.1), "II": (0.96, 30.0, 0.94, 29.2),
              "III": (0.68, 28.5, 0.68, 27.2)}
    rows = []
    for k, cond in enumerate(("I", "II", "III")):
        starts = sim.condition_starts(cond, n_trials, seed + k)
        row = {"condition": cond, "n_trials": n_trials}
        for name, pol in maps.items():
            for mode, nz in (("noisy", sensor), ("exact", None)):
                tr = sim.run(pol, grid, starts, max_steps, noise=nz, seed=seed + k,
                             terminal=op.terminal)
                row[f"{name}_{mode}_success_rate"] = tr.success_rate
                row[f"{name}_{mode}_mean_steps"] = tr.mean_steps
        t = thesis[cond]
        row.update({"thesis_uncompressed_success_rate": t[0], "thesis_uncompressed_mean_steps":
                    t[1], "thesis_vq_success_rate": t[2], "thesis_vq_mean_steps": t[3]})
        rows.append(row)
    df = pd.DataFrame(rows)
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def dp_figures(vi_path, fig6_10_png, fig6_11_png, fig6_12_png, fig6_13_png, max_steps: int,
               seed: int, n_trajectories: int = 6) -> None:
    # imported where drawn: matplotlib loads in the figure jobs only, not in each compress job
    # or config check that imports this module
    from ..plots import ball as ball_plots

    grid, policy = load_policy(vi_path)
    costs = store.read_array(vi_path, "costs")
    arrays, _ = store.read_store(vi_path)
    ball_plots.fig6_10(arrays["deltas"], fig6_10_png,
                       on_field={k: arrays[a] for k, a in (
                           ("ball on the field (centre)", "deltas_on_field"),
                           ("ball on the field at a corner", "deltas_not_off_field"))
                           if a in arrays},
                       thesis_sweeps={"Δ < 1 (41)": 41, "Δ = 0.01 (160)": 160,
                                      "Δ = 0 (256)": 256})
    ball_plots.fig6_11(grid, costs * fm.COST_UNIT, fig6_11_png)
    ball_plots.fig6_12(grid, policy, fig6_12_png,
                       title="State-action map, ball at (0, -1200) mm")
    starts = sim.random_starts(grid, n_trajectories, "cells", seed + 7)
    _, traj = sim.run(policy, grid, starts, max_steps, record=True)
    ball_plots.fig6_13(traj, starts, fig6_13_png)


def vq_tables(map_csvs, tables_path, vi_path, n_parts: int, ratios, out) -> None:
    """The grid over blockings and N_c, and every table and figure drawn from it."""
    from ..plots import ball as ball_plots

    grid_df = collect(map_csvs, out.grid)
    picks = {r: at_ratio(grid_df, r) for r in ratios}
    pd.concat(picks.values()).to_csv(out.fig6_14_csv, index=False, float_format="%.6g")
    ball_plots.fig6_14(picks, out.fig6_14)
    rankings(grid_df, ratios[0], out.table6_6)
    rankings(grid_df, ratios[-1], out.table6_7)
    sets = table6_8(grid_df, out.table6_8)
    curves = grid_df.merge(sets[["set", "blocking"]], on="blocking")
    curves.to_csv(out.fig6_15_csv, index=False, float_format="%.6g")
    ball_plots.fig6_15(curves, out.fig6_15)
    chosen(grid_df, tables_path, vi_path, n_parts, out.chosen)


def vq_figures(tables_path, vi_path, labels_path, n_parts: int, fig6_16_png, fig6_17_png,
               panels=(20, 10, 8, 7, 6, 5), n_codewords_map: int = 7) -> None:
    """Fig. 6.16: the clustering of the first partition's (x, y) vectors as N_c falls;
    Fig. 6.17: the VQ map with N_c = 7 on the slice of Fig. 6.12. ``labels_path``: the
    labels.npz of the blocking ``xy_blocking(grid, n_parts)``."""
    from ..plots import ball as ball_plots

    grid, _ = load_policy(vi_path)
    widths = xy_blocking(grid, n_parts)
    labels = np.load(labels_path)
    by_nc = {c: labels[f"p0_n{c}"] for c in panels if f"p0_n{c}" in labels}
    ball_plots.fig6_16(by_nc, grid.shape[:2], fig6_16_png)
    vq = vq_map(tables_path, vi_path, widths, n_codewords_map, n_parts)
    ball_plots.fig6_12(grid, vq.to_policy(), fig6_17_png,
                       title=f"VQ map {blocking_name(widths)}, N_c = {n_codewords_map}, "
                             "ball at (0, -1200) mm")


# ----------------------------------------------------------------------------- the thesis's map
THESIS_MAP = {"blocking": "w1-1-3-9-15", "n_codewords": 8, "success_rate": 0.99}


def evaluation_rows(maps: dict, grid, terminal, n_trials: int, max_steps: int, seed: int,
                    base: dict | None = None) -> list[dict]:
    """Per map and start distribution (``sim.START_DISTRIBUTIONS``, the same starts for every
    map, and the starts of ``ball.evaluate``): success rate with its 95 % Wilson interval, and
    the mean steps of the successes with a 95 % normal interval."""
    from .loc import wilson  # loc imports this module

    rows = []
    for dist in sim.START_DISTRIBUTIONS:
        starts = sim.random_starts(grid, n_trials, dist, seed, terminal)
        for name, pol in maps.items():
            tr = sim.run(pol, grid, starts, max_steps, terminal=terminal)
            lo, hi = wilson(tr.success.sum(), n_trials)
            st = tr.steps[tr.success].astype(np.float64)
            half = 1.959964 * st.std(ddof=1) / np.sqrt(st.size) if st.size > 1 else np.nan
            rows.append({**(base or {}), "map": name, "starts": dist, "n_trials": n_trials,
                         "success_rate": tr.success_rate, "success_ci_low": float(lo),
                         "success_ci_high": float(hi), "failures": int((~tr.success).sum()),
                         "mean_steps": tr.mean_steps, "steps_ci_low": tr.mean_steps - half,
                         "steps_ci_high": tr.mean_steps + half})
    return rows


def thesis_map(tables_path, vi_path, blocking: str, n_codewords: int, n_parts: int,
               n_trials: int, max_steps: int, seed: int, csv_path,
               zero_off_field: bool | None = None) -> pd.DataFrame:
    """The thesis's VQ map of Sec. 6.2.5-6.2.6 ((1, 1, 3, 9, 15), N_c = 8 per sub-map, 3
    partitions along theta) rebuilt on our values and evaluated beside the uncompressed map:
    ``evaluation_rows`` from cells and from the field, the thesis's "more than 99 %" beside."""
    grid, op = load_operator(tables_path, vi_path)
    _, policy = load_policy(vi_path)
    vq = vq_map(tables_path, vi_path, parse_blocking(blocking), n_codewords, n_parts,
                zero_off_field)
    off = off_field_of(vi_path)
    zero = off.zero_distortion if zero_off_field is None else zero_off_field
    base = {"blocking": blocking, "n_codewords": n_codewords, "off_field_states": off.states,
            "off_field_test": off.test, "zero_off_field_distortion": bool(zero)}
    rows = evaluation_rows({"uncompressed": policy, "vq": vq.to_policy()}, grid, op.terminal,
                           n_trials, max_steps, seed, base)
    df = pd.DataFrame(rows)
    df["size_bits"] = np.where(df["map"] == "vq", vq.size_bits, grid.n_states * 6)
    df["compression_ratio"] = df["size_bits"] / (grid.n_states * 6)
    df["thesis_success_rate"] = np.where(df["map"] == "vq", THESIS_MAP["success_rate"],
                                         THESIS_SUCCESS)
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


# ----------------------------------------------------------------------------- off-field readings
def off_field_reading(tables_path, vi_path, csv_path, blocking: str, n_codewords: int,
                      n_parts: int, n_trials: int, max_steps: int, seed: int) -> pd.DataFrame:
    """One reading of the ball-off-the-field states (``tb.OffField``), measured: sweeps to
    Delta < 1, <= 0.01 and = 0 over all states and over the ball-on-field ones, saturated
    states, the costs on and off the field, and the uncompressed map and the thesis's VQ map
    (with the plain distortion and with it zero off the field) from cells and from the
    field."""
    from .ball import sweep_counts

    arrays, attrs = store.read_store(vi_path)
    grid, op = load_operator(tables_path, vi_path)
    off = off_field_of(vi_path)
    off_mask = tb.off_field_mask(grid, off.test)
    live = ~op.terminal
    steps = arrays["costs"].astype(np.float64) * fm.COST_UNIT
    base = {"off_field_states": off.states, "off_field_test": off.test,
            "n_off_field": int(off_mask.sum()),
            "saturated": int((arrays["costs"] == fm.SATURATED).sum()),
            "median_cost_on_field": float(np.median(steps[live & ~off_mask])),
            "median_cost_off_field": float(np.median(steps[live & off_mask]))
            if (live & off_mask).any() else np.nan,
            "max_cost_off_field": float(steps[live & off_mask].max())
            if (live & off_mask).any() else np.nan,
            "vi_seconds": float(arrays["seconds"].sum())}
    for key, name in (("deltas", "all"), ("deltas_on_field", "on_field"),
                      ("deltas_not_off_field", "not_off_field")):
        for threshold, n in sweep_counts(arrays[key]).items():
            base[f"sweeps_{name}_{threshold}"] = n
    maps = {"uncompressed": load_policy(vi_path)[1]}
    for zero in (False, True):
        vq = vq_map(tables_path, vi_path, parse_blocking(blocking), n_codewords, n_parts, zero)
        maps[f"vq_{'zero' if zero else 'plain'}_off_field_distortion"] = vq.to_policy()
    df = pd.DataFrame(evaluation_rows(maps, grid, op.terminal, n_trials, max_steps, seed,
                                      {**base, "blocking": blocking,
                                       "n_codewords": n_codewords}))
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


def collect_readings(csv_paths, path) -> pd.DataFrame:
    from .ball import THESIS_SWEEPS

    df = pd.concat([pd.read_csv(p) for p in csv_paths], ignore_index=True)
    for threshold, n in THESIS_SWEEPS.items():
        df[f"thesis_sweeps_{threshold}"] = n
    df.to_csv(path, index=False, float_format="%.6g")
    return df
