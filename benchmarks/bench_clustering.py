"""Our clustering against the tools a user would pick instead, on the puddle world's maps.

Run: python benchmarks/bench_clustering.py [--n-codewords 32] [--repeats 3]
Writes results/bench/clustering.csv and results/bench/clustering.md.

- exact PNN (``vqmdp.vq.pnn.pnn``) against the brute-force PNN of Fig. 3.8 (same result, so
  it is checked) and scikit-learn's ``AgglomerativeClustering`` (Ward linkage on one-hot
  action vectors, the input a user without distortion tables would give it: a different
  objective, so only its time is compared; its Eq. 3.25 distortion is listed for reference);
- our Lloyd (Fig. 3.9) against scikit-learn's ``KMeans`` (algorithm "lloyd", one-hot action
  vectors), both started from the PNN codebook, per iteration.

The distortion tables are those of the workflow: the state-value distortion of Eq. 3.22 of
the solved map (value iteration, theta = 1e-6) laid out per vector by the blocking
(``vqmdp.vq.distortion``). Medians over repeats; numba compilation excluded (warm-up).
"""
from __future__ import annotations

import argparse
import contextlib
import time
import warnings
from pathlib import Path

import numba
import numpy as np
import pandas as pd

from common import (add_machine_columns, machine_info, machine_markdown, markdown_table,
                    median_time, repeat_times, solved_puddle, write_csv)

from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.lloyd import lloyd
from vqmdp.vq.pnn import clustering_from_labels, pnn, pnn_bruteforce

# (n, (w_y, w_x)): horizontal blocking (Eq. 3.31) at three sizes, and short row pieces of
# 20 cells at 200^2 for many vectors (N_nu = 2,000)
CASES = [(100, (1, 100)), (200, (1, 200)), (400, (1, 400)), (200, (1, 20))]


def one_hot_vectors(policy, blocking, n_actions):
    """(N_nu, N_eps * M): each vector's actions one-hot, as baselines.peers gives k-means."""
    vectors = blocking.vectors(np.asarray(policy, dtype=np.int64))
    return np.eye(n_actions)[vectors].reshape(blocking.n_vectors, -1)


def per_iteration(times, iterations):
    """Median and best run time, and both per iteration (the best: the run least disturbed
    by other jobs on the machine)."""
    med, best = float(np.median(times)), float(min(times))
    return {"seconds": med, "seconds_min": best, "seconds_per_iteration": med / iterations,
            "seconds_per_iteration_min": best / iterations}


def bench_case(n, widths, args, solved):
    from sklearn.cluster import AgglomerativeClustering

    model, result, d = solved
    blocking = Blocking((n, n), widths)
    table = vqd.blocked(d, blocking)
    onehot = one_hot_vectors(result.policy, blocking, model.n_actions)
    n_distinct = np.unique(onehot, axis=0).shape[0]
    c = min(args.n_codewords, blocking.n_vectors)
    repeats = args.repeats if blocking.n_vectors <= args.large_vectors else 1
    base = {"n": n, "N": n * n, "w_x": widths[1], "w_y": widths[0],
            "N_nu": blocking.n_vectors, "N_eps": blocking.n_elements,
            "distinct_vectors": n_distinct,
            "n_codewords": c, "repeats": repeats}
    rows = []

    t_pnn, exact = median_time(lambda: pnn(table, [c]), repeats)
    exact = exact[c]
    rows.append({**base, "step": "pnn_exact", "tool": "vqmdp", "seconds": t_pnn,
                 "distortion_eq3_25": exact.total})
    if blocking.n_vectors <= args.bruteforce_max_vectors:
        t_brute, brute = median_time(lambda: pnn_bruteforce(table, [c]), 1)
        rows.append({**base, "step": "pnn_bruteforce", "tool": "vqmdp", "seconds": t_brute,
                     "distortion_eq3_25": brute[c].total, "repeats": 1,
                     "identical_to_exact": bool((brute[c].assignment == exact.assignment).all()),
                     "ratio_to_pnn_exact": t_brute / t_pnn})
    ward = AgglomerativeClustering(n_clusters=c, linkage="ward")
    t_ward, labels = median_time(lambda: ward.fit(onehot).labels_.copy(), repeats)
    rows.append({**base, "step": "ward_onehot", "tool": "scikit-learn", "seconds": t_ward,
                 "distortion_eq3_25": clustering_from_labels(table, labels).total,
                 "ratio_to_pnn_exact": t_ward / t_pnn})

    # two starts for both: the PNN codebook (as the workflow runs Lloyd) and N_c distinct
    # vectors drawn at random (seeded), from which both need more iterations
    vectors = blocking.vectors(np.asarray(result.policy, dtype=np.int64))
    distinct = np.unique(onehot, axis=0, return_index=True)[1]
    pick = np.random.default_rng(args.seed).choice(distinct, min(c, distinct.size),
                                                   replace=False)
    with threads_limited(args.lloyd_threads):
        rows += lloyd_rows(table, onehot, exact.codebook, vectors[pick], c, base, model, args)
    for r in rows:
        print({k: r[k] for k in ("n", "N_nu", "step", "seconds") if k in r}, flush=True)
    return rows


