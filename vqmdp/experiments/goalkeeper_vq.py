"""The goalkeeper's map compressed with the going-to-ball tools (Sec. 6.2.3-6.2.4): blockings
ranked by entropy, PNN per partition along theta on the state-value distortion, each VQ map
evaluated in the continuous simulator from the uncompressed map's starts; the smallest map
whose outcome rates all lie within 1 point of the uncompressed map's, and its DLVQ size
(beyond the thesis, which compresses no goalkeeper map).

Readings: only the 2,973,348 visible states are vector-quantised (their 5-D grid is what the
blockings of Eq. 6.14 cut); the 6,804 ball-invisible states keep their actions, stored plain
(ceil(log2 M) bits each) and counted in every map's size. The blocking widths are every
divisor of each axis of a partition, kept when min_elements <= N_eps <= max_elements; the
``n_blockings`` of least mean normalised entropy (Eq. 4.4) are compressed.
"""
from __future__ import annotations

import logging
import time

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..samap import StateActionMap
from ..sim import goalkeeper as sim
from ..tasks import goalkeeper as tg
from ..tasks.ball_blockings import blocking_name, blockings
from ..vq.blocking import Blocking
from ..vq.entropy import normalised_entropy
from ..vq.multilayer import layered_vqmap
from ..vq.partition import Partition
from .ball_vq import N_C_STOPS, distortion, partitioned_map, partitioned_pnn
from .goalkeeper import load_operator, load_policy

log = logging.getLogger(__name__)
AXES = ("x", "y", "theta", "r", "phi")
RATE_TOLERANCE = 0.01  # 1 point of every outcome rate


def ranked_blockings(grid: tg.GoalkeeperGrid, policy, n_parts: int, min_elements: int,
                     max_elements: int) -> pd.DataFrame:
    """Each candidate blocking with the mean over the partitions of the visible map's
    normalised entropy, least first."""
    part = Partition.even(grid.shape, 2, n_parts)
    visible = policy[:grid.n_visible]
    M = grid.actions.n_actions
    rows = []
    for widths in blockings(grid, n_parts, min_elements, max_elements,
                            tg.blocking_width_choices(grid, n_parts)):
        h = [normalised_entropy(visible[part.states(j)], Blocking(part.part_shape(j), widths),
                                M) for j in range(n_parts)]
        rows.append({"blocking": blocking_name(widths),
                     **{f"w_{a}": int(w) for a, w in zip(AXES, widths)},
                     "n_elements": int(np.prod(widths)), "entropy": float(np.mean(h))})
    df = pd.DataFrame(rows).sort_values(["entropy", "n_elements"]).reset_index(drop=True)
    df["entropy_rank"] = np.arange(1, len(df) + 1)
    return df


def _rates_row(trials: sim.GoalkeeperTrials) -> dict:
    return {**{f"rate_{k}": v for k, v in trials.rates().items()},
            "mean_steps": trials.mean_steps, "mean_cost_steps": float(trials.cost.mean())}


def compress(tables_path, vi_path, csv_path, blockings_csv, n_parts: int, min_elements: int,
             max_elements: int, n_blockings: int, n_trials: int, max_steps: int, seed: int,
             stops=N_C_STOPS) -> pd.DataFrame:
    """The compression table: the uncompressed map, then every VQ map of the ``n_blockings``
    least-entropy blockings at each N_c of ``stops``, with its size, outcome rates from the
    same ``n_trials`` starts, the largest rate change and whether it is the chosen map;
    ``blockings_csv``: every candidate blocking with its entropy."""
    grid, op = load_operator(tables_path)
    _, policy = load_policy(vi_path)
    M, nv = op.n_actions, grid.n_visible
    kinds = tg.final_kinds(grid)
    starts = sim.random_starts(grid, n_trials, "states", seed, kinds)
    base = sim.run(policy, grid, starts, max_steps, kinds)
    full_bits = StateActionMap(policy, M).size_bits
    invisible_bits = StateActionMap(policy[nv:], M).size_bits
    base_row = _rates_row(base)
    rows = [{"blocking": "uncompressed", "entropy": np.nan, "entropy_rank": 0,
             "n_codewords": np.nan, "size_bits": full_bits, "compression_ratio": 1.0,
             **base_row, "max_rate_change": 0.0, "changed_actions": 0}]
    ranked = ranked_blockings(grid, policy, n_parts, min_elements, max_elements)
    d = distortion(grid, op, store.read_array(vi_path, "costs"), policy)[:nv]
    chosen_maps = {}
    for _, b in ranked.head(n_blockings).iterrows():
        widths = tuple(int(b[f"w_{a}"]) for a in AXES)
        t0 = time.perf_counter()
        part, per_part, _, _ = partitioned_pnn(d, policy[:nv], grid.shape, widths, n_parts,
                                               stops, M)
        log.info("%s: PNN %.1f s", b["blocking"], time.perf_counter() - t0)
        for c in [c for c in stops if c <= per_part[0][0].n_vectors]:
            vq = partitioned_map(part, per_part, c, M)
            vq_policy = np.concatenate([vq.to_policy(), policy[nv:]])
            tr = sim.run(vq_policy, grid, starts, max_steps, kinds)
            row = _rates_row(tr)
            change = max(abs(row[f"rate_{k}"] - base_row[f"rate_{k}"]) for k in sim.OUTCOMES)
            bits = vq.size_bits + invisible_bits
            rows.append({"blocking": b["blocking"], "entropy": b["entropy"],
                         "entropy_rank": int(b["entropy_rank"]), "n_codewords": c,
                         "size_bits": bits, "compression_ratio": bits / full_bits, **row,
                         "max_rate_change": change,
                         "changed_actions": int((vq_policy != policy).sum())})
            chosen_maps[(b["blocking"], c)] = vq
    df = pd.DataFrame(rows)
    df["within_1_percent"] = df["max_rate_change"] <= RATE_TOLERANCE + 1e-12
    df["chosen"] = False
    df["dlvq_size_bits"] = np.nan
    ok = df[df["within_1_percent"] & (df["blocking"] != "uncompressed")]
    if len(ok):
        best = ok.sort_values(["size_bits", "max_rate_change"]).index[0]
        df.loc[best, "chosen"] = True
        vq = chosen_maps[(df.loc[best, "blocking"], int(df.loc[best, "n_codewords"]))]
        df.loc[best, "dlvq_size_bits"] = sum(layered_vqmap(s).size_bits
                                             for s in vq.submaps) + invisible_bits
    df.to_csv(csv_path, index=False, float_format="%.6g")
    ranked.to_csv(blockings_csv, index=False, float_format="%.6g")
    return df
