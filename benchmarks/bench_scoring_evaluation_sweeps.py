"""Evaluation sweeps of the 8-D scoring value iteration (modified policy iteration,
``experiments.scoring_vi``): what one costs against a full sweep, and what a whole run to
Delta = 0 costs with them, on the same fixed point bit for bit.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_scoring_evaluation_sweeps.py \
        [--tables results/scoring/tables.zarr] [--work STORE_DIR/vi8.work] [--slabs 105,51] \
        [--reps 3] [--runs-tables coarse_tables.zarr] [--m 0,5,10,20,50] [--tag thesis]

Slabs: each sampled slab backed up in full and by evaluation from the same values, one
thread, CPU seconds (``time.thread_time``, so that other jobs on a shared machine cost them
little), run alternately; their median ratio is the figure to quote. The values and codes are
those of a real run's work store (``--work``: its latest finished sweep, where the codes are
as a run has them) or, without it, random costs and the codes of their full backup. Runs
(``--runs-tables``, a small grid's tables): the sweeps from saturated to the first full sweep
with no change for each number m of evaluation sweeps after a full one (m = 0: the plain
sweeps), in memory: full and evaluation sweeps, CPU seconds, and whether values and codes
equal the plain sweeps' bit for bit. Writes results/bench/scoring_evaluation_sweeps[_TAG].csv
(the slabs), _runs.csv and .md.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import pandas as pd
import zarr

from common import machine_info, machine_markdown, markdown_table

from vqmdp.experiments import scoring as es
from vqmdp.experiments import scoring_vi as sv
from vqmdp.tasks import scoring_sweep as sw

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"


def cpu(fn):
    t0 = time.thread_time()
    out = fn()
    return out, time.thread_time() - t0


def window_and_codes(op, work):
    """The latest finished sweep's values and the map of a work store, or random values and
    their full backup's codes."""
    if work:
        history = json.loads((Path(work) / "history.json").read_text())
        group = zarr.open_group(str(Path(work) / sv.STORE_NAME), mode="r")
        return (np.asarray(group[f"values_{len(history) % 2}"][:]), np.asarray(group["map"][:]),
                f"{work}, after sweep {len(history)}")
    rng = np.random.default_rng(0)
    window = rng.integers(500, 9000, (op.n_slabs, op.slab_size)).astype(np.uint16)
    window[rng.random(window.shape) < 0.1] = sw.SATURATED
    every = np.arange(op.n_slabs)
    codes, _, _ = sw.backup_slabs(op, every, window, every, window.copy())
    return window, codes, "random costs and their full backup's codes"


def slab_rows(op, window, codes, slabs, reps):
    window_t = sw.robot1_inner(op, window)
    row = np.arange(op.n_slabs)
    rows = []
    for slab in slabs:
        for rep in range(reps + 1):                  # rep 0 compiles (or loads the cache)
            full = window[[slab]].copy()
            (pf, _, _), full_cpu = cpu(lambda: sw.backup_slabs(op, [slab], window, row, full,
                                                               window_t=window_t))
            ev = window[[slab]].copy()
            _, ev_cpu = cpu(lambda: sw.backup_slabs(op, [slab], window, row, ev,
                                                    window_t=window_t, policy=codes[[slab]]))
            if rep:
                rows.append({"slab": slab, "rep": rep, "full_cpu_s": full_cpu,
                             "evaluation_cpu_s": ev_cpu,
                             "never_below_full": bool((ev >= full).all())})
    return pd.DataFrame(rows)


