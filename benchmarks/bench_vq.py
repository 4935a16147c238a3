"""PNN + Lloyd on the puddle world's N = 400^2 map, horizontal blocking, whole N_c grid;
the exact PNN against the brute-force PNN of Fig. 3.8 at the same N_nu = 400.

Run: python benchmarks/bench_vq.py [--n 400] [--repeats 3]
Writes results/bench/vq.csv. Medians over repeats; numba compilation excluded.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numba
import pandas as pd

from _timing import median_time

from vqmdp import dp
from vqmdp.experiments.warmup import compile_kernels
from vqmdp.tasks import puddle
from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.lloyd import lloyd
from vqmdp.vq.pnn import pnn, pnn_bruteforce

GRID = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 16, 32, 64, 128, 256]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=400)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default="results/bench/vq.csv")
    args = ap.parse_args()
    numba.set_num_threads(args.threads)
    compile_kernels()
    model = puddle.build_model(args.n)
    result = dp.value_iteration(model, theta=1e-6)
    blocking = Blocking.horizontal((args.n, args.n))
    table = vqd.blocked(vqd.state_value_distortion(model, result.V, result.policy), blocking)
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
    df = pd.DataFrame(rows)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out, index=False, float_format="%.4g")
    print(df.to_string(index=False))


if __name__ == "__main__":
    main()
