"""Two-robot scoring (Sec. 6.3-6.4): the times and memory of the Snakemake jobs against the
issue's targets on 2 cores.

Run after `snakemake --cores 2 scoring`; reads the rules' benchmark files (wall time, peak
RSS) and the stores' own timings, writes results/bench/scoring.csv and scoring.md. Targets:
every table and mask at full size <= 10 min and <= 4 GiB; the 5-D value iteration <= 60 s;
the simulator >= 10^4 two-robot trials per minute (Table 6.14's job runs 5 x n_trials
trials: 5-D two robots with and without collisions, one robot, all from the same starts).
For the simulator alone on made-up maps: benchmarks/bench_sim_scoring.py.
"""
from pathlib import Path

import pandas as pd

from common import job_benchmark, machine_info, machine_markdown, markdown_table

from vqmdp import store

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"


def main():
    tables = store.read_attrs(ROOT / "results/scoring/tables.zarr")
    vi5 = store.read_attrs(ROOT / "results/scoring/vi5.zarr")
    t614 = pd.read_csv(ROOT / "results/scoring/table6_14.csv")
    measured = t614[t614["success_rate"].notna()]
    n_runs = len(measured) + int(measured["success_rate_collisions"].notna().sum())
    n_trials = int(measured["n_trials"].iloc[0])
    job_tables, job_vi, job_sim = job_benchmark("scoring", "tables"), job_benchmark("scoring", "value_iteration_5d"), job_benchmark("scoring", "table6_14")
    rows = [
        (f"tables and masks ({tables['grid_name']} grid, job)", job_tables["s"],
         job_tables["max_rss"] / 1024, 600.0, 4.0),
        ("  of which P_rev (17,660,025 configurations x 144 samples)",
         tables["seconds"]["P_rev"], float("nan"), float("nan"), float("nan")),
        (f"5-D value iteration ({vi5['sweeps']} sweeps)", vi5["total_seconds"],
         job_vi["max_rss"] / 1024, 60.0, float("nan")),
        (f"simulator: {n_runs} x {n_trials} trials (Table 6.14 job)", job_sim["s"],
         job_sim["max_rss"] / 1024, float("nan"), float("nan")),
    ]
    df = pd.DataFrame(rows, columns=["step", "seconds", "max_rss_gib", "target_s",
                                     "target_gib"])
    trials_per_min = n_runs * n_trials / job_sim["s"] * 60
    OUT.mkdir(parents=True, exist_ok=True)
    df.to_csv(OUT / "scoring.csv", index=False, float_format="%.4g")
    met = (df["seconds"] <= df["target_s"]) | df["target_s"].isna()
    met &= (df["max_rss_gib"] <= df["target_gib"]) | df["target_gib"].isna()
    lines = ["# Scoring jobs against their targets", "", machine_markdown(machine_info()), "",
             markdown_table(df), "",
             f"Simulator: {trials_per_min:,.0f} two-robot trials per minute, job start-up "
             f"included (target 10,000).",
             f"All targets met: {bool(met.all()) and trials_per_min >= 1e4}."]
    (OUT / "scoring.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
