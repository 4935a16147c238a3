"""Continuous-world evaluation: ``vqmdp.sim.puddle.evaluate`` against a plain NumPy loop.

Run: python benchmarks/bench_eval.py [--n 100] [--starts-per-axis 1000] [--repeats 3]
Writes results/bench/eval.csv and results/bench/eval.md.

Both run the solved map from the thesis's start points (10^6 by default) with the dynamics of
Sec. 2.3.4: x' = x + u + N(0, sigma^2 I), clipped where the segment x -> x' meets the wall,
reward -1 - penalty, until x > 0.9 and y > 0.9 or the step cap. The NumPy loop, written here
as a user would, steps every running agent at once (vectorised over starts) and simulates an
agent on a wall stepping outward step by step; ours draws how long it stays instead (the same
distribution). Their random streams differ, so -J is compared within its standard error.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numba
import numpy as np
import pandas as pd

from common import (add_machine_columns, machine_info, machine_markdown, markdown_table,
                    repeat_times, solved_puddle, write_csv)

from vqmdp.sim import puddle as sim
from vqmdp.tasks.puddle import PUDDLE_SEGMENTS, PuddleParams


def penalty(x, y, params):
    """Eq. 2.14's 400 * max(0.1 - l(x), 0), l = distance to the puddle's centre segments."""
    dist = np.full(x.shape, np.inf)
    for x0, y0, x1, y1 in PUDDLE_SEGMENTS:
        dx, dy = x1 - x0, y1 - y0
        t = np.clip(((x - x0) * dx + (y - y0) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
        dist = np.minimum(dist, np.hypot(x - (x0 + t * dx), y - (y0 + t * dy)))
    return params.puddle_penalty * np.maximum(params.puddle_radius - dist, 0.0)


def wall_step(x, y, nx, ny):
    """Fig. 2.7: the end of x -> x' clipped at the first wall it meets."""
    with np.errstate(divide="ignore", invalid="ignore"):  # only the selected ratios are used
        tx = np.where(nx > 1.0, (1.0 - x) / (nx - x), np.where(nx < 0.0, -x / (nx - x), 1.0))
        ty = np.where(ny > 1.0, (1.0 - y) / (ny - y), np.where(ny < 0.0, -y / (ny - y), 1.0))
    t = np.minimum(tx, ty)
    hit = t < 1.0
    cx = np.where(hit, np.clip(x + t * (nx - x), 0.0, 1.0), nx)
    cy = np.where(hit, np.clip(y + t * (ny - y), 0.0, 1.0), ny)
    return cx, cy


def numpy_evaluate(policy, n, starts, seed=0, max_steps=1000, params=PuddleParams()):
    """Returns (penalty at the point reached, and left), steps and capped of every start."""
    rng = np.random.default_rng(seed)
    controls = params.controls()
    goal = params.goal_low
    K = starts.shape[0]
    ret_reached, ret_left = np.zeros(K), np.zeros(K)
    steps = np.zeros(K, dtype=np.int64)
    capped = np.zeros(K, dtype=bool)
    x, y = starts[:, 0].copy(), starts[:, 1].copy()
    running = ~((x > goal) & (y > goal))
    # the running agents, compacted: finished ones leave the arrays
    idx, x, y = np.flatnonzero(running), x[running], y[running]
    acc_reached, acc_left = np.zeros(idx.size), np.zeros(idx.size)
    t = 0
    while idx.size and t < max_steps:
        cell = (np.minimum(n - 1, (y * n).astype(np.int64)) * n
                + np.minimum(n - 1, (x * n).astype(np.int64)))
        a = policy[cell]
        noise = rng.standard_normal((2, idx.size))
        nx, ny = wall_step(x, y, x + controls[a, 0] + params.sigma * noise[0],
                           y + controls[a, 1] + params.sigma * noise[1])
        acc_left -= 1.0 + penalty(x, y, params)
        acc_reached -= 1.0 + penalty(nx, ny, params)
        x, y = nx, ny
        t += 1
        done = (x > goal) & (y > goal)
        if done.any():
            ret_reached[idx[done]], ret_left[idx[done]], steps[idx[done]] = \
                acc_reached[done], acc_left[done], t
            keep = ~done
            idx, x, y, acc_reached, acc_left = idx[keep], x[keep], y[keep], \
                acc_reached[keep], acc_left[keep]
    ret_reached[idx], ret_left[idx], steps[idx], capped[idx] = acc_reached, acc_left, t, True
    return ret_reached, ret_left, steps, capped


