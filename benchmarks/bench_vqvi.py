"""Value iteration for VQ maps (Fig. 4.4, 4.5) on the separable grid against the same sweeps
over materialised CSR rows, on the puddle world's state-value VQ maps (horizontal blocking).

Run: python benchmarks/bench_vqvi.py [--n 200] [--n-codewords 32] [--repeats 3]
Writes results/bench/vqvi.csv. Medians over repeats; numba compilation excluded.
"""
from __future__ import annotations

import argparse
import numpy as np
import pandas as pd

from common import (horizontal_table, median_time, puddle_map_arguments, solved_puddle,
                    write_csv)

from vqmdp.vq.lloyd import lloyd
from vqmdp.vq.pnn import pnn
from vqmdp.vq.vqmap import VQMap
from vqmdp.vq.vqvi import vq_value_iteration


def main():
    ap = argparse.ArgumentParser()
    puddle_map_arguments(ap, 200)
    ap.add_argument("--n-codewords", type=int, default=32)
    ap.add_argument("--sweeps", type=int, default=20)
    ap.add_argument("--out", default="results/bench/vqvi.csv")
    args = ap.parse_args()
    model, result, d = solved_puddle(args.n, args.threads)
    blocking, table = horizontal_table(d, args.n)
    c = args.n_codewords
    clustering = lloyd(table, pnn(table, [c])[c].codebook).clustering
    vqmap = VQMap.from_clustering(clustering, blocking, model.n_actions)
    sparse = model.to_sparse()
    rows, outs = [], {}
    for kind, mdp in (("separable", model), ("csr", sparse)):
        for method in ("free", "monotone"):
            # a theta never reached: exactly --sweeps sweeps for every peer
            t, res = median_time(lambda: vq_value_iteration(
                mdp, vqmap, V0=result.V, method=method, theta=1e-300,
                max_sweeps=args.sweeps), args.repeats)
            outs[kind, method] = res
            rows.append({"mdp": kind, "method": method, "n": args.n, "n_codewords": c,
                         "sweeps": res.sweeps, "seconds": t, "seconds_per_sweep": t / res.sweeps})
    df = pd.DataFrame(rows)
    for method in ("free", "monotone"):
        sel = df["method"] == method
        df.loc[sel, "csr_over_separable"] = (df.loc[sel & (df["mdp"] == "csr"), "seconds"].iloc[0]
                                             / df.loc[sel, "seconds"])
        a, b = outs["separable", method], outs["csr", method]
        df.loc[sel, "max_value_difference"] = float(np.abs(a.V - b.V).max())
    write_csv(df, args.out, "%.4g")
    print(df.to_string(index=False))


if __name__ == "__main__":
    main()
