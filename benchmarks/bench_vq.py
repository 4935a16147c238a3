"""PNN + Lloyd on the puddle world's N = 400^2 map, horizontal blocking, whole N_c grid;
the exact PNN against the brute-force PNN of Fig. 3.8 at the same N_nu = 400; PNN over
N_p slabs of a partitioned map (Sec. 4.3.4) against PNN over the whole map.

Run: python benchmarks/bench_vq.py [--n 400] [--repeats 3]
Writes results/bench/vq.csv. Medians over repeats; numba compilation excluded.
"""
from __future__ import annotations

import argparse
import pandas as pd

from common import (horizontal_table, median_time, puddle_map_arguments, solved_puddle,
                    write_csv)

from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.lloyd import lloyd
from vqmdp.vq.partition import Partition
from vqmdp.vq.pnn import pnn, pnn_bruteforce

GRID = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 16, 32, 64, 128, 256]


def main():
    ap = argparse.ArgumentParser()
    puddle_map_arguments(ap, 400)
    ap.add_argument("--partition-n", type=int, default=200)
    ap.add_argument("--out", default="results/bench/vq.csv")
    args = ap.parse_args()
    model, result, d = solved_puddle(args.n, args.threads)
    blocking, table = horizontal_table(d, args.n)
    grid = [c for c in GRID if c <= blocking.n_vectors]

    t_pnn, clusters = median_time(lambda: pnn(table, grid), args.repeats)
    t_lloyd, refined = median_time(
        lambda: {c: lloyd(table, clusters[c].codebook) for c in grid}, args.repeats)
    t_brute, brute = median_time(lambda: pnn_bruteforce(table, grid), 1)
    same = all((brute[c].assignment == clusters[c].assignment).all() for c in grid)
    rows = [
        {"step": "pnn_exact", "n": args.n, "N_nu": blocking.n_vectors, "N_eps": blocking.n_elements,
         "n_grid": len(grid), "seconds": t_pnn},
        {"step": "lloyd_all_Nc", "n": args.n, "N_nu": blocking.n_vectors,
         "N_eps": blocking.n_elements, "n_grid": len(grid), "seconds": t_lloyd,
         "iterations": sum(r.iterations for r in refined.values())},
        {"step": "pnn_plus_lloyd", "n": args.n, "N_nu": blocking.n_vectors,
         "N_eps": blocking.n_elements, "n_grid": len(grid), "seconds": t_pnn + t_lloyd},
        {"step": "pnn_bruteforce", "n": args.n, "N_nu": blocking.n_vectors,
         "N_eps": blocking.n_elements, "n_grid": len(grid), "seconds": t_brute,
         "speedup_exact_vs_bruteforce": t_brute / t_pnn, "identical": same},
    ]
    # Sec. 4.3.4: PNN over N_p slabs instead of the whole map, on a blocking with many vectors
    # (rows of 20 cells of the --partition-n map): O(M N^3 / (N_eps N_p)^2) against N_p = 1.
    # At 400^2 (N_nu = 8,000) the whole-map PNN alone runs for more than 6 minutes.
    if args.partition_n != args.n:
        model, result, d = solved_puddle(args.partition_n, args.threads)
    fine = Blocking((args.partition_n, args.partition_n), (1, 20))
    whole = vqd.blocked(d, fine)
    target = 64
    t_whole, _ = median_time(lambda: pnn(whole, [target]), 1)
    for n_parts in (4, 8):
        part = Partition.even((args.partition_n, args.partition_n), 0, n_parts)
        slabs = [Blocking(part.part_shape(j), (1, 20)).vectors(d[part.states(j)])
                 for j in range(n_parts)]
        t_parts, _ = median_time(lambda: [pnn(s, [target // n_parts]) for s in slabs], 1)
        rows.append({"step": f"pnn_partitioned_Np{n_parts}", "n": args.partition_n,
                     "N_nu": fine.n_vectors, "N_eps": fine.n_elements, "n_grid": 1,
                     "seconds": t_parts, "whole_map_seconds": t_whole,
                     "speedup_partitioned": t_whole / t_parts})
    df = pd.DataFrame(rows)
    write_csv(df, args.out, "%.4g")
    print(df.to_string(index=False))


if __name__ == "__main__":
    main()
