"""The kernels of one out-of-core Lloyd pass on the 8-D scoring map (``bench_scoring_vq.py``
times the whole pass) against an earlier version of them, on the same vector groups in one
process, one thread: the state-value distortions of a group of ny vectors
(``scoring_sweep.vector_distortions``), the composition of its vectors into N_c codewords and
the accumulation of their distortions (``vq.streaming``). CPU seconds a group, the ratios,
whether both versions give the same distortions, assignments and sums bit for bit, and a
pass projected from the sampled groups.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_scoring_lloyd_kernels.py \
        [--tables results/scoring/tables.zarr] [--baseline 635cba7] [--slabs 0,105]
        [--reps 3] [--n-codewords 256] [--tag thesis]

--baseline is a git revision whose ``vqmdp/tasks/scoring_sweep.py`` and
``vqmdp/vq/streaming.py`` are the old kernels (default: the last commit before the
distortions used the sweep's Robot1-inner sums). The window holds random costs (500-9,000
units, a tenth saturated) and random map codes: the work does not depend on them. Times are
CPU seconds of this thread (``time.thread_time``), so that other jobs on a shared machine
cost them little; the ratio of the two versions, run alternately, is the figure to quote.
Writes results/bench/scoring_lloyd_kernels[_TAG].csv and .md.
"""
from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from bench_scoring_sweep_kernel import timed
from common import machine_info, machine_markdown, markdown_table

from vqmdp.experiments import scoring as es
from vqmdp.tasks import scoring as ts
from vqmdp.tasks import scoring_sweep as sw
from vqmdp.vq import streaming as st

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"


