"""Lloyd out of core on the 8-D scoring map (Sec. 6.5.2) on 2 cores: one Lloyd iteration (both
half-steps, one pass) at the thesis's size with N_c = 256, split into the distortions'
recomputation and the composition and accumulation; resident memory; the disk the work folder
takes (the accumulators' checkpoint); and the projection of a whole run from the iteration
counts of a run on a smaller grid.

    python benchmarks/bench_scoring_vq.py --vi8 DIR [--between-run FILE] [--iterations 1]

--vi8 names an 8-D value iteration's folder of the thesis's grid (the values need not have
converged: a pass costs the same; ``bench_scoring_vi.py`` leaves one in
results/bench/scoring_vi_store/vi8.work). --between-run names the manifest of a finished
compression on a smaller grid (its stages' iteration counts give the projection). Writes
results/bench/scoring_vq.csv and scoring_vq.md. Targets: one Lloyd iteration at most 15 min
(thesis 116 min a pair of half-steps), peak disk 40 GB, resident memory 8 GiB.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from common import machine_info, machine_markdown, markdown_table, peak_rss_gib

from vqmdp.checkpoint import Checkpoint
from vqmdp.experiments import scoring_vq as sv
from vqmdp.vq.streaming import StreamingLloyd

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"


def folder_bytes(path: Path) -> int:
    return sum(p.stat().st_size for p in Path(path).rglob("*") if p.is_file())


class Timed:
    """A distortion source that adds up the seconds spent recomputing distortions."""

    def __init__(self, source):
        self.source, self.seconds = source, 0.0

    def __getattr__(self, name):
        return getattr(self.source, name)

    def distortions(self, group):
        t0 = time.perf_counter()
        out = self.source.distortions(group)
        self.seconds += time.perf_counter() - t0
        return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vi8", required=True)
    ap.add_argument("--tables", default=str(ROOT / "results" / "scoring" / "tables.zarr"))
    ap.add_argument("--between-run", default=None)
    ap.add_argument("--iterations", type=int, default=1)
    ap.add_argument("--n-codewords", type=int, default=256)
    ap.add_argument("--checkpoint-seconds", type=float, default=120.0)
    args = ap.parse_args()
    t0 = time.perf_counter()
    grid, source = sv.open_source(args.vi8, args.tables, "state_value")
    load_s = time.perf_counter() - t0
    if grid.n_states != 610_829_100:
        raise SystemExit(f"{args.vi8} is not of the thesis's grid")
    blocking = sv.blocking8(grid)
    t0 = time.perf_counter()
    start = source.own_codewords(np.arange(args.n_codewords) * blocking.n_vectors
                                 // args.n_codewords)
    start_s = time.perf_counter() - t0
    timed = Timed(source)
    work = Path(tempfile.mkdtemp(prefix="bench_vq8_", dir=OUT if OUT.exists() else None))
    disk = []
    checkpoint = Checkpoint(work / "lloyd", "bench", every_seconds=args.checkpoint_seconds)
    real_save = checkpoint.save

    def save(*a, **k):
        real_save(*a, **k)
        disk.append(folder_bytes(work))

    checkpoint.save = save
    passes = []

    def on_half_step(kind, iteration, assignment, codebook, total):
        passes.append((kind, iteration, total, time.perf_counter(), timed.seconds))

    cpu0 = resource.getrusage(resource.RUSAGE_SELF)
    t0 = time.perf_counter()
    StreamingLloyd(timed, args.n_codewords, codebook=start, max_iterations=args.iterations,
                   checkpoint=checkpoint, on_half_step=on_half_step).run()
    cpu1 = resource.getrusage(resource.RUSAGE_SELF)
    cpu_s = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    rows, last_t, last_d = [], t0, 0.0
    for kind, iteration, total, t, d in passes:
        if kind == "computation":
            rows.append({"iteration": iteration, "seconds": t - last_t,
                         "distortion_seconds": d - last_d,
                         "compose_accumulate_seconds": (t - last_t) - (d - last_d),
                         "total_distortion_steps": total / 100.0})
            last_t, last_d = t, d
    shutil.rmtree(work, ignore_errors=True)
    df = pd.DataFrame(rows)
    per_iteration = float(df["seconds"].median())
    rss = peak_rss_gib()
    peak_disk = max(disk) / 1e9 if disk else 0.0
    lines = ["# Lloyd out of core on the 8-D scoring map", "", machine_markdown(machine_info()),
             "", markdown_table(df), "",
             f"- thesis grid: {blocking.n_vectors:,} vectors of {blocking.n_elements:,} "
             f"elements, N_c = {args.n_codewords}; values and map loaded in {load_s:.0f} s; "
             f"the start's {args.n_codewords} codewords in {start_s:.0f} s",
             f"- one Lloyd iteration (both half-steps, one pass): {per_iteration:.0f} s "
             f"(target 900 s; thesis 116 min = 6,960 s on a Pentium D); CPU time "
             f"{cpu_s / args.iterations:.0f} s an iteration, {cpu_s / (time.perf_counter() - t0):.2f} "
             f"cores busy on average at load average {os.getloadavg()[0]:.1f} (two cores "
             f"wholly ours: about {cpu_s / args.iterations / 2:.0f} s, a projection)",
             f"- peak resident memory {rss:.2f} GiB (target 8); peak disk of the work folder "
             f"{peak_disk:.2f} GB over {len(disk)} checkpoint saves (target 40 GB; the "
             f"thesis's distortion files: 89 GB)"]
    if args.between_run:
        man = json.loads(Path(args.between_run).read_text())
        iterations = sum(s["iterations"] for s in man["stages"])
        lines.append(f"- projection (not a run): the {man['start']} start took {iterations} "
                     f"Lloyd iterations over its stages on the {man['grid'].get('n_x')} x "
                     f"{man['grid'].get('n_y')} grid; as many at full size, at the measured "
                     f"iteration (the smaller stages cost less): at most "
                     f"{iterations * per_iteration / 3600:.1f} h")
    OUT.mkdir(parents=True, exist_ok=True)
    df.to_csv(OUT / "scoring_vq.csv", index=False, float_format="%.6g")
    (OUT / "scoring_vq.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
