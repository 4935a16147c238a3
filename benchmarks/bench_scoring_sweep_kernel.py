"""The 8-D scoring backup's kernel (``tasks.scoring_sweep``) against an earlier version of it,
on the same slabs in one process, one thread: CPU seconds a slab, their ratio, and whether
both give the same values, map codes, largest change and states changed, bit for bit.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_scoring_sweep_kernel.py \
        [--tables results/scoring/tables.zarr] [--baseline 2b4bb15] [--slabs 0,24,...] \
        [--reps 3] [--sweeps 0]

--baseline is a git revision whose ``vqmdp/tasks/scoring_sweep.py`` is the old kernel
(default: the last commit before the Robot1-inner kernel). The window holds random costs
(500-9,000 units, a tenth saturated): the work of a backup does not depend on the values,
only the outcome of its comparisons. Times are CPU seconds of this thread
(``time.thread_time``) so that other jobs on a shared machine cost them little; the ratio
of the two kernels, run alternately, is the figure to quote. --sweeps N also runs N whole
Gauss-Seidel sweeps of every slab with both kernels from the saturated start and compares
each sweep's values (the coarse and the between grid: minutes). Writes
results/bench/scoring_sweep_kernel.csv and .md (with the grid's name in the file name
when --tag is given).
"""
from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from common import machine_info, machine_markdown, markdown_table

from vqmdp.experiments import scoring as es
from vqmdp.tasks import scoring_sweep as sw

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"


def baseline_module(rev: str, folder: Path):
    """The kernel module as it was at git revision ``rev``, importable beside the package."""
    text = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:vqmdp/tasks/scoring_sweep.py"],
                          check=True, capture_output=True, text=True).stdout
    path = folder / f"scoring_sweep_{rev}.py"
    path.write_text(text)
    spec = importlib.util.spec_from_file_location(f"vqmdp.tasks._sweep_baseline_{rev}", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def old_backup(old, op, slabs, window, values):
    """The baseline's ``backup_slabs`` (it has no Robot1-inner window)."""
    return old.backup_slabs(op, slabs, window, np.arange(op.n_slabs), values)


def timed(fn):
    t0, w0 = time.thread_time(), time.perf_counter()
    out = fn()
    return out, time.thread_time() - t0, time.perf_counter() - w0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tables", default=str(ROOT / "results" / "scoring" / "tables.zarr"))
    ap.add_argument("--baseline", default="2b4bb15")
    ap.add_argument("--slabs", default=None, help="comma-separated slab numbers")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--sweeps", type=int, default=0)
    ap.add_argument("--tag", default="")
    args = ap.parse_args()
    grid, arrays, attrs = es.load_tables(args.tables)
    op = sw.Sweep8.from_arrays(grid, arrays)
    nx = grid.n_x
    # a corner, interior slabs (most of a large grid's) and the last
    slabs = ([int(s) for s in args.slabs.split(",")] if args.slabs else
             sorted({0, nx // 2 * nx + nx // 2, nx * nx - 1, nx // 2 * nx + nx // 2 + 1}))
    rng = np.random.default_rng(0)
    window = rng.integers(500, 9000, (op.n_slabs, op.slab_size)).astype(np.uint16)
    window[rng.random(window.shape) < 0.1] = sw.SATURATED
    with tempfile.TemporaryDirectory() as tmp:
        old = baseline_module(args.baseline, Path(tmp))
        window_t, t_cpu, t_wall = timed(lambda: sw.robot1_inner(op, window))
        _, t_cpu, t_wall = timed(lambda: sw.robot1_inner(op, window))   # compiled
        rows, same = [], True
        for slab in slabs:
            for rep in range(args.reps + 1):          # rep 0 compiles (or loads the cache)
                a = window[[slab]].copy()
                (pa, da, ca), old_cpu, old_wall = timed(lambda: old_backup(old, op, [slab],
                                                                           window, a))
                b = window[[slab]].copy()
                (pb, db, cb), new_cpu, new_wall = timed(lambda: sw.backup_slabs(
                    op, [slab], window, np.arange(op.n_slabs), b, window_t=window_t))
                equal = (np.array_equal(a, b) and np.array_equal(pa, pb)
                         and np.array_equal(da, db) and np.array_equal(ca, cb))
                same &= equal
                if rep:
                    rows.append({"slab": slab, "rep": rep, "old_cpu_s": old_cpu,
                                 "new_cpu_s": new_cpu, "old_wall_s": old_wall,
                                 "new_wall_s": new_wall, "bit_for_bit": equal})
        sweeps = []
        if args.sweeps:
            va = sw.initial_values(op)
            vb = va.copy()
            every = np.arange(op.n_slabs)
            for n in range(1, args.sweeps + 1):
                na, nb = va.copy(), vb.copy()
                (_, da, _), oc, _ = timed(lambda: old_backup(old, op, every, va, na))
                (_, db, _), nc, _ = timed(lambda: sw.backup_slabs(op, every, vb, every, nb))
                va, vb = na, nb
                sweeps.append({"sweep": n, "old_cpu_s": oc, "new_cpu_s": nc,
                               "delta_units": int(da.max()),
                               "bit_for_bit": bool(np.array_equal(va, vb))})
                same &= sweeps[-1]["bit_for_bit"]
    df = pd.DataFrame(rows)
    per = df.groupby("slab")[["old_cpu_s", "new_cpu_s", "old_wall_s", "new_wall_s"]].median()
    per["ratio_cpu"] = per["old_cpu_s"] / per["new_cpu_s"]
    ratio = float(np.median(df["old_cpu_s"] / df["new_cpu_s"]))
    new_slab = float(per["new_cpu_s"].mean())
    lines = [f"# The 8-D scoring kernel against {args.baseline} ({attrs.get('grid_name')} grid, "
             f"{grid.n_states:,} states, {op.n_slabs} slabs of {op.slab_size:,})", "",
             machine_markdown(machine_info()), "",
             markdown_table(per.reset_index()), "",
             f"- median CPU-time ratio old / new over {len(df)} runs: {ratio:.2f}; every run "
             f"bit for bit the same: {bool(df['bit_for_bit'].all())}",
             f"- Robot1-inner window of all {op.n_slabs} slabs (once a sweep): {t_cpu:.2f} s CPU "
             f"on {sw.numba.get_num_threads()} thread(s), {t_wall:.2f} s wall",
             f"- a sweep projected from the mean of the sampled slabs' medians (corners are "
             f"cheaper than the interior): {new_slab * op.n_slabs:.0f} s of one core, "
             f"{new_slab * op.n_slabs / 2 + t_wall:.0f} s on 2 cores with the window "
             f"(old: {float(per['old_cpu_s'].mean()) * op.n_slabs / 2:.0f} s); CPU seconds "
             f"on a loaded machine run above those of a free one: quote the ratio"]
    if sweeps:
        sdf = pd.DataFrame(sweeps)
        lines += ["", f"Whole sweeps from the saturated start, both kernels: every sweep's values "
                  f"bit for bit the same: {bool(sdf['bit_for_bit'].all())}; CPU ratio (median) "
                  f"{float(np.median(sdf['old_cpu_s'] / sdf['new_cpu_s'])):.2f}", "",
                  markdown_table(sdf)]
    OUT.mkdir(parents=True, exist_ok=True)
    name = "scoring_sweep_kernel" + (f"_{args.tag}" if args.tag else "")
    df.to_csv(OUT / f"{name}.csv", index=False, float_format="%.6g")
    (OUT / f"{name}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    if not same:
        raise SystemExit("the kernels differ")


if __name__ == "__main__":
    main()