def baseline(rev: str, module: str, folder: Path):
    """``vqmdp/<module>.py`` as it was at git revision ``rev``, imported as a sibling of the
    package's own module (its relative imports resolve); numba's cache off for it."""
    rel = "vqmdp/" + module.replace(".", "/") + ".py"
    text = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:{rel}"], check=True,
                          capture_output=True, text=True).stdout
    path = folder / f"{module.replace('.', '_')}_{rev}.py"
    path.write_text(text.replace("cache=True", "cache=False"))
    package = "vqmdp." + module.rsplit(".", 1)[0]
    spec = importlib.util.spec_from_file_location(f"{package}._baseline_{rev}", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def old_distortions(old, op, slab, y2, window, codes, out):
    """The baseline's distortions, with or without a Robot1-inner window."""
    row = np.arange(op.n_slabs)
    return old.vector_distortions(op, slab, y2, window, row, codes, out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tables", default=str(ROOT / "results" / "scoring" / "tables.zarr"))
    ap.add_argument("--baseline", default="635cba7")
    ap.add_argument("--slabs", default=None, help="comma-separated slab numbers")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--n-codewords", type=int, default=256)
    ap.add_argument("--tag", default="")
    args = ap.parse_args()
    grid, arrays, attrs = es.load_tables(args.tables)
    op = sw.Sweep8.from_arrays(grid, arrays)
    nx, ny = grid.n_x, op.shape5[1]
    slabs = ([int(s) for s in args.slabs.split(",")] if args.slabs else
             sorted({0, nx // 2 * nx + nx // 2, nx * nx - 1}))
    rng = np.random.default_rng(0)
    window = rng.integers(500, 9000, (op.n_slabs, op.slab_size)).astype(np.uint16)
    window[rng.random(window.shape) < 0.1] = sw.SATURATED
    codes = rng.integers(0, ts.N_JOINT, (op.n_slabs, op.slab_size)).astype(np.uint8)
    window_t = sw.robot1_inner(op, window)
    n_elements = op.slab_size // (ny * ny)
    codebook_t = np.ascontiguousarray(
        rng.integers(0, ts.N_JOINT, (args.n_codewords, n_elements)).astype(np.uint8).T)
    n_vectors = op.n_slabs * ny * ny
    with tempfile.TemporaryDirectory() as tmp:
        old_sw = baseline(args.baseline, "tasks.scoring_sweep", Path(tmp))
        old_st = baseline(args.baseline, "vq.streaming", Path(tmp))
        rows, same = [], True
        for slab in slabs:
            for y2 in sorted({0, ny // 2, ny - 1}):
                vectors = slab * ny * ny + np.arange(ny) * ny + y2
                labels = rng.integers(0, args.n_codewords, ny)
                for rep in range(args.reps + 1):      # rep 0 compiles (or loads the cache)
                    da = np.empty((ny, n_elements, ts.N_JOINT), np.int32)
                    db = np.empty_like(da)
                    _, od, _ = timed(lambda: old_distortions(old_sw, op, slab, y2, window,
                                                             codes[slab], da))
                    _, nd, _ = timed(lambda: sw.vector_distortions(
                        op, slab, y2, window, np.arange(op.n_slabs), codes[slab], db,
                        window_t))
                    outs = {}
                    for name, mod in (("old", old_st), ("new", st)):
                        assign, own, low = (np.zeros(n_vectors, np.int64) for _ in range(3))
                        T = np.zeros((args.n_codewords, n_elements, ts.N_JOINT), np.int32)
                        _, tc, _ = timed(lambda: mod._compose_group(db, codebook_t, vectors,
                                                                    assign, own, low))
                        _, ta, _ = timed(lambda: mod._accumulate(db, labels, 1, T))
                        outs[name] = (assign[vectors], own[vectors], low[vectors],
                                      T[labels].sum(), tc, ta)
                    equal = bool(np.array_equal(da, db) and all(
                        np.array_equal(a, b) for a, b in zip(outs["old"][:4], outs["new"][:4])))
                    same &= equal
                    if rep:
                        rows.append({"slab": slab, "y2": y2, "rep": rep,
                                     "old_distortions_cpu_s": od, "new_distortions_cpu_s": nd,
                                     "old_compose_cpu_s": outs["old"][4],
                                     "new_compose_cpu_s": outs["new"][4],
                                     "old_accumulate_cpu_s": outs["old"][5],
                                     "new_accumulate_cpu_s": outs["new"][5],
                                     "bit_for_bit": equal})
    df = pd.DataFrame(rows)
    cols = [c for c in df.columns if c.endswith("_cpu_s")]
    per = df.groupby(["slab", "y2"])[cols].median()
    for part in ("distortions", "compose", "accumulate"):
        per[f"ratio_{part}"] = per[f"old_{part}_cpu_s"] / per[f"new_{part}_cpu_s"]
    mean = per.mean()
    old_group = sum(mean[f"old_{p}_cpu_s"] for p in ("distortions", "compose", "accumulate"))
    new_group = sum(mean[f"new_{p}_cpu_s"] for p in ("distortions", "compose", "accumulate"))
    n_groups = op.n_slabs * ny
    lines = [f"# The 8-D map's Lloyd kernels against {args.baseline} ({attrs.get('grid_name')} "
             f"grid, {grid.n_states:,} states, {n_groups:,} groups of {ny} vectors of "
             f"{n_elements:,} elements, N_c = {args.n_codewords})", "",
             machine_markdown(machine_info()), "",
             markdown_table(per.reset_index()), "",
             f"- median CPU-time ratios old / new over {len(df)} runs: distortions "
             f"{float(np.median(df.old_distortions_cpu_s / df.new_distortions_cpu_s)):.2f}, "
             f"composition {float(np.median(df.old_compose_cpu_s / df.new_compose_cpu_s)):.2f}, "
             f"accumulation "
             f"{float(np.median(df.old_accumulate_cpu_s / df.new_accumulate_cpu_s)):.2f}; every "
             f"run bit for bit the same: {bool(df['bit_for_bit'].all())}",
             f"- a pass projected from the mean of the sampled groups: {new_group * n_groups:.0f} "
             f"s of one core, {new_group * n_groups / 2:.0f} s on 2 (old: "
             f"{old_group * n_groups:.0f} / {old_group * n_groups / 2:.0f} s); CPU seconds on a "
             f"loaded machine run above those of a free one: quote the ratios"]
    OUT.mkdir(parents=True, exist_ok=True)
    name = "scoring_lloyd_kernels" + (f"_{args.tag}" if args.tag else "")
    df.to_csv(OUT / f"{name}.csv", index=False, float_format="%.6g")
    (OUT / f"{name}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    if not same:
        raise SystemExit("the kernels differ")


if __name__ == "__main__":
    main()