@contextlib.contextmanager
def threads_limited(threads):
    """numba's and scikit-learn's (OpenMP, BLAS) threads both limited to ``threads``."""
    from threadpoolctl import threadpool_limits

    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        with threadpool_limits(threads):
            yield
    finally:
        numba.set_num_threads(before)


def lloyd_rows(table, onehot, pnn_codebook, random_codebook, c, base, model, args):
    from sklearn.cluster import KMeans

    rows = []
    for start, codebook in (("pnn", pnn_codebook), ("random", random_codebook)):
        if codebook.shape[0] < c:
            continue  # fewer distinct vectors than codewords: no random start of N_c
        times, refined = repeat_times(lambda: lloyd(table, codebook), args.lloyd_repeats)
        lloyd_row = {**base, "step": f"lloyd_from_{start}", "tool": "vqmdp",
                     "repeats": args.lloyd_repeats, "iterations": refined.iterations,
                     **per_iteration(times, refined.iterations),
                     "distortion_eq3_25": refined.clustering.total}
        rows.append(lloyd_row)
        # tol = 0 runs KMeans until its labels stop changing (or max_iter), as Lloyd runs
        # until the total stops falling
        km = KMeans(n_clusters=c, init=np.eye(model.n_actions)[codebook].reshape(c, -1),
                    n_init=1, max_iter=args.kmeans_max_iter, tol=0.0, algorithm="lloyd")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # fewer distinct vectors than clusters: a warning
            times, fitted = repeat_times(lambda: km.fit(onehot), args.lloyd_repeats)
        km_row = {**base, "step": f"kmeans_onehot_from_{start}", "tool": "scikit-learn",
                  "repeats": args.lloyd_repeats, "iterations": int(fitted.n_iter_),
                  **per_iteration(times, int(fitted.n_iter_)),
                  "distortion_eq3_25": clustering_from_labels(table, fitted.labels_).total}
        for stat in ("", "_min"):
            km_row[f"per_iteration_ratio_to_lloyd{stat}"] = (
                km_row[f"seconds_per_iteration{stat}"] / lloyd_row[f"seconds_per_iteration{stat}"])
        rows.append(km_row)
    return rows