def run_rows(tables, ms):
    grid, arrays, _ = es.load_tables(tables)
    op = sw.Sweep8.from_arrays(grid, arrays)
    every = np.arange(op.n_slabs)
    sw.backup_slabs(op, every, sw.initial_values(op), every, sw.initial_values(op))  # compile
    out, plain = [], None
    for m in ms:
        V, history, policy, seconds = sw.initial_values(op), [], None, {sv.FULL: 0.0,
                                                                         sv.EVALUATION: 0.0}
        while not sv.done(history, 0.0):
            kind = sv.next_kind(history, m)
            new = V.copy()
            (codes, deltas, changed), t = cpu(lambda: sw.backup_slabs(
                op, every, V, every, new, policy=policy if kind == sv.EVALUATION else None))
            seconds[kind] += t
            policy, V = codes, new
            history.append({"kind": kind, "states_changed": int(changed.sum()),
                            "delta_steps": int(deltas.max()) / sw.STEP_UNITS})
        if plain is None:
            plain = (V, policy)
        kinds = [h["kind"] for h in history]
        out.append({"evaluation_sweeps": m, "full_sweeps": kinds.count(sv.FULL),
                    "evaluation_sweeps_run": kinds.count(sv.EVALUATION),
                    "full_cpu_s": seconds[sv.FULL], "evaluation_cpu_s": seconds[sv.EVALUATION],
                    "cpu_s": seconds[sv.FULL] + seconds[sv.EVALUATION],
                    "bit_for_bit": bool(np.array_equal(V, plain[0])
                                        and np.array_equal(policy, plain[1]))})
    df = pd.DataFrame(out)
    df["cpu_ratio_plain"] = df["cpu_s"].iloc[0] / df["cpu_s"]
    return df, grid


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tables", default=str(ROOT / "results" / "scoring" / "tables.zarr"))
    ap.add_argument("--work", default=None, help="a vi8.work folder whose values and map to use")
    ap.add_argument("--slabs", default=None, help="comma-separated slab numbers")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--runs-tables", default=None, help="a small grid's tables for whole runs")
    ap.add_argument("--m", default="0,5,10,20,50", help="evaluation sweeps after a full one")
    ap.add_argument("--tag", default="")
    args = ap.parse_args()
    grid, arrays, attrs = es.load_tables(args.tables)
    op = sw.Sweep8.from_arrays(grid, arrays)
    nx = grid.n_x
    slabs = ([int(s) for s in args.slabs.split(",")] if args.slabs else
             sorted({nx // 2 * nx + nx // 2, 3 * nx + nx - 5, nx // 2 * nx + nx // 2 + 1}))
    OUT.mkdir(parents=True, exist_ok=True)
    window, codes, source = window_and_codes(op, args.work)
    df = slab_rows(op, window, codes, slabs, args.reps)
    del window, codes
    per = df.groupby("slab")[["full_cpu_s", "evaluation_cpu_s"]].median()
    per["ratio"] = per["full_cpu_s"] / per["evaluation_cpu_s"]
    ratio = float(np.median(df["full_cpu_s"] / df["evaluation_cpu_s"]))
    lines = [f"# Evaluation sweeps of the 8-D scoring value iteration ({attrs.get('grid_name')} "
             f"grid, {grid.n_states:,} states, {op.n_slabs} slabs of {op.slab_size:,})", "",
             machine_markdown(machine_info()), "",
             f"Slabs: full and evaluation backup from the same values ({source}), one thread, "
             f"CPU seconds, medians of {args.reps} runs:", "", markdown_table(per.reset_index()),
             "", f"- median CPU-time ratio full / evaluation over {len(df)} runs: {ratio:.2f}; "
             f"evaluation never below full: {bool(df['never_below_full'].all())}"]
    same = bool(df["never_below_full"].all())
    if args.runs_tables:
        ms = [int(m) for m in args.m.split(",")]
        if ms[0] != 0:
            ms = [0] + ms
        runs, small = run_rows(args.runs_tables, ms)
        same &= bool(runs["bit_for_bit"].all())
        lines += ["", f"Whole runs from saturated to the first full sweep with no change, "
                  f"{small.n_states:,}-state grid ({args.runs_tables}), in memory, one "
                  f"thread; m evaluation sweeps at most after each full one (0: the plain "
                  f"sweeps):", "", markdown_table(runs), "",
                  "- a run's CPU at another grid's size, projected: its full sweeps at the "
                  "full sweep's cost and its evaluation sweeps at the measured slab ratio"]
        runs.to_csv(OUT / ("scoring_evaluation_sweeps" + (f"_{args.tag}" if args.tag else "")
                           + "_runs.csv"), index=False, float_format="%.6g")
    name = "scoring_evaluation_sweeps" + (f"_{args.tag}" if args.tag else "")
    df.to_csv(OUT / f"{name}.csv", index=False, float_format="%.6g")
    (OUT / f"{name}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    if not same:
        raise SystemExit("an evaluation sweep differs from what it must be")


if __name__ == "__main__":
    main()
