"""Transitions + value iteration for the puddle world, separable operator vs materialised CSR.

Run: python benchmarks/bench_puddle_vi.py [--repeats 3] [--threads 2]
Writes results/bench/puddle_vi.csv. Medians over repeats; compile time excluded (warm-up).
The CSR peer is the same MDP with every row materialised and swept by Fig. 2.5 cell by cell.
"""
from __future__ import annotations

import argparse
import numba
import pandas as pd

from common import median_time, write_csv

from vqmdp import dp
from vqmdp.experiments.warmup import compile_kernels
from vqmdp.tasks import puddle


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 200, 400])
    ap.add_argument("--csr-max-n", type=int, default=200, help="largest n to materialise")
    ap.add_argument("--out", default="results/bench/puddle_vi.csv")
    args = ap.parse_args()
    numba.set_num_threads(args.threads)
    compile_kernels()
    rows = []
    for n in args.sizes:
        t_build, model = median_time(lambda: puddle.build_model(n), args.repeats)
        t_vi, res = median_time(lambda: dp.value_iteration(model, theta=1e-6), args.repeats)
        rows.append({"n": n, "N": n * n, "method": "separable", "threads": args.threads,
                     "transitions_s": t_build, "value_iteration_s": t_vi,
                     "total_s": t_build + t_vi, "sweeps": res.sweeps,
                     "s_per_sweep": t_vi / res.sweeps})
        if n <= args.csr_max_n:
            t_mat, sparse = median_time(lambda: puddle.build_model(n).to_sparse(), 1)
            t_vi2, res2 = median_time(lambda: dp.value_iteration(sparse, theta=1e-6), args.repeats)
            rows.append({"n": n, "N": n * n, "method": "csr", "threads": 1,
                         "transitions_s": t_mat, "value_iteration_s": t_vi2,
                         "total_s": t_mat + t_vi2, "sweeps": res2.sweeps,
                         "s_per_sweep": t_vi2 / res2.sweeps, "nnz": sparse.nnz,
                         "max_abs_dV": float(abs(res2.V - res.V).max())})
        print(rows[-1] if n > args.csr_max_n else rows[-2:], flush=True)
    df = pd.DataFrame(rows)
    write_csv(df, args.out, "%.4g")
    print(df.to_string(index=False))


if __name__ == "__main__":
    main()