def write_markdown(path, df, info, args):
    L = ["# Clustering: vqmdp against scikit-learn", "",
         "Written by `python benchmarks/bench_clustering.py`; all numbers from that one run. "
         "The machine is shared with other jobs: read the ratios more than absolute times.",
         "", "## Machine", "", machine_markdown(info), "", "## PNN", "",
         f"Down to N_c = {args.n_codewords} (or N_nu). Ward works on one-hot action vectors: "
         "a different objective (squared Euclidean), so only its time compares; its Eq. 3.25 "
         "distortion is shown to say how far from PNN's clustering it lands.", ""]
    cols = ["N", "w_x", "w_y", "N_nu", "N_eps", "distinct_vectors", "n_codewords", "step",
            "seconds", "ratio_to_pnn_exact", "identical_to_exact", "distortion_eq3_25"]
    pnn_rows = df[df["step"].isin(["pnn_exact", "pnn_bruteforce", "ward_onehot"])]
    L += [markdown_table(pnn_rows[[c for c in cols if c in df]]), "", "## Lloyd", "",
          "Both from the same start, the PNN codebook (as the workflow runs Lloyd) or N_c "
          f"distinct vectors drawn at random (seed {args.seed}), each run until it stops "
          "improving (ours: the total stops falling; KMeans, tol = 0: its labels stop "
          f"changing, at most {args.kmeans_max_iter} iterations). Per iteration = median "
          f"(and best) time over {args.lloyd_repeats} runs / iterations, so a run's fixed "
          "costs are spread over few iterations where it converges at once. Both run on "
          f"{args.lloyd_threads} thread(s) (numba's and scikit-learn's threads limited): on "
          "a shared machine a parallel region can wait a whole scheduler slice for a busy "
          "core, which in runs of milliseconds swamps the work (the best run is the least "
          "disturbed figure). KMeans "
          "minimises squared "
          "Euclidean distance between one-hot vectors, Lloyd the state-value distortion: "
          "only the times compare (Eq. 3.25 distortion shown for reference).", ""]
    cols = ["N", "w_x", "w_y", "N_nu", "N_eps", "n_codewords", "step", "seconds", "seconds_min",
            "iterations", "seconds_per_iteration", "seconds_per_iteration_min",
            "per_iteration_ratio_to_lloyd", "per_iteration_ratio_to_lloyd_min",
            "distortion_eq3_25"]
    lloyd_rows = df[df["step"].str.startswith(("lloyd", "kmeans"))]
    L += [markdown_table(lloyd_rows[[c for c in cols if c in df]]), "", "## Summary", ""]
    for (n, wx, wy), d in df.groupby(["n", "w_x", "w_y"], sort=False):
        d = d.set_index("step")
        line = f"- {n}² ({wx} x {wy} blocks, N_nu = {int(d['N_nu'].iloc[0])}): "
        parts = []
        if "pnn_bruteforce" in d.index:
            parts.append(f"exact PNN {d.loc['pnn_bruteforce', 'ratio_to_pnn_exact']:.1f}x "
                         "faster than brute force (identical: "
                         f"{'yes' if d.loc['pnn_bruteforce', 'identical_to_exact'] else 'NO'})")
        ward_ratio = d.loc["ward_onehot", "ratio_to_pnn_exact"]
        ward_loss = d.loc["ward_onehot", "distortion_eq3_25"] / d.loc["pnn_exact",
                                                                      "distortion_eq3_25"]
        parts.append(f"Ward takes {ward_ratio:.3g}x the time of exact PNN "
                     f"({'PNN faster' if ward_ratio > 1 else 'Ward faster'}; its Eq. 3.25 "
                     f"distortion is {ward_loss:.2f}x PNN's)")
        for start in ("pnn", "random"):
            if f"kmeans_onehot_from_{start}" in d.index:
                km = d.loc[f"kmeans_onehot_from_{start}"]
                parts.append(f"from the {start} start a KMeans iteration takes "
                             f"{km['per_iteration_ratio_to_lloyd']:.2f}x a Lloyd iteration "
                             f"(best runs: {km['per_iteration_ratio_to_lloyd_min']:.2f}x; "
                             f"{int(km['iterations'])} against "
                             f"{int(d.loc[f'lloyd_from_{start}', 'iterations'])} iterations)")
        L.append(line + "; ".join(parts) + ".")
    Path(path).write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n-codewords", type=int, default=32)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--large-vectors", type=int, default=1000,
                    help="one repeat above this N_nu (PNN there runs for tens of seconds)")
    ap.add_argument("--bruteforce-max-vectors", type=int, default=400)
    ap.add_argument("--kmeans-max-iter", type=int, default=300)
    ap.add_argument("--lloyd-repeats", type=int, default=15,
                    help="Lloyd and KMeans take milliseconds: more repeats against noise")
    ap.add_argument("--seed", type=int, default=0, help="the random start's draw")
    ap.add_argument("--lloyd-threads", type=int, default=1,
                    help="threads of both Lloyd and KMeans (1: neither waits for a busy core)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out-dir", default="results/bench")
    args = ap.parse_args()
    t0 = time.perf_counter()
    rows, solved = [], {}
    for n, widths in CASES:
        if n not in solved:
            solved[n] = solved_puddle(n, args.threads)
        rows += bench_case(n, widths, args, solved[n])
    df = pd.DataFrame(rows)
    import threadpoolctl

    info = machine_info(("numpy", "scipy", "numba", "scikit-learn"))
    info["sklearn_threads"] = ", ".join(
        f"{p['internal_api']} {p['num_threads']}" for p in threadpoolctl.threadpool_info())
    info["bench_seconds"] = round(time.perf_counter() - t0, 1)
    add_machine_columns(df, info)
    out = Path(args.out_dir)
    write_csv(df, out / "clustering.csv")
    write_markdown(out / "clustering.md", df, info, args)
    print(f"wrote {out / 'clustering.csv'} and {out / 'clustering.md'} "
          f"in {info['bench_seconds']} s")


if __name__ == "__main__":
    main()
