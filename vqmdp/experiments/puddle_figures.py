"""Puddle-world figures drawn from several stores: load the maps, pair and label them, simulate
where a figure shows runs, and hand plain data to ``vqmdp.plots.puddle``. Each ``fig*`` returns
the (saved, closed) matplotlib Figure."""
from __future__ import annotations

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..plots import puddle as puddle_plots
from ..sim import puddle as sim
from ..tasks.puddle import wall_share
from ..vq.vqmap import VQMap
from .puddle import load_solution
from .puddle_vq import load_vqmaps


def fig2_11(vi_path, starts: dict, seed: int, png):
    """Fig. 2.11: the agent's path from each named start (name -> (x, y)), seeds seed, seed+1..."""
    n, _, policy, terminal = load_solution(vi_path)
    paths = {name: sim.trajectory(policy, n, start, seed=seed + k)
             for k, (name, start) in enumerate(starts.items())}
    return puddle_plots.puddle_trajectories(policy, n, paths, png, terminal)


def fig3_10(vi_path, vq_paths, n_codewords: int, png):
    """Fig. 3.10: the map of ``vi_path`` and its N_c = ``n_codewords`` VQ map in each store of
    ``vq_paths`` (one blocking each)."""
    n, _, policy, terminal = load_solution(vi_path)
    maps = {}
    for path in vq_paths:
        vqmap = load_vqmaps(path)[n_codewords]
        wy, wx = vqmap.blocking.widths
        maps[f"(w_x, w_y) = ({wx}, {wy})"] = vqmap
    return puddle_plots.vq_structure(policy, terminal, n, maps, png,
                                     f"VQ maps of the N = {n}$^2$ map, N_c = {n_codewords} "
                                     "(Fig. 3.10)")


def _uncompressed(vi_paths: dict, n: int):
    """(policy, terminal) of the n x n map."""
    _, _, policy, terminal = load_solution(vi_paths[n])
    return policy, terminal


def _equivalent_vqmap(row, vq_paths: dict):
    """(n, VQ map) that a row of Table 3.1 names as no less efficient than its map."""
    n = int(round(np.sqrt(row["vq_N"])))
    return n, load_vqmaps(vq_paths[n])[int(row["vq_n_codewords"])]


def efficiency_pairs(table: pd.DataFrame, vi_paths: dict, vq_paths: dict) -> list:
    """Fig. 3.12's columns: per row of Table 3.1 (rows with a VQ map), the uncompressed map and
    the smaller VQ map no less efficient, each as (policy, n, terminal, label)."""
    pairs = []
    for _, row in table.iterrows():
        n0 = int(round(np.sqrt(row["N"])))
        p0, t0 = _uncompressed(vi_paths, n0)
        n1, vqmap = _equivalent_vqmap(row, vq_paths)
        pairs.append(((p0, n0, t0, f"N = {n0}$^2$: {int(row['size_bits'])} bit, "
                                   f"-J = {row['minus_J_steps']:.2f}"),
                      (vqmap.to_policy(), n1, _uncompressed(vi_paths, n1)[1],
                       f"VQ map of N = {n1}$^2$, N_c = {vqmap.n_codewords}: {vqmap.size_bits} bit, "
                       f"-J = {row['vq_minus_J_steps']:.2f}")))
    return pairs


def visit_trails(table: pd.DataFrame, vi_paths: dict, vq_paths: dict, trails: dict,
                 evaluation: dict) -> dict:
    """Fig. 3.13's panels (label -> visits per cell): the two uncompressed maps of
    ``trails["uncompressed"]`` and, between them, the VQ map Table 3.1 pairs with the first;
    the runs are those of the evaluation (same starts, seed and cap)."""
    starts = sim.start_points(evaluation["starts_per_axis"])

    def visits(policy, n):
        return sim.visit_counts(policy, n, starts, evaluation["seed"], evaluation["max_steps"],
                                trails["cells_per_axis"])

    first, second = trails["uncompressed"]
    counts = {f"(i) N = {first}$^2$": visits(_uncompressed(vi_paths, first)[0], first)}
    row = table[table["N"] == first * first]
    if len(row):
        n1, vqmap = _equivalent_vqmap(row.iloc[0], vq_paths)
        counts[f"(ii) VQ map of N = {n1}$^2$, N_c = {vqmap.n_codewords}"] = visits(
            vqmap.to_policy(), n1)
    counts[f"(iii) N = {second}$^2$"] = visits(_uncompressed(vi_paths, second)[0], second)
    return counts


def fig3_12_13(table_csv, vi_paths: dict, vq_paths: dict, trails: dict, evaluation: dict,
               fig3_12_png, fig3_13_png):
    """Fig. 3.12 (maps and their smaller VQ maps) and Fig. 3.13 (the agent's trails)."""
    table = pd.read_csv(table_csv).dropna(subset=["vq_N"])
    fig3_12 = puddle_plots.map_pairs(
        efficiency_pairs(table, vi_paths, vq_paths), fig3_12_png,
        "Uncompressed maps (top) and smaller VQ maps no less efficient (bottom) (Fig. 3.12)")
    runs = evaluation["starts_per_axis"] ** 2
    m = trails["cells_per_axis"]
    fig3_13 = puddle_plots.visit_trails(
        visit_trails(table, vi_paths, vq_paths, trails, evaluation), fig3_13_png,
        f"Trails of the agent over {runs:,} runs, {m}$^2$ cells (Fig. 3.13)")
    return fig3_12, fig3_13