def minus_J(returns):
    return float(-returns.mean()), float(returns.std(ddof=1) / np.sqrt(returns.size))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=100, help="the map: n x n cells, solved here")
    ap.add_argument("--starts-per-axis", type=int, default=1000)
    ap.add_argument("--max-steps", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--numpy-repeats", type=int, default=2)
    ap.add_argument("--threads", type=int, default=2, help="numba threads for ours (and 1)")
    ap.add_argument("--out-dir", default="results/bench")
    args = ap.parse_args()
    t0 = time.perf_counter()
    model, result, _ = solved_puddle(args.n, args.threads)
    policy = result.policy
    starts = sim.start_points(args.starts_per_axis)
    K = starts.shape[0]
    rows = []
    for threads in sorted({1, args.threads}):
        numba.set_num_threads(threads)
        sim.evaluate(policy, args.n, starts[:100], seed=args.seed)  # warm, at this thread count
        times, ev = repeat_times(lambda: sim.evaluate(policy, args.n, starts, seed=args.seed,
                                                      max_steps=args.max_steps), args.repeats)
        rows.append({"implementation": "vqmdp.sim.puddle.evaluate (numba)", "threads": threads,
                     "returns": ev.return_reached, "steps": ev.steps, "capped": ev.capped,
                     "times": times})
    numba.set_num_threads(args.threads)
    times, (ret_reached, _, steps, capped) = repeat_times(
        lambda: numpy_evaluate(policy, args.n, starts, seed=args.seed, max_steps=args.max_steps),
        args.numpy_repeats)
    rows.append({"implementation": "numpy loop (vectorised over starts)", "threads": 1,
                 "returns": ret_reached, "steps": steps, "capped": capped, "times": times})

    ref_J, ref_se = minus_J(rows[0]["returns"])
    numpy_s = float(np.median(rows[-1]["times"]))
    table = []
    for r in rows:
        J, se = minus_J(r["returns"])
        s = float(np.median(r["times"]))
        table.append({"implementation": r["implementation"], "threads": r["threads"],
                      "n": args.n, "starts": K, "repeats": len(r["times"]), "seconds": s,
                      "seconds_min": float(min(r["times"])), "seconds_max": float(max(r["times"])),
                      "simulations_per_s": K / s, "steps_per_s": float(r["steps"].sum()) / s,
                      "mean_steps": float(r["steps"].mean()), "capped_runs": int(r["capped"].sum()),
                      "minus_J_steps": J, "minus_J_stderr": se,
                      "dJ_over_stderr_vs_ours": (J - ref_J) / np.hypot(se, ref_se),
                      "speedup_over_numpy": numpy_s / s})
    df = pd.DataFrame(table)
    info = machine_info()
    info["bench_seconds"] = round(time.perf_counter() - t0, 1)
    add_machine_columns(df, info)
    out = Path(args.out_dir)
    write_csv(df, out / "eval.csv")
    ours = df[df["implementation"].str.startswith("vqmdp")].set_index("threads")
    speedups = " and ".join(f"{r['speedup_over_numpy']:.1f}x with {t} thread{'s' * (t > 1)}"
                            for t, r in ours.iterrows())
    thread_note = ""
    if len(ours) > 1 and ours["simulations_per_s"].max() < 1.2 * ours.loc[1, "simulations_per_s"]:
        thread_note = (f" More threads gained little here: the load average at the start was "
                       f"{info.get('load_average_1min_at_start', '?')} on "
                       f"{info['usable_cpus']} cores, so a second thread found no free core.")
    L = ["# Evaluation in the continuous world: vqmdp against a NumPy loop", "",
         "Written by `python benchmarks/bench_eval.py`; all numbers from that one run (the "
         "machine is shared with other jobs).", "", "## Machine", "", machine_markdown(info), "",
         f"## {K:,} starts on the solved {args.n}² map, at most {args.max_steps} steps", "",
         markdown_table(df[["implementation", "threads", "seconds", "seconds_min",
                            "seconds_max", "simulations_per_s", "steps_per_s", "mean_steps",
                            "capped_runs", "minus_J_steps", "minus_J_stderr",
                            "dJ_over_stderr_vs_ours", "speedup_over_numpy"]]), "",
         f"Simulations per second, ours over the NumPy loop (one thread): {speedups}."
         f"{thread_note} Both give the same -J within "
         f"{abs(df['dJ_over_stderr_vs_ours']).max():.1f} standard errors (different random "
         "streams; the NumPy loop steps agents stuck on a wall one step at a time, ours draws "
         "how long they stay).", ""]
    (out / "eval.md").write_text("\n".join(L) + "\n")
    print(df[["implementation", "threads", "seconds", "simulations_per_s", "minus_J_steps",
              "dJ_over_stderr_vs_ours", "speedup_over_numpy"]].to_string(index=False))


if __name__ == "__main__":
    main()
