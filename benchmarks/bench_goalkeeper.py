"""Goalkeeper (App. C): the times and memory of the Snakemake jobs against the issue's targets.

Run after `snakemake --cores 2 goalkeeper`; reads the rules' benchmark files (wall time, peak
RSS) and the stores' own timings, writes results/bench/goalkeeper.csv and goalkeeper.md.
Targets on 2 cores: both factor tables <= 60 s, value iteration <= 5 min, each job <= 4 GiB
(the thesis: 40.7 s a sweep, 71 sweeps, 2.9e3 s in all on a 3.6 GHz Pentium IV).
"""
from pathlib import Path

import pandas as pd
from common import job_benchmark, machine_info, machine_markdown, markdown_table

from vqmdp import store

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"
GIB_MB = 1024 ** 3 / 1e6  # Snakemake's max_rss is in MB


def main():
    tables = store.read_attrs(ROOT / "results/goalkeeper/tables.zarr")
    vi = store.read_attrs(ROOT / "results/goalkeeper/vi.zarr")
    jobs = {name: job_benchmark("goalkeeper", name) for name in ("tables", "value_iteration")}
    rows = [("tables (both, Monte Carlo)", tables["tables_seconds"], 60.0, float("nan")),
            ("value iteration (all sweeps)", vi["total_seconds"], 300.0, 2.9e3)]
    df = pd.DataFrame(rows, columns=["step", "seconds", "target_s", "thesis_s"])
    df["job_wall_s"] = [jobs["tables"]["s"], jobs["value_iteration"]["s"]]
    df["peak_rss_MB"] = [jobs["tables"]["max_rss"], jobs["value_iteration"]["max_rss"]]
    df["target_rss_MB"] = 4 * GIB_MB
    df["meets_target"] = (df["seconds"] <= df["target_s"]) & (df["peak_rss_MB"] <= 4 * GIB_MB)
    df["sweeps"] = [None, vi["sweeps"]]
    df["thesis_sweeps"] = [None, 71]
    OUT.mkdir(parents=True, exist_ok=True)
    df.to_csv(OUT / "goalkeeper.csv", index=False, float_format="%.6g")
    info = machine_info()
    lines = ["# Goalkeeper: times and memory against the targets", "",
             ("From the Snakemake benchmark files of one `snakemake --cores 2 goalkeeper` run "
              f"({tables['n_states']:,} states, {vi['grid']['action_set']} actions)."), "",
             "## Machine", "", machine_markdown(info), "", markdown_table(df), ""]
    (OUT / "goalkeeper.md").write_text("\n".join(lines))
    print(df.to_string(index=False))


if __name__ == "__main__":
    main()