def fig4_7(vi_path, vq_path, vqvi_path, evaluation_csv, before_csv, n_codewords: int, png):
    """Fig. 4.7: the N_c = ``n_codewords`` VQ map before value iteration and after each of its
    two algorithms (Fig. 4.4 free, Fig. 4.5 monotone), labelled with their -J."""
    n, _, _, terminal = load_solution(vi_path)
    c = n_codewords
    before = load_vqmaps(vq_path)[c]
    after = pd.read_csv(evaluation_csv)
    prior = pd.read_csv(before_csv).set_index("n_codewords").loc[c]
    maps = [(before.to_policy(), n, terminal,
             f"(a) PNN + Lloyd: {before.size_bits} bit, -J = {prior['minus_J_steps']:.2f}, "
             f"{int(prior['capped_runs'])} of {int(prior['n_runs'])} runs capped")]
    for label, method in (("(b) Fig. 4.4 (free)", "free"), ("(c) Fig. 4.5 (monotone)", "monotone")):
        vqmap = VQMap(before.omega, store.read_array(vqvi_path, f"codebook_{method}_{c}"),
                      before.blocking, before.n_actions)
        row = after[(after["n_codewords"] == c) & (after["method"] == method)].iloc[0]
        maps.append((vqmap.to_policy(), n, terminal,
                     f"{label}: -J = {row['minus_J_steps']:.2f}, {int(row['capped_runs'])} of "
                     f"{int(row['n_runs'])} runs capped"))
    return puddle_plots.map_row(maps, png, f"The N = {n}$^2$, N_c = {c} VQ map before and after "
                                           "value iteration (Fig. 4.7)")


def fig7_2(vi_path, vq_paths, n_codewords: int, png):
    """Fig. 7.2: the map of ``vi_path`` compressed with the measure of each store in ``vq_paths``."""
    n, _, policy, terminal = load_solution(vi_path)
    maps = {}
    for path in vq_paths:
        measure = store.read_attrs(path)["measure"]
        maps[f"{measure.replace('_', ' ')}, N_c = {n_codewords}"] = load_vqmaps(path)[n_codewords]
    return puddle_plots.measure_maps(policy, terminal, n, maps, png,
                                     f"The N = {n}$^2$ map compressed with each distortion "
                                     "measure; strips: the cluster of each vector (Fig. 7.2)")


def better_vq_maps(vq_maps: pd.DataFrame, plain: pd.DataFrame, n: int) -> pd.DataFrame:
    """Fig. 3.19's choice: the N = n^2 map's state-value VQ maps (horizontal blocking) whose -J
    is below the uncompressed map's, smallest first; ``plain`` is fig2_13.csv."""
    minus_J = float(plain.loc[plain["N"] == n * n, "minus_J_steps"].iloc[0])
    rows = vq_maps[(vq_maps["N"] == n * n) & (vq_maps["w_x"] == n) & (vq_maps["w_y"] == 1)
                   & (vq_maps["distortion"] == "state_value")]
    better = rows[rows["minus_J_steps"] < minus_J].sort_values("size_bits")
    return better.assign(uncompressed_minus_J_steps=minus_J)


def fig3_19(vq_maps_csv, plain_csv, vi_path, vq_path, n: int, png, csv):
    """Fig. 3.19: (a) the N = n^2 map, (b) the largest and (c) the smallest of its VQ maps that
    are more efficient than it. The thesis calls such maps an accident of coarse grids
    (Sec. 3.7); a run with none draws the map alone and says so."""
    better = better_vq_maps(pd.read_csv(vq_maps_csv), pd.read_csv(plain_csv), n)
    better.to_csv(csv, index=False)
    _, _, policy, terminal = load_solution(vi_path)
    plain = pd.read_csv(plain_csv)
    row = plain[plain["N"] == n * n].iloc[0]
    maps = [(policy, n, terminal, f"(a) N = {n}$^2$: {int(row['size_bits'])} bit, "
                                  f"-J = {row['minus_J_steps']:.2f}")]
    vqmaps = load_vqmaps(vq_path)
    picks = better.iloc[[-1, 0]] if len(better) > 1 else better   # (b) largest, (c) smallest
    for label, pick in zip(("(b)", "(c)"), picks.itertuples()):
        vqmap = vqmaps[int(pick.n_codewords)]
        maps.append((vqmap.to_policy(), n, terminal,
                     f"{label} N_c = {vqmap.n_codewords}: {vqmap.size_bits} bit, "
                     f"-J = {pick.minus_J_steps:.2f}"))
    title = ("VQ maps more efficient than the uncompressed map (Fig. 3.19)" if len(better)
             else f"No VQ map of N = {n}$^2$ beats it in this run (Fig. 3.19)")
    return puddle_plots.map_row(maps, png, title)


def figA_1(n: int, cell, successor, png):
    """Fig. A.1: App. A.2's share of P between the two wall cells nearest the crossing, as
    ``tasks.puddle.wall_share`` computes it for ``cell`` -> ``successor`` (both (iy, ix))."""
    c1, p1, c2, p2 = wall_share(n, cell[0], cell[1], successor[0], successor[1])
    cells = [divmod(int(c1), n)] + ([divmod(int(c2), n)] if p2 > 0 else [])
    shares = [float(p1)] + ([float(p2)] if p2 > 0 else [])
    return puddle_plots.wall_share(n, tuple(cell), tuple(successor), cells, shares, png)
