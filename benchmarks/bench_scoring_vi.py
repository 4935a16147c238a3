"""The 8-D scoring value iteration (Sec. 6.4.6) on 2 cores: whole sweeps at the thesis's size,
resident memory, updates per second beside one sweep of going to ball, sweep counts on the
coarse grid and on the grid between (half the x and y cells), and the projection to the
end at full size.

    python benchmarks/bench_scoring_vi.py [--sweeps 2] [--store-dir DIR] [--between-run DIR]

(--sweeps 0 reports the sweeps the store already holds, with their peak memory.)

Needs results/scoring/tables.zarr of the thesis's grid (`snakemake --cores 2 scoring`). The
full-size sweeps go to a work store in --store-dir (default results/bench/scoring_vi_store):
run again, the benchmark times the next sweeps of the same run (it resumes). --between-run
names the folder of a run on the "between" grid (its history gives that grid's sweep counts;
without it the benchmark reports the coarse grid only). Writes results/bench/scoring_vi.csv
and scoring_vi.md. Targets: at most 5 min a sweep and 6 GiB resident at full size; the end
at full size projected within 24 h.
"""
from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from common import machine_info, machine_markdown, markdown_table, peak_rss_gib

from vqmdp.experiments import scoring as es
from vqmdp.experiments import scoring_vi as sv
from vqmdp.mdp import factored as fm
from vqmdp.tasks import ball as tb

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"


def sweeps_to(history, delta):
    hit = [h["sweep"] for h in history if h["delta_steps"] < delta or h["delta_steps"] == 0]
    return hit[0] if hit else None


def coarse_counts() -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        es.build_tables("coarse", tmp / "t.zarr", tmp / "a.csv", tmp / "b.csv", 4000, 2000,
                        0.01, 0, 100)
        run = sv.ScoringVI(tmp / "t.zarr", tmp / "store", {"bench": "coarse"})
        t0 = time.perf_counter()
        run.run()
        history = run.history
        return {"grid": "coarse", "states": run.grid.n_states, "sweeps_to_delta_below_1":
                sweeps_to(history, 1.0), "sweeps_to_delta_0": sweeps_to(history, 0.0),
                "seconds": time.perf_counter() - t0}


def between_counts(folder) -> dict | None:
    if folder is None:
        return None
    folder = Path(folder)
    run = folder / sv.FINAL_NAME if (folder / sv.FINAL_NAME).exists() else folder / sv.WORK_NAME
    history = es.run_history(run)
    grid, _, _ = es.open_result(run)
    return {"grid": "between", "states": grid.n_states,
            "sweeps_to_delta_below_1": sweeps_to(history, 1.0),
            "sweeps_to_delta_0": sweeps_to(history, 0.0), "sweeps_run": len(history),
            "last_delta_steps": history[-1]["delta_steps"] if history else None,
            "seconds": float(sum(h["seconds"] for h in history))}


def ball_sweep() -> tuple[float, int]:
    """Seconds of one full sweep of going to ball at its thesis size (no block skipped)."""
    grid = tb.GRIDS["thesis"]
    op = fm.FactoredMDP(tb.factor_tables(grid), tb.terminal_mask(grid))
    C = fm.initial_costs(op, "saturated")
    fm.sweep(op, C.copy())                      # compile
    t0 = time.perf_counter()
    fm.sweep(op, C)
    return time.perf_counter() - t0, op.n_states * op.n_actions


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sweeps", type=int, default=2)
    ap.add_argument("--store-dir", default=str(OUT / "scoring_vi_store"))
    ap.add_argument("--between-run", default=None)
    args = ap.parse_args()
    tables = ROOT / "results" / "scoring" / "tables.zarr"
    run = sv.ScoringVI(tables, args.store_dir, {"bench": "thesis", "tables":
                                                sv.operator_identity(tables)})
    if run.grid.n_states != 610_829_100:
        raise SystemExit(f"{tables} is not the thesis's grid")
    first = len(run.history)
    run.run(sweeps_now=args.sweeps)
    memo = Path(args.store_dir) / "bench_peak_rss.json"
    if len(run.history) > first:   # this call swept: its peak memory is the sweeps'
        memo.write_text(json.dumps({"peak_rss_gib": peak_rss_gib()}))
    timed = run.history[first:] or run.history   # --sweeps 0: report the stored sweeps
    rss = json.loads(memo.read_text())["peak_rss_gib"]
    per_sweep = float(np.median([h["seconds"] for h in timed]))
    ball_s, ball_pairs = ball_sweep()
    counts = [coarse_counts()]
    between = between_counts(args.between_run)
    if between:
        counts.append(between)
    rows = [{"what": f"thesis grid, sweep {h['sweep']}", "seconds": h["seconds"],
             "delta_steps": h["delta_steps"], "states_changed": h["states_changed"]}
            for h in timed]
    df = pd.DataFrame(rows)
    n = run.grid.n_states
    updates = n / per_sweep
    pairs = n * 73 / per_sweep
    lines = ["# 8-D scoring value iteration", "", machine_markdown(machine_info()), "",
             markdown_table(df), "",
             f"- median sweep at full size: {per_sweep:.0f} s (target 300 s); peak resident "
             f"memory {rss:.2f} GiB (target 6)",
             f"- state updates per second: {updates:,.0f}; (state, action) backups per second "
             f"{pairs:,.0f}; going to ball, one full sweep: {ball_s:.2f} s, "
             f"{ball_pairs / ball_s:,.0f} (state, action) backups per second",
             "", markdown_table(pd.DataFrame(counts)), "",
             "Projections (not runs): the sweep counts of the smaller grids times the measured "
             "full-size sweep; the full-size count is not known until a run ends."]
    for c in counts:
        for key, what in (("sweeps_to_delta_below_1", "Delta < 1"),
                          ("sweeps_to_delta_0", "Delta = 0")):
            if c.get(key):
                lines.append(f"- {what} after {c[key]} sweeps as on the {c['grid']} grid: "
                             f"{c[key] * per_sweep / 3600:.1f} h at full size (target 24 h)")
        if c.get("sweeps_run") and not c.get("sweeps_to_delta_0"):
            lines.append(f"- the {c['grid']} grid's run is unfinished: {c['sweeps_run']} sweeps, "
                         f"Delta {c['last_delta_steps']:.2f}: at least "
                         f"{c['sweeps_run'] * per_sweep / 3600:.1f} h at full size")
    OUT.mkdir(parents=True, exist_ok=True)
    df.to_csv(OUT / "scoring_vi.csv", index=False, float_format="%.6g")
    (OUT / "scoring_vi.md").write_text("\n".join(lines) + "\n")
    (OUT / "scoring_vi_counts.json").write_text(json.dumps(counts, indent=1))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
